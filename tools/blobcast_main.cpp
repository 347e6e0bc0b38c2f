// blobcast: the command-line tool. Subcommands: render, devices.
// Errors are exceptions inside the library; this main has the one catch.
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "app/antialiasing.h"
#include "app/frame_sequence.h"
#include "app/render_job.h"
#include "app/render_sequence.h"
#include "cl/cl_runtime.h"
#include "core/module_loader.h"
#include "io/atomic_file.h"
#include "io/image_output.h"
#include "scene/scene.h"
#include "sim_command.h"

namespace {

using namespace bc;

const char* kUsage =
    "usage: blobcast <command> [options]\n"
    "commands:\n"
    "  render SCENE.json -o OUT.png|OUT.exr [...]   render a scene (blobcast render --help)\n"
    "  fit TARGET.obj -o SCENE.json --nodes N [...] fit nodes to a mesh (blobcast fit --help)\n"
    "  devices                                      list OpenCL platforms and devices\n"
    "  bench tradeoff SCENE... --csv F --plot F     the speed-accuracy sweep (blobcast bench --help)\n"
    "  view SCENE.json | PARTICLES [...]            interactive window (blobcast view --help)\n"
    "  sim tank|blend --steps N --out DIR [...]     SPH tank / three-node blend frames (blobcast sim --help)\n"
    "  help                                         this text\n"
    "  --version                                    the version\n";

const char* kRenderUsage =
    "usage: blobcast render SCENE.json -o OUT.png|OUT.exr [-o ...] [options]\n"
    "       blobcast render --particles FILE [--radius R] [--strength S] -o OUT.png [options]\n"
    "  -o PATH                 output; .png: shaded 8-bit image; .exr: R G B A Z N.X N.Y N.Z\n"
    "                          iterations status evaluations flags (float; Z = inf on misses, the\n"
    "                          camera as worldToCamera / worldToNDC); another extension OpenImageIO\n"
    "                          writes (.tif .jpg .hdr ...): the shaded image. Repeat for several.\n"
    "  --stats-json FILE       every figure of the log (device, times, Mrays/s, evaluations per ray,\n"
    "                          hits, fallbacks, unresolved, the camera) as JSON, written atomically\n"
    "  --miss-depth Z          the EXR's Z where the ray misses (default inf; 0 as before 0.5)\n"
    "  --exr-compression C     none rle zips zip piz pxr24 b44 b44a dwaa dwab (default rle: fast;\n"
    "                          zips / zip / piz: 1/3 smaller, 5x slower; pxr24 dwaa dwab are lossy)\n"
    "  --width N, --height N   image size (overrides camera.width/height)\n"
    "  --kernel K, --mode M    field.kernel (poly6 blob wyvill cubic blinn), field.mode (sum ratio sph)\n"
    "  --threshold T           field.threshold\n"
    "  --method M              newton | newton+interval | interval (render.method)\n"
    "  --tile N                tile size in pixels (render.tile)\n"
    "  --newton-tolerance X    Newton step tolerance, relative to the median radius\n"
    "  --max-iterations N      Newton iteration budget per initial guess\n"
    "  --interval-budget N     interval-bound evaluations per ray before 'unresolved'\n"
    "  --k-largest K           sum the K largest terms per grid cell exactly, the rest from an ambient\n"
    "                          grid (the poster's approximation; render.k_largest, 0 = exact, sum/sph)\n"
    "  --ambient-resolution R  the ambient grid's cells along its longest axis (render.ambient_resolution)\n"
    "  --device NAME|INDEX     OpenCL device (also $BLOBCAST_DEVICE; default: a GPU, else the first)\n"
    "  --reference             render with the independent judge (C++, double, every node, certified\n"
    "                          root isolation; docs/correctness.md) instead of OpenCL\n"
    "  --double-reference      render with the render path's own algorithm compiled in double (the\n"
    "                          second check: float against double of one algorithm)\n"
    "  --samples N             anti-aliasing: N rays a pixel (a square: 4, 9, 16 ...) over a regular\n"
    "                          grid of the pixel; colour averaged, A the fraction that hit, Z / N and\n"
    "                          status from the nearest hit\n"
    "  --repeat N              render N times and report the fastest (timing)\n"
    "  --binning B             device (default): tile lists built on the device; host: the reference\n"
    "                          binning on the CPU (the same lists)\n"
    "  --color-by velocity     colour each particle by its speed (material.color_by; the file needs\n"
    "                          per-particle velocity), blended by the field at the surface\n"
    "  --color-range LO,HI     the speeds the colormap spans (material.color_range; default min,max)\n"
    "particles without a scene file (docs/particles.md):\n"
    "  --particles FILE        render the particles of FILE (.vtk .bgeo .ply .xyz .csv) as nodes, with\n"
    "                          kernel cubic, mode sum, threshold 0.5, the default lights and a camera that\n"
    "                          frames them (their bounding sphere in a 40 degree fov_y, 3/4 view, up +y)\n"
    "  --radius R              node radius R for files without a per-particle radius (required then)\n"
    "  --strength S            node strength for files without a per-particle strength (default 1)\n"
    "sequences (docs/particles.md, \"Sequences\"):\n"
    "  --frames F              render frames F: N, FIRST-LAST or FIRST-LAST:STEP. --particles (or the\n"
    "                          scene's nodes_file.path) and every -o hold a printf-style frame number,\n"
    "                          %04d or %d, e.g. --particles 'in/frame_%04d.vtk' -o 'out/frame_%04d.png'.\n"
    "                          One device and kernel for all frames; the camera is framed once from the\n"
    "                          first frame of the range (unless the scene has one). A failed frame is\n"
    "                          reported and the rest go on; the exit code is 1 if any failed. Frames\n"
    "                          whose outputs all exist are skipped.\n"
    "  --force                 render frames whose outputs exist too\n"
    "  --shard I/N             only the frames whose index in the range is I modulo N (render farms);\n"
    "                          default: from $SLURM_ARRAY_TASK_ID and $SLURM_ARRAY_TASK_COUNT when set\n";

// Walks argv; each option's value is checked for presence and form.
class Args {
 public:
  Args(int argc, char** argv, int first) : argv_(argv + first, argv + argc) {}
  bool done() const { return i_ >= argv_.size(); }
  std::string next() { return argv_[i_++]; }
  std::string value(const std::string& opt)
  {
    if (done()) fail(opt, ": missing value");
    return next();
  }
  int integer(const std::string& opt)
  {
    std::string v = value(opt);
    char* end = nullptr;
    long x = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end || x < -2000000000L || x > 2000000000L) fail(opt, ": '", v, "' is not an integer");
    return static_cast<int>(x);
  }
  double number(const std::string& opt)
  {
    std::string v = value(opt);
    char* end = nullptr;
    double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end) fail(opt, ": '", v, "' is not a number");
    return x;
  }

 private:
  std::vector<std::string> argv_;
  size_t i_ = 0;
};

