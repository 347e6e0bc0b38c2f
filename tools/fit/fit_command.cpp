#include "fit_command.h"

#include <cstdio>
#include <cstdlib>
#include <iostream>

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
    "  --metric-grid N       grid cells along the longest side for the error (default 160)\n"
    "  --threads N           solver and sampling threads (default 2)\n"
    "  --device NAME|INDEX   OpenCL device for --image\n"
    "  --quiet               no per-iteration progress\n";

class FitArgs {
 public:
  explicit FitArgs(const std::vector<std::string>& a) : a_(a) {}
  bool done() const { return i_ >= a_.size(); }
  std::string next() { return a_[i_++]; }
  std::string value(const std::string& opt)
  {
    if (done()) fail("fit: ", opt, ": missing value");
    return next();
  }
  long long integer(const std::string& opt, long long lo, long long hi)
  {
    std::string v = value(opt);
    char* end = nullptr;
    long long x = std::strtoll(v.c_str(), &end, 10);
    if (v.empty() || *end) fail("fit: ", opt, ": '", v, "' is not an integer");
    if (x < lo || x > hi) fail("fit: ", opt, ": ", x, " is outside ", lo, "..", hi);
    return x;
  }
  double number(const std::string& opt, double lo, double hi)
  {
    std::string v = value(opt);
    char* end = nullptr;
    double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end) fail("fit: ", opt, ": '", v, "' is not a number");
    if (!(x >= lo && x <= hi)) fail("fit: ", opt, ": ", v, " is outside [", lo, ", ", hi, "]");
    return x;
  }

 private:
  std::vector<std::string> a_;
  size_t i_ = 0;
};

}  // namespace

int run_fit_command(const std::vector<std::string>& argv)
{
  using namespace bc::fit;
  FitRequest rq;
  rq.fit.field.kernel = BC_KERNEL_POLY6;
  rq.fit.field.mode = BC_MODE_SUM;
  rq.fit.field.threshold = 0.5;
  bool quiet = false, nodes_given = false;
  FitArgs args(argv);
  while (!args.done()) {
    std::string a = args.next();
    if (a == "--help" || a == "-h") {
      std::fputs(kFitUsage, stdout);
      return 0;
    } else if (a == "-o" || a == "--output") rq.scene_path = args.value(a);
    else if (a == "--nodes") {
      rq.nodes = static_cast<int>(args.integer(a, -1000000000LL, 1000000000LL));
      nodes_given = true;
    } else if (a == "--kernel") rq.fit.field.kernel = parse_kernel_name(args.value(a), "fit: --kernel");
    else if (a == "--mode") rq.fit.field.mode = parse_mode_name(args.value(a), "fit: --mode");
    else if (a == "--threshold") rq.fit.field.threshold = args.number(a, 1e-9, 1e9);
    else if (a == "--sharpness") rq.fit.field.sharpness = args.number(a, 1e-6, 1e6);
    else if (a == "--centres" || a == "--centers") rq.centres_path = args.value(a);
    else if (a == "--fit-centres" || a == "--fit-centers") rq.fit.fit_centres = true;
    else if (a == "--fit-strengths") rq.fit.fit_strengths = true;
    else if (a == "--report") rq.report_path = args.value(a);
    else if (a == "--image") rq.image_path = args.value(a);
    else if (a == "--view") {
      std::string v = args.value(a);
      double x, y, z;
      char tail;
      if (std::sscanf(v.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &tail) != 3 || !(x * x + y * y + z * z > 0))
        fail("fit: --view: '", v, "' is not a non-zero direction X,Y,Z");
      rq.view = {x, y, z};
    } else if (a == "--error-scale") rq.error_full_scale = args.number(a, 1e-6, 1e3) / 100;
    else if (a == "--size") rq.image_size = static_cast<int>(args.integer(a, 8, 8192));
    else if (a == "--seed") rq.seed = static_cast<uint64_t>(args.integer(a, 0, 1LL << 62));
    else if (a == "--samples") {
      int n = static_cast<int>(args.integer(a, 10, 10000000));
      rq.sampling.surface_samples = n;
      rq.sampling.volume_samples = n;
    } else if (a == "--iterations") rq.fit.max_iterations = static_cast<int>(args.integer(a, 0, 100000));
    else if (a == "--rounds") rq.fit.rounds = static_cast<int>(args.integer(a, 1, 100));
    else if (a == "--tolerance") rq.fit.function_tolerance = args.number(a, 1e-16, 1);
    else if (a == "--normal-weight") rq.fit.normal_weight = args.number(a, 0, 1e6);
    else if (a == "--volume-weight") rq.fit.volume_weight = args.number(a, 0, 1e6);
    else if (a == "--loss-scale") rq.fit.loss_scale = args.number(a, 1e-9, 1e3);
    else if (a == "--radius-scale") rq.radius_scale = args.number(a, 0.01, 100);
    else if (a == "--no-axis-samples") rq.axis_samples = false;
    else if (a == "--axis-spacing") rq.axis_spacing = args.number(a, 0, 100);
    else if (a == "--axis-weight") rq.fit.axis_weight = args.number(a, 0, 1e6);
    else if (a == "--thin-tolerance") rq.relative_tolerance = args.number(a, 0.01, 100);
    else if (a == "--calibration-sweeps") rq.calibration_sweeps = static_cast<int>(args.integer(a, 0, 10000));
    else if (a == "--metric-grid") rq.metrics.grid_resolution = static_cast<int>(args.integer(a, 8, 1024));
    else if (a == "--threads") rq.fit.threads = static_cast<int>(args.integer(a, 1, 256));
    else if (a == "--device") rq.device = args.value(a);
    else if (a == "--quiet") quiet = true;
    else if (!a.empty() && a[0] == '-') fail("fit: unknown option '", a, "' (see blobcast fit --help)");
    else if (rq.target.empty()) rq.target = a;
    else fail("fit: more than one target given ('", rq.target, "' and '", a, "')");
  }
  if (rq.target.empty()) fail("fit: no target mesh given (see blobcast fit --help)");
  if (rq.scene_path.empty()) fail("fit: no output given: add -o SCENE.json");
  if (!nodes_given && rq.centres_path.empty()) fail("fit: ", rq.target, ": --nodes N is required (or --centres SCENE.json)");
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
