#include "bench_command.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "bench/device_sweep.h"
#include "app/command_line.h"
#include "app/render_job.h"
#include "bench/input_bench.h"
#include "bench/povray_peer.h"
#include "bench/scale_bench.h"
#include "bench/throughput_bench.h"
#include "bench/tradeoff.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "scene/scene_writer.h"

#include <nlohmann/json.hpp>

namespace bc {
namespace {

const char* kBenchUsage =
    "usage: blobcast bench tradeoff SCENE.json... --csv OUT.csv --plot OUT.png [options]\n"
    "  Sweeps method, Newton tolerance and iteration budget, tile size and the interval\n"
    "  search's hit tolerance; times each setting on the device and judges it against the\n"
    "  independent judge (double precision, every node, certified; docs/correctness.md).\n"
    "  --width N, --height N   render size (default: each scene's own)\n"
    "  --repeats N             frames per setting, the fastest is kept (default 3)\n"
    "  --device NAME|INDEX     OpenCL device\n"
    "  --dense N               add bench scale's dense block of N nodes (SPH-like, 512^2 unless --width)\n"
    "  --ambient-sweep         only the exact defaults and the K-largest + ambient grid settings\n"
    "                          (K 4 8 16 32 x render.ambient_resolution 16 32 64)\n"
    "\n"
    "usage: blobcast bench scale [options]\n"
    "  Renders generated scenes of N = 10^2, 10^3, 10^4, 10^5 unit `blob` nodes (T = 0.5, sum),\n"
    "  a dense jittered block (spacing 0.55 R) and a sparse cloud, tiled and brute force (one tile\n"
    "  holding every node), and the dense ones with N >= 10^4 through POV-Ray when it is on PATH.\n"
    "  --max-n N               largest N, a power of ten (default 100000)\n"
    "  --size N                image side in pixels (default 512)\n"
    "  --repeats N             frames per render after a warm-up, the fastest is kept (default 3)\n"
    "  --brute-max N           brute force only up to this N (default 10000; 0: none)\n"
    "  --no-povray             skip the POV-Ray peer\n"
    "  --povray-min N          POV-Ray renders the dense scenes with N >= this (default 10000)\n"
    "  --povray-dir DIR        POV-Ray's scene and output files (default: a temporary folder)\n"
    "  --csv OUT.csv           also write every row as CSV (--device all: OUT.device<i>.csv per device)\n"
    "  --device NAME|INDEX|all OpenCL device; all: every device, one after another, then the\n"
    "                          render times side by side with their ratios to the first\n"
    "\n"
    "usage: blobcast bench throughput [options]\n"
    "  Node-kernel terms per second: the brute-force loop (every node at every point) and the\n"
    "  render's hot loop (field_at over a ray's node cache), natively (C++ -O3 -march=native,\n"
    "  2 threads) and on the OpenCL device, from the same source, with the ratios.\n"
    "  --block N               nodes per side of the dense block (default 16: 4096 nodes)\n"
    "  --evaluations N         field evaluations per ray in the hot loop (default 64)\n"
    "  --repeats N             runs after a warm-up, the fastest is kept (default 5)\n"
    "  --device NAME|INDEX|all OpenCL device; all: every device, then the device loops' rates\n"
    "                          side by side with their ratios to the first\n"
    "\n"
    "usage: blobcast bench input [options]\n"
    "  Reading speed: generates a scene with N inline JSON nodes and particle files in every\n"
    "  binary format (VTK, BGEO, PLY, XYZ) in a temporary folder, times load_scene and\n"
    "  read_particles on them (fastest of the repeats) and prints MB/s.\n"
    "  --nodes N               inline scene nodes (default 1000000)\n"
    "  --particles N           particles per file (default 10000000)\n"
    "  --repeats N             reads per file, the fastest is kept (default 3)\n"
    "  --dir DIR               write (and keep) the files there instead\n"
    "\n"
    "usage: blobcast bench twins (SCENE.json | --dense N) --out PREFIX [options]\n"
    "  Writes one scene twice, for timing blobcast against POV-Ray as whole processes\n"
    "  (scripts/bench_peers.py): PREFIX.json for blobcast and PREFIX.pov, POV-Ray's `blob` twin\n"
    "  (kernel blob, mode sum only). Node positions are rounded to float first, so both files,\n"
    "  and the .xyz below, hold the same numbers.\n"
    "  --dense N               bench scale's dense block of N unit nodes instead of a scene file\n"
    "  --size N                image side for --dense (default 512)\n"
    "  --xyz                   the nodes in PREFIX.xyz (raw float32, docs/particles.md) behind the\n"
    "                          scene's nodes_file key instead of inline (every node the same R and s)\n";

// OUT.csv for the device of index d in a --device all sweep: OUT.device<d>.csv.
std::string device_csv_path(const std::string& csv, size_t d)
{
  std::string tag = ".device" + std::to_string(d);
  size_t dot = csv.rfind('.');
  size_t slash = csv.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return csv + tag;
  return csv.substr(0, dot) + tag + csv.substr(dot);
}

size_t count_arg(const std::string& opt, const std::string& v)
{
  char* end = nullptr;
  unsigned long long x = std::strtoull(v.c_str(), &end, 10);
  if (v.empty() || v[0] == '-' || *end || x < 1 || x > kMaxNodes)
    usage_fail(opt, ": '", v, "' is not an integer in 1..", kMaxNodes);
  return static_cast<size_t>(x);
}

// Table entries for node counts: 1..kMaxNodes, or also 0 (none: --brute-max 0, no brute-force rows).
std::function<void(const std::string&)> count(const char* option, size_t& out)
{
  return [option, &out](const std::string& v) { out = count_arg(option, v); };
}
std::function<void(const std::string&)> count_or_zero(const char* option, size_t& out)
{
  return [option, &out](const std::string& v) { out = v == "0" ? 0 : count_arg(option, v); };
}

std::vector<std::string> bench_args(int argc, char** argv, int i) { return std::vector<std::string>(argv + i, argv + argc); }

int bench_tradeoff(int argc, char** argv, int i)
{
  std::vector<std::string> scenes;
  std::string csv, plot, device;
  int width = 0, height = 0, repeats = 3;
  std::vector<size_t> dense;  // bench scale's dense blocks
  bool ambient_sweep = false;
  OptionTable t("bench tradeoff", kBenchUsage);
  t.text("--csv", csv).text("--plot", plot).text("--device", device)
      .integer("--width", width, 1, 100000).integer("--height", height, 1, 100000).integer("--repeats", repeats, 1, 999)
      .value("--dense", [&](const std::string& v) { dense.push_back(count_arg("--dense", v)); })
      .flag("--ambient-sweep", [&] { ambient_sweep = true; })
      .positional([&](const std::string& a) { scenes.push_back(a); });
  if (!t.parse(bench_args(argc, argv, i))) return 0;
  if (scenes.empty() && dense.empty()) usage_fail("bench tradeoff: no scene given (see blobcast bench --help)");
  if (csv.empty() && plot.empty()) usage_fail("bench tradeoff: give --csv OUT.csv and/or --plot OUT.png");
  RenderSession session(device);
  ClRuntime& runtime = session.runtime();
  std::printf("bench tradeoff: device: %s\n", runtime.description().c_str());
  std::vector<Scene> loaded;
  SettingsPatch size;
  if (width) size.width = width;
  if (height) size.height = height;
  for (const std::string& path : scenes) {
    SceneSource source;
    source.scene_path = path;
    loaded.push_back(resolve_job_scene(load_patched_scene(source, size), &session));
  }
  for (size_t n : dense) {
    Scene s = scale_scene(ScaleLayout::Dense, n, width ? width : 512);
    if (height) s.camera.height = height;
    validate_scene(s);
    loaded.push_back(s);
  }
  std::vector<TradeoffRow> rows = run_tradeoff(
      session, loaded, ambient_sweep ? ambient_sweep_settings() : default_tradeoff_settings(), repeats, true);
  std::vector<ParetoPoint> points = pareto_points(rows);
  std::printf("bench tradeoff: Pareto front (time summed over %zu scenes):\n", loaded.size());
  const ParetoPoint* newton = nullptr;
  const ParetoPoint* certified = nullptr;
  for (const ParetoPoint& p : points) {
    if (p.on_front) std::printf("  %-55s %8.2f ms  wrong %6.0f  geom p99 %.2e\n", p.setting.label().c_str(), p.ms, p.wrong, p.geometric_p99);
    bool defaults = p.setting.newton_tolerance == 1e-4 && p.setting.max_iterations == 16 && p.setting.tile == 16 &&
                    p.setting.hit_tolerance == 1e-5 && p.setting.k_largest == 0;
    if (defaults && p.setting.method == BC_METHOD_NEWTON) newton = &p;
    if (defaults && p.setting.method == BC_METHOD_NEWTON_INTERVAL) certified = &p;
  }
  if (newton && certified)
    std::printf("bench tradeoff: cost of certainty (defaults): newton+interval / newton = %.3f (%.2f / %.2f ms), "
                "wrong pixels %.0f -> %.0f\n",
                certified->ms / newton->ms, certified->ms, newton->ms, newton->wrong, certified->wrong);
  print_ambient_tradeoff(rows);
  if (!csv.empty()) {
    write_tradeoff_csv(csv, rows);
    std::printf("bench tradeoff: wrote %s\n", csv.c_str());
  }
  if (!plot.empty()) {
    write_pareto_plot(plot, points, std::to_string(loaded.size()) + " scene(s)");
    std::printf("bench tradeoff: wrote %s\n", plot.c_str());
  }
  return 0;
}

int bench_scale(int argc, char** argv, int i)
{
  ScaleOptions opt;
  std::string csv, device;
  size_t max_n = 100000;
  bool povray = true;
  OptionTable t("bench scale", kBenchUsage);
  t.text("--csv", csv).text("--device", device).value("--max-n", count("--max-n", max_n))
      .value("--brute-max", count_or_zero("--brute-max", opt.brute_max)).integer("--size", opt.size, 1, kMaxImageSide)
      .integer("--repeats", opt.repeats, 1, 100000).text("--povray-dir", opt.povray_dir)
      .value("--povray-min", count("--povray-min", opt.povray_min)).flag("--no-povray", [&] { povray = false; });
  if (!t.parse(bench_args(argc, argv, i))) return 0;
  opt.counts.clear();
  for (size_t n = 100; n <= max_n; n *= 10) opt.counts.push_back(n);
  if (opt.counts.empty()) fail("--max-n: ", max_n, " is below the smallest N, 100");
  if (povray) {
    opt.povray = find_povray();
    if (opt.povray.empty())
      std::printf("bench scale: POV-Ray peer skipped: no `povray` on PATH (Debian: apt-get install povray)\n");
    else
      std::printf("bench scale: POV-Ray peer: %s, dense scenes with N >= %zu, +WT2\n", opt.povray.c_str(), opt.povray_min);
  } else {
    std::printf("bench scale: POV-Ray peer skipped: --no-povray\n");
  }
  std::vector<std::string> selectors = bench_device_selectors(device), names;
  std::vector<std::vector<ScaleRow>> per_device;
  for (size_t d = 0; d < selectors.size(); ++d) {
    ClRuntime runtime(selectors[d]);
    names.push_back(runtime.description());
    std::printf("bench scale: device: %s\n", names.back().c_str());
    if (d > 0) opt.povray.clear();  // the peer does not depend on the device: once is enough
    per_device.push_back(run_scale(runtime, opt));
    std::printf("bench scale: %dx%d, fastest of %d after a warm-up; render = kernel dispatch to results; "
                "brute and povray ratios against tiled render + binning\n", opt.size, opt.size, opt.repeats);
    print_scale_table(per_device.back());
    if (!csv.empty()) {
      std::string path = selectors.size() > 1 ? device_csv_path(csv, d) : csv;
      write_scale_csv(path, per_device.back());
      std::printf("bench scale: wrote %s\n", path.c_str());
    }
  }
  if (per_device.size() > 1) {
    std::vector<DeviceFigures> figures;
    for (size_t r = 0; r < per_device[0].size(); ++r) {
      const ScaleRow& row = per_device[0][r];
      DeviceFigures f{std::string(layout_name(row.layout)) + " N=" + std::to_string(row.n) + " render ms", {}};
      for (const auto& rows : per_device) f.values.push_back(r < rows.size() ? rows[r].render_ms : 0);
      figures.push_back(f);
    }
    print_device_comparison("scale", names, figures, "tiled render ms, lower is faster");
  }
  return 0;
}

int bench_throughput(int argc, char** argv, int i)
{
  ThroughputWorkload w;
  std::string device;
  OptionTable t("bench throughput", kBenchUsage);
  t.text("--device", device).integer("--block", w.block_side, 2, 200).integer("--repeats", w.repeats, 1, 100000)
      .value("--evaluations", [&](const std::string& v) {
        w.evaluations = static_cast<uint32_t>(parse_integer("--evaluations", v, 1, 100000));
      });
  if (!t.parse(bench_args(argc, argv, i))) return 0;
  std::vector<std::string> selectors = bench_device_selectors(device), names;
  std::vector<std::vector<ThroughputRow>> per_device;
  for (const std::string& selector : selectors) {
    ClRuntime runtime(selector);
    names.push_back(runtime.description());
    std::printf("bench throughput: device: %s\n", names.back().c_str());
    per_device.push_back(run_throughput(runtime, w, true));
    print_throughput_table(per_device.back());
  }
  if (per_device.size() > 1) {
    std::vector<DeviceFigures> figures;
    for (size_t r = 0; r < per_device[0].size(); ++r) {
      const ThroughputRow& row = per_device[0][r];
      if (row.where.rfind("device", 0) != 0) continue;  // the native rows do not depend on the device
      DeviceFigures f{row.loop + " G terms/s", {}};
      for (const auto& rows : per_device) f.values.push_back(r < rows.size() ? rows[r].terms_per_second() * 1e-9 : 0);
      figures.push_back(f);
    }
    print_device_comparison("throughput", names, figures, "G terms/s, higher is faster");
  }
  return 0;
}

int bench_input(int argc, char** argv, int i)
{
  InputBenchOptions opt;
  OptionTable t("bench input", kBenchUsage);
  t.value("--nodes", count("--nodes", opt.nodes)).value("--particles", count("--particles", opt.particles))
      .integer("--repeats", opt.repeats, 1, 100000).text("--dir", opt.dir);
  if (!t.parse(bench_args(argc, argv, i))) return 0;
  print_input_bench_table(run_input_bench(opt, true));
  return 0;
}

// Both renderers read the same numbers: the .xyz file can hold only float positions.
void round_centres_to_float(Scene& s)
{
  for (SceneNode& n : s.nodes)
    n.centre = glm::dvec3(static_cast<float>(n.centre.x), static_cast<float>(n.centre.y), static_cast<float>(n.centre.z));
}

// PREFIX.xyz and a scene whose nodes_file names it (relative: the scene's folder).
void write_xyz_twin(const Scene& s, const std::string& prefix)
{
  if (s.nodes.empty()) fail("bench twins: --xyz needs at least one node");
  for (const SceneNode& n : s.nodes)
    if (n.radius != s.nodes[0].radius || n.strength != s.nodes[0].strength)
      fail("bench twins: --xyz needs every node to have the same radius and strength (", s.source, " has not)");
  std::string bytes(s.nodes.size() * 3 * sizeof(float), '\0');
  for (size_t k = 0; k < s.nodes.size(); ++k) {
    const float xyz[3] = {static_cast<float>(s.nodes[k].centre.x), static_cast<float>(s.nodes[k].centre.y),
                          static_cast<float>(s.nodes[k].centre.z)};
    std::memcpy(&bytes[k * sizeof(xyz)], xyz, sizeof(xyz));  // the reader takes little-endian: so is every host we build on
  }
  write_file_atomically(prefix + ".xyz", bytes);
  Scene header = s;
  header.nodes.clear();
  nlohmann::json doc = nlohmann::json::parse(scene_to_json(header));
  doc.erase("nodes");
  if (s.lights.empty()) doc.erase("lights");  // generated scenes: the default lights, as an inline scene gets
  doc["nodes_file"] = {{"path", std::filesystem::path(prefix + ".xyz").filename().string()},
                       {"radius", s.nodes[0].radius},
                       {"strength", s.nodes[0].strength}};
  write_file_atomically(prefix + ".json", doc.dump(1) + "\n");
}

int bench_twins(int argc, char** argv, int i)
{
  std::string scene_path, prefix;
  size_t dense = 0;
  int size = 512;
  bool xyz = false;
  OptionTable t("bench twins", kBenchUsage);
  t.text("--out", prefix).value("--dense", count("--dense", dense)).integer("--size", size, 1, kMaxImageSide)
      .flag("--xyz", [&] { xyz = true; })
      .positional([&](const std::string& a) {
        if (!scene_path.empty()) usage_fail("bench twins: one scene at a time ('", scene_path, "' and '", a, "')");
        scene_path = a;
      });
  if (!t.parse(bench_args(argc, argv, i))) return 0;
  if (prefix.empty()) usage_fail("bench twins: give --out PREFIX (see blobcast bench --help)");
  if (scene_path.empty() == (dense == 0)) usage_fail("bench twins: give either a scene file or --dense N");
  Scene s = dense ? scale_scene(ScaleLayout::Dense, dense, size) : load_scene(scene_path);
  round_centres_to_float(s);
  validate_scene(s);
  std::string pov = povray_scene_text(s);  // first: it refuses kernels POV-Ray has no twin of
  if (xyz) write_xyz_twin(s, prefix);
  else write_scene(s, prefix + ".json");
  write_file_atomically(prefix + ".pov", pov);
  std::printf("bench twins: %s: %zu nodes, %dx%d -> %s.json%s, %s.pov\n", s.source.c_str(), s.nodes.size(),
              s.camera.width, s.camera.height, prefix.c_str(), xyz ? (" (+ " + prefix + ".xyz)").c_str() : "",
              prefix.c_str());
  return 0;
}

}  // namespace

int run_bench_command(int argc, char** argv, int first)
{
  if (first >= argc || std::string(argv[first]) == "--help" || std::string(argv[first]) == "-h") {
    std::fputs(kBenchUsage, first >= argc ? stderr : stdout);
    return first >= argc ? 2 : 0;
  }
  std::string what = argv[first];
  if (what == "tradeoff") return bench_tradeoff(argc, argv, first + 1);
  if (what == "scale") return bench_scale(argc, argv, first + 1);
  if (what == "throughput") return bench_throughput(argc, argv, first + 1);
  if (what == "input") return bench_input(argc, argv, first + 1);
  if (what == "twins") return bench_twins(argc, argv, first + 1);
  usage_fail("bench: unknown benchmark '", what, "' (available: tradeoff, scale, throughput, input, twins)");
}

}  // namespace bc