int cmd_devices()
{
  for (const DeviceInfo& d : list_devices())
    std::printf("[%d] %s | %s | %s | %s\n", d.index, d.platform.c_str(), d.name.c_str(), d.type.c_str(),
                d.version.c_str());
  return 0;
}

int cmd_render(Args& args)
{
  RenderRequest request;
  SettingsPatch& patch = request.patch;
  SceneSource& source = request.source;
  std::string device, stats_json;
  bool force = false;
  std::optional<FrameRange> frames;
  std::optional<Shard> shard;
  while (!args.done()) {
    std::string a = args.next();
    if (a == "--help" || a == "-h") {
      std::fputs(kRenderUsage, stdout);
      return 0;
    } else if (a == "-o" || a == "--output") {
      request.outputs.push_back(args.value(a));
    } else if (a == "--stats-json") {
      stats_json = args.value(a);
    } else if (a == "--miss-depth") {
      std::string v = args.value(a);
      char* end = nullptr;
      double z = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || std::isnan(z)) fail("--miss-depth: '", v, "' is not a number (inf, 0, 1e10 ...)");
      request.image_options.miss_depth = static_cast<float>(z);
    } else if (a == "--exr-compression") {
      request.image_options.exr_compression = parse_exr_compression(args.value(a), a);
    } else if (a == "--width") {
      patch.width = args.integer(a);
    } else if (a == "--height") {
      patch.height = args.integer(a);
    } else if (a == "--method") {
      patch.method = parse_method_name(args.value(a), "--method");
    } else if (a == "--kernel") {
      patch.kernel = parse_kernel_name(args.value(a), "--kernel");
    } else if (a == "--mode") {
      patch.mode = parse_mode_name(args.value(a), "--mode");
    } else if (a == "--threshold") {
      patch.threshold = args.number(a);
    } else if (a == "--tile") {
      patch.tile_size = args.integer(a);
    } else if (a == "--newton-tolerance") {
      patch.newton_tolerance = args.number(a);
    } else if (a == "--max-iterations") {
      patch.max_newton_iterations = args.integer(a);
    } else if (a == "--interval-budget") {
      patch.interval_budget = args.integer(a);
    } else if (a == "--k-largest") {
      patch.k_largest = args.integer(a);
    } else if (a == "--ambient-resolution") {
      patch.ambient_resolution = args.integer(a);
    } else if (a == "--particles") {
      source.particles_path = args.value(a);
    } else if (a == "--radius") {
      source.radius = args.number(a);
    } else if (a == "--strength") {
      source.strength = args.number(a);
    } else if (a == "--device") {
      device = args.value(a);
    } else if (a == "--reference") {
      request.engine = RenderEngine::Judge;
    } else if (a == "--double-reference") {
      request.engine = RenderEngine::DoubleReference;
    } else if (a == "--frames") {
      frames = parse_frame_range(args.value(a), a);
    } else if (a == "--shard") {
      shard = parse_shard(args.value(a), a);
    } else if (a == "--force") {
      force = true;
    } else if (a == "--binning") {
      request.binning = parse_binning_name(args.value(a), a);
    } else if (a == "--color-by") {
      std::string v = args.value(a);
      if (v != "velocity") fail("--color-by: '", v, "' is not a colouring (expected velocity)");
      patch.color_by = v;
    } else if (a == "--color-range") {
      std::string v = args.value(a);
      size_t comma = v.find(',');
      char* end = nullptr;
      double lo = comma == std::string::npos ? 0 : std::strtod(v.c_str(), &end);
      bool ok = comma != std::string::npos && end == v.c_str() + comma;
      double hi = ok ? std::strtod(v.c_str() + comma + 1, &end) : 0;
      ok = ok && comma + 1 < v.size() && *end == '\0' && std::isfinite(lo) && std::isfinite(hi);
      if (!ok) fail("--color-range: '", v, "': expected LO,HI (two numbers)");
      if (!(hi > lo)) fail("--color-range: HI ", hi, " must be greater than LO ", lo);
      patch.color_range = std::make_pair(lo, hi);
    } else if (a == "--samples") {
      request.samples = args.integer(a);
      samples_per_side(request.samples, "--samples");
    } else if (a == "--repeat") {
      request.repeat = args.integer(a);
      if (request.repeat < 1 || request.repeat > 1000) fail("--repeat: ", request.repeat, " is outside 1..1000");
    } else if (!a.empty() && a[0] == '-') {
      fail("render: unknown option '", a, "' (see blobcast render --help)");
    } else if (source.scene_path.empty()) {
      source.scene_path = a;
    } else {
      fail("render: more than one scene given ('", source.scene_path, "' and '", a, "')");
    }
  }
  if (!source.scene_path.empty() && !source.particles_path.empty())
    fail("render: give a scene or --particles, not both (a scene file loads particles with \"nodes_file\")");
  if (source.particles_path.empty() && (source.radius || source.strength))
    fail("render: --radius and --strength need --particles (in a scene file: nodes_file.radius and .strength)");
  if (source.scene_path.empty() && source.particles_path.empty())
    fail("render: no scene given: give SCENE.json or --particles FILE (see blobcast render --help)");
  if (request.outputs.empty()) fail("render: no output given: add -o OUT.png or -o OUT.exr");
  RenderSession session(device);
  if (frames) {
    if (!stats_json.empty()) fail("render: --stats-json is for a single render, not --frames");
    return render_sequence(session, {request, *frames, shard, force}) ? 1 : 0;
  }
  if (shard) fail("render: --shard needs --frames (a sequence to divide)");
  if (force) fail("render: --force needs --frames (a single render always writes its outputs)");
  if (has_frame_pattern(source.particles_path) && !std::filesystem::exists(source.particles_path))
    fail("--particles: '", source.particles_path,
         "' has a frame number pattern: give --frames FIRST-LAST to render a sequence");
  if (!stats_json.empty()) check_output_folder(stats_json);

  RenderResult result = run_render_job(session, request, stdout);
  if (!stats_json.empty()) {
    write_file_atomically(stats_json, render_stats_json(result).dump(2) + "\n");
    std::printf("blobcast: wrote %s\n", stats_json.c_str());
  }
  return 0;
}

