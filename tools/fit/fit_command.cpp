#include "fit_command.h"

#include <cstdio>
#include <functional>
#include <cstdlib>
#include <iostream>

#include "app/command_line.h"
#include "core/error.h"
#include "fit/fit_pipeline.h"

namespace bc {
namespace {

const char* kFitUsage =
    "usage: blobcast fit TARGET.obj|TARGET.ply|procedural:NAME -o SCENE.json --nodes N [options]\n"
    "  procedural:NAME       a built-in target with thin parts: table, chair, torus, dumbbell, quadruped\n"
    "  -o PATH               the fitted scene (renders with blobcast render as it is)\n"
    "  --nodes N             node count (with --centres: optional, must match the file)\n"
    "  --kernel K            poly6 | blob | wyvill | cubic | blinn (default poly6)\n"
    "  --mode M              sum | ratio (default sum)\n"
    "  --threshold T         iso-level (default 0.5)\n"
    "  --sharpness A         blinn's a (default 4)\n"
    "  --centres SCENE.json  take the node centres from a scene instead of placing them\n"
    "  --fit-centres         optimize the centres too (default: radii only)\n"
    "  --fit-strengths       optimize the strengths too\n"
    "  --report REPORT.json  node count, iterations, times, RMS and Hausdorff error\n"
    "  --image OUT.png       target (CPU ray caster) | fit (OpenCL) | target coloured by its distance to the fit, labelled\n"
    "  --error-scale P       the error colours' full scale (red), % of the diagonal (default 1)\n"
    "  --size N              camera width and height (default 512)\n"
    "  --view X,Y,Z          camera direction from the target's centre (default 0.45,0.3,1)\n"
    "  --seed S              sampling seed (default 1)\n"
    "  --samples N           surface samples; as many volume samples (default 6000)\n"
    "  --iterations N        solver iterations over all rounds (default 100)\n"
    "  --rounds N            re-binning rounds (default 8)\n"
    "  --tolerance X         stop when an iteration lowers the cost by less than X of it (default 1e-4)\n"
    "  --normal-weight W     weight of the normal-alignment residuals (default 0.02)\n"
    "  --volume-weight W     weight of the inside/outside hinge residuals (default 1)\n"
    "  --loss-scale S        Huber loss scale, fraction of the diagonal (default 0.01)\n"
    "  --radius-scale S      initial solo radius / distance to the surface (default 0.9)\n"
    "  --thin-tolerance K    placement on thin parts: a ball covers the surface within K x its radius (default 0.5)\n"
    "  --axis-weight W       weight of the medial-axis inside residuals (default 3)\n"
    "  --no-axis-samples     do not add the inscribed balls' centres as inside samples\n"
    "  --axis-spacing K      axis samples at least K x their ball's radius apart (default 0.5)\n"
    "  --calibration-sweeps N  per-node radius calibration sweeps after the common factor (default 40; 0: none)\n"
    "  --join-margin M       after the fit, where the medial axis breaks (F < T), grow nodes until\n"
    "                        F >= M x T on and around it (default 1.05; 0: no repair)\n"
    "  --metric-grid N       grid cells along the longest side for the error (default 160)\n"
    "  --threads N           solver and sampling threads (default 2)\n"
    "  --device NAME|INDEX   OpenCL device for --image\n"
    "  --quiet               no per-iteration progress\n";

// A number option in [lo, hi].
std::function<void(const std::string&)> number_in(const char* option, double& out, double lo, double hi)
{
  return [option, &out, lo, hi](const std::string& v) {
    double x = parse_number(option, v);
    if (!(x >= lo && x <= hi)) usage_fail("fit: ", option, ": ", v, " is outside [", lo, ", ", hi, "]");
    out = x;
  };
}

}  // namespace

int run_fit_command(const std::vector<std::string>& argv)
{
  using namespace bc::fit;
  FitRequest rq;
  rq.fit.field.kernel = BC_KERNEL_POLY6;
  rq.fit.field.mode = BC_MODE_SUM;
  rq.fit.field.threshold = 0.5;
  bool quiet = false, nodes_given = false;
  int samples = 0;
  double error_scale_percent = rq.error_full_scale * 100;
  OptionTable t("fit", kFitUsage);
  t.text("-o|--output", rq.scene_path)
      .value("--nodes", [&](const std::string& v) {
        rq.nodes = static_cast<int>(parse_integer("--nodes", v, -1000000000L, 1000000000L));
        nodes_given = true;
      })
      .value("--kernel", [&](const std::string& v) { rq.fit.field.kernel = as_usage([&] { return parse_kernel_name(v, "fit: --kernel"); }); })
      .value("--mode", [&](const std::string& v) { rq.fit.field.mode = as_usage([&] { return parse_mode_name(v, "fit: --mode"); }); })
      .value("--threshold", number_in("--threshold", rq.fit.field.threshold, 1e-9, 1e9))
      .value("--sharpness", number_in("--sharpness", rq.fit.field.sharpness, 1e-6, 1e6))
      .text("--centres|--centers", rq.centres_path)
      .flag("--fit-centres|--fit-centers", [&] { rq.fit.fit_centres = true; })
      .flag("--fit-strengths", [&] { rq.fit.fit_strengths = true; })
      .text("--report", rq.report_path)
      .text("--image", rq.image_path)
      .value("--view", [&](const std::string& v) {
        double x, y, z;
        char tail;
        if (std::sscanf(v.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &tail) != 3 || !(x * x + y * y + z * z > 0))
          usage_fail("fit: --view: '", v, "' is not a non-zero direction X,Y,Z");
        rq.view = {x, y, z};
      })
      .value("--error-scale", number_in("--error-scale", error_scale_percent, 1e-6, 1e3))
      .integer("--size", rq.image_size, 8, 8192)
      .value("--seed", [&](const std::string& v) { rq.seed = static_cast<uint64_t>(parse_integer("--seed", v, 0, 1L << 62)); })
      .integer("--samples", samples, 10, 10000000)
      .integer("--iterations", rq.fit.max_iterations, 0, 100000)
      .integer("--rounds", rq.fit.rounds, 1, 100)
      .value("--tolerance", number_in("--tolerance", rq.fit.function_tolerance, 1e-16, 1))
      .value("--normal-weight", number_in("--normal-weight", rq.fit.normal_weight, 0, 1e6))
      .value("--volume-weight", number_in("--volume-weight", rq.fit.volume_weight, 0, 1e6))
      .value("--loss-scale", number_in("--loss-scale", rq.fit.loss_scale, 1e-9, 1e3))
      .value("--radius-scale", number_in("--radius-scale", rq.radius_scale, 0.01, 100))
      .flag("--no-axis-samples", [&] { rq.axis_samples = false; })
      .value("--axis-spacing", number_in("--axis-spacing", rq.axis_spacing, 0, 100))
      .value("--axis-weight", number_in("--axis-weight", rq.fit.axis_weight, 0, 1e6))
      .value("--thin-tolerance", number_in("--thin-tolerance", rq.relative_tolerance, 0.01, 100))
      .integer("--calibration-sweeps", rq.calibration_sweeps, 0, 10000)
      .value("--join-margin", number_in("--join-margin", rq.join_margin, 0, 10))
      .integer("--metric-grid", rq.metrics.grid_resolution, 8, 1024)
      .integer("--threads", rq.fit.threads, 1, 256)
      .text("--device", rq.device)
      .flag("--quiet", [&] { quiet = true; })
      .positional([&](const std::string& a) {
        if (!rq.target.empty()) usage_fail("fit: more than one target given ('", rq.target, "' and '", a, "')");
        rq.target = a;
      });
  if (!t.parse(argv)) return 0;
  rq.error_full_scale = error_scale_percent / 100;
  if (samples) {
    rq.sampling.surface_samples = samples;
    rq.sampling.volume_samples = samples;
  }
  if (rq.target.empty()) usage_fail("fit: no target mesh given (see blobcast fit --help)");
  if (rq.scene_path.empty()) usage_fail("fit: no output given: add -o SCENE.json");
  if (!nodes_given && rq.centres_path.empty()) usage_fail("fit: ", rq.target, ": --nodes N is required (or --centres SCENE.json)");
  if (nodes_given && rq.nodes <= 0) fail("fit: ", rq.target, ": --nodes ", rq.nodes, ": at least one node is needed");

  FitOutcome o = run_fit(rq, quiet ? nullptr : &std::cout, &std::cerr);
  std::printf("blobcast: fit %s: %zu nodes, %d iterations in %.2f s (total %.2f s): RMS %.3f%%, Hausdorff %.3f%% of the diagonal\n",
              rq.target.c_str(), o.result.nodes.size(), o.result.iterations, o.result.seconds, o.total_seconds,
              100 * o.error.rms, 100 * o.error.hausdorff);
  std::printf("blobcast: target->fit RMS %.3f%% p99 %.3f%% max %.3f%%; fit->target RMS %.3f%% p99 %.3f%% max %.3f%%; normals %.1f degrees off (mean)\n",
              100 * o.error.target_to_fit.rms, 100 * o.error.target_to_fit.p99, 100 * o.error.target_to_fit.max,
              100 * o.error.fit_to_target.rms, 100 * o.error.fit_to_target.p99, 100 * o.error.fit_to_target.max,
              o.error.normal_mean_degrees);
  std::printf("blobcast: components: target %zu, fit %zu\n", o.mesh.components, o.error.components);
  std::printf("blobcast: wrote %s%s%s%s%s\n", rq.scene_path.c_str(), rq.report_path.empty() ? "" : ", ",
              rq.report_path.c_str(), rq.image_path.empty() ? "" : ", ", rq.image_path.c_str());
  return 0;
}

}  // namespace bc
