#include "bench_command.h"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/tradeoff.h"
#include "core/error.h"
#include "render/sph_volumes.h"

namespace bc {
namespace {

const char* kBenchUsage =
    "usage: blobcast bench tradeoff SCENE.json... --csv OUT.csv --plot OUT.png [options]\n"
    "  Sweeps method, Newton tolerance and iteration budget, tile size and the interval\n"
    "  search's hit tolerance; times each setting on the device and judges it against the\n"
    "  double-precision interval-certified host reference.\n"
    "  --width N, --height N   render size (default: each scene's own)\n"
    "  --repeats N             frames per setting, the fastest is kept (default 3)\n"
    "  --device NAME|INDEX     OpenCL device\n";

int integer_arg(const std::string& opt, const std::string& v)
{
  char* end = nullptr;
  long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end || x < 1 || x > 100000) fail(opt, ": '", v, "' is not a positive integer");
  return static_cast<int>(x);
}

int bench_tradeoff(int argc, char** argv, int i)
{
  std::vector<std::string> scenes;
  std::string csv, plot, device;
  int width = 0, height = 0, repeats = 3;
  for (; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(a, ": missing value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kBenchUsage, stdout);
      return 0;
    } else if (a == "--csv") csv = value();
    else if (a == "--plot") plot = value();
    else if (a == "--device") device = value();
    else if (a == "--width") width = integer_arg(a, value());
    else if (a == "--height") height = integer_arg(a, value());
    else if (a == "--repeats") repeats = integer_arg(a, value());
    else if (!a.empty() && a[0] == '-') fail("bench tradeoff: unknown option '", a, "'");
    else scenes.push_back(a);
  }
  if (scenes.empty()) fail("bench tradeoff: no scene given (see blobcast bench --help)");
  if (csv.empty() && plot.empty()) fail("bench tradeoff: give --csv OUT.csv and/or --plot OUT.png");
  ClRuntime runtime(device);
  std::printf("bench tradeoff: device: %s\n", runtime.description().c_str());
  std::vector<Scene> loaded;
  for (const std::string& path : scenes) {
    Scene s = load_scene(path);
    if (width) s.camera.width = width;
    if (height) s.camera.height = height;
    validate_scene(s);
    loaded.push_back(resolve_sph_volumes(s, &runtime));
  }
  std::vector<TradeoffRow> rows = run_tradeoff(runtime, loaded, default_tradeoff_settings(), repeats, true);
  std::vector<ParetoPoint> points = pareto_points(rows);
  std::printf("bench tradeoff: Pareto front (time summed over %zu scenes):\n", loaded.size());
  const ParetoPoint* newton = nullptr;
  const ParetoPoint* certified = nullptr;
  for (const ParetoPoint& p : points) {
    if (p.on_front) std::printf("  %-55s %8.2f ms  wrong %6.0f  geom p99 %.2e\n", p.setting.label().c_str(), p.ms, p.wrong, p.geometric_p99);
    bool defaults = p.setting.newton_tolerance == 1e-4 && p.setting.max_iterations == 16 && p.setting.tile == 16 &&
                    p.setting.hit_tolerance == 1e-5;
    if (defaults && p.setting.method == BC_METHOD_NEWTON) newton = &p;
    if (defaults && p.setting.method == BC_METHOD_NEWTON_INTERVAL) certified = &p;
  }
  if (newton && certified)
    std::printf("bench tradeoff: cost of certainty (defaults): newton+interval / newton = %.3f (%.2f / %.2f ms), "
                "wrong pixels %.0f -> %.0f\n",
                certified->ms / newton->ms, certified->ms, newton->ms, newton->wrong, certified->wrong);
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

}  // namespace

int run_bench_command(int argc, char** argv, int first)
{
  if (first >= argc || std::string(argv[first]) == "--help" || std::string(argv[first]) == "-h") {
    std::fputs(kBenchUsage, first >= argc ? stderr : stdout);
    return first >= argc ? 2 : 0;
  }
  std::string what = argv[first];
  if (what == "tradeoff") return bench_tradeoff(argc, argv, first + 1);
  fail("bench: unknown benchmark '", what, "' (available: tradeoff)");
}

}  // namespace bc