// fit (Ceres), view (GLFW + OpenGL) and bench (OpenImageIO) live in modules loaded on demand
// (core/module_loader.h): the other commands never load their libraries.
int run_module_command(const char* module_file, int argc, char** argv)
{
  auto* entry = module_function<CommandEntry>(module_file, kCommandEntrySymbol, std::string("blobcast ") + argv[1]);
  return entry(argc, argv);
}

}  // namespace

int main(int argc, char** argv)
{
  try {
    if (argc < 2) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    std::string cmd = argv[1];
    Args args(argc, argv, 2);
    if (cmd == "render") return cmd_render(args);
    if (cmd == "devices") return cmd_devices();
    if (cmd == "bench") return run_module_command("blobcast-bench.so", argc, argv);
    if (cmd == "fit") return run_module_command("blobcast-fit.so", argc, argv);
    if (cmd == "view") return run_module_command("blobcast-view.so", argc, argv);
    if (cmd == "sim") return run_sim_command(std::vector<std::string>(argv + 2, argv + argc));
    if (cmd == "--version" || cmd == "version") {
      std::printf("blobcast %s\n", BLOBCAST_VERSION);
      return 0;
    }
    if (cmd == "help" || cmd == "--help" || cmd == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    std::fprintf(stderr, "blobcast: unknown command '%s'\n%s", cmd.c_str(), kUsage);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "blobcast: error: %s\n", e.what());
    return 1;
  }
}
