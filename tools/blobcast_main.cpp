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
#include "app/command_line.h"
#include "app/frame_sequence.h"
#include "app/render_job.h"
#include "app/render_sequence.h"
#include "cl/cl_runtime.h"
#include "core/module_loader.h"
#include "io/atomic_file.h"
#include "io/image_output.h"
#include "render/kernel_layout.h"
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
    "  --version                                    the version\n"
    "options take --opt VALUE or --opt=VALUE; every command has --help.\n"
    "exit status: 0 done; 1 the run failed (an input, a file, the device); 2 the command line is wrong.\n";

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
    "  --exr-compression C     none rle zips zip piz pxr24 b44 b44a dwaa dwab (default none: fastest;\n"
    "                          rle: 1/2 the size, 3x slower; zips / zip / piz: 1/3, 10x slower;\n"
    "                          pxr24 dwaa dwab are lossy)\n"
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
    "  --binning B             auto (default): on the CPU up to 200000 nodes, else on the device;\n"
    "                          device: tile lists built on the device; host: the reference binning\n"
    "                          on the CPU (the same lists)\n"
    "  --color-by velocity     colour each particle by its speed (material.color_by; the file needs\n"
    "                          per-particle velocity), blended by the field at the surface\n"
    "  --color-range LO,HI     the speeds the colormap spans (material.color_range; default min,max)\n"
    "particles without a scene file (docs/particles.md):\n"
    "  --particles FILE        render the particles of FILE (.vtk .vtu .vtp .bgeo .ply .xyz .csv .npy)\n"
    "                          as nodes, with kernel cubic, mode sum, threshold 0.5, the default lights\n"
    "                          and a camera that frames them (their bounding sphere in a 40 degree\n"
    "                          fov_y, 3/4 view, up +y)\n"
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

const char* kDevicesUsage =
    "usage: blobcast devices\n"
    "  Lists the OpenCL platforms and devices: [index] platform | device | type | version. render,\n"
    "  view, sim, bench and fit take --device NAME|INDEX (a substring of the name, or the index).\n";

int cmd_devices(const std::vector<std::string>& args)
{
  if (!OptionTable("devices", kDevicesUsage).parse(args)) return 0;
  for (const DeviceInfo& d : list_devices())
    std::printf("[%d] %s | %s | %s | %s | render: %s\n", d.index, d.platform.c_str(), d.name.c_str(),
                d.type.c_str(), d.version.c_str(), device_layout_summary(d).c_str());
  return 0;
}

int cmd_render(const std::vector<std::string>& args)
{
  RenderRequest request;
  SettingsPatch& patch = request.patch;
  SceneSource& source = request.source;
  std::string device, stats_json;
  bool force = false;
  std::optional<FrameRange> frames;
  std::optional<Shard> shard;
  OptionTable t("render", kRenderUsage);
  t.value("-o|--output", [&](const std::string& v) { request.outputs.push_back(v); })
      .text("--stats-json", stats_json)
      .value("--miss-depth", [&](const std::string& v) {
        request.image_options.miss_depth = static_cast<float>(parse_number("--miss-depth", v));
      })
      .value("--exr-compression", [&](const std::string& v) {
        request.image_options.exr_compression = as_usage([&] { return parse_exr_compression(v, "--exr-compression"); });
      })
      .integer("--width", patch.width, -2000000000L, 2000000000L)
      .integer("--height", patch.height, -2000000000L, 2000000000L)
      .value("--method", [&](const std::string& v) { patch.method = as_usage([&] { return parse_method_name(v, "--method"); }); })
      .value("--kernel", [&](const std::string& v) { patch.kernel = as_usage([&] { return parse_kernel_name(v, "--kernel"); }); })
      .value("--mode", [&](const std::string& v) { patch.mode = as_usage([&] { return parse_mode_name(v, "--mode"); }); })
      .number("--threshold", patch.threshold)
      .integer("--tile", patch.tile_size, -2000000000L, 2000000000L)
      .number("--newton-tolerance", patch.newton_tolerance)
      .integer("--max-iterations", patch.max_newton_iterations, -2000000000L, 2000000000L)
      .integer("--interval-budget", patch.interval_budget, -2000000000L, 2000000000L)
      .integer("--k-largest", patch.k_largest, -2000000000L, 2000000000L)
      .integer("--ambient-resolution", patch.ambient_resolution, -2000000000L, 2000000000L)
      .text("--particles", source.particles_path)
      .number("--radius", source.radius)
      .number("--strength", source.strength)
      .text("--device", device)
      .flag("--reference", [&] { request.engine = RenderEngine::Judge; })
      .flag("--double-reference", [&] { request.engine = RenderEngine::DoubleReference; })
      .value("--frames", [&](const std::string& v) { frames = as_usage([&] { return parse_frame_range(v, "--frames"); }); })
      .value("--shard", [&](const std::string& v) { shard = as_usage([&] { return parse_shard(v, "--shard"); }); })
      .flag("--force", [&] { force = true; })
      .value("--binning", [&](const std::string& v) { request.binning = as_usage([&] { return parse_binning_name(v, "--binning"); }); })
      .value("--color-by", [&](const std::string& v) {
        if (v != "velocity") usage_fail("--color-by: '", v, "' is not a colouring (expected velocity)");
        patch.color_by = v;
      })
      .value("--color-range", [&](const std::string& v) {
        size_t comma = v.find(',');
        char* end = nullptr;
        double lo = comma == std::string::npos ? 0 : std::strtod(v.c_str(), &end);
        bool ok = comma != std::string::npos && end == v.c_str() + comma;
        double hi = ok ? std::strtod(v.c_str() + comma + 1, &end) : 0;
        ok = ok && comma + 1 < v.size() && *end == '\0' && std::isfinite(lo) && std::isfinite(hi);
        if (!ok) usage_fail("--color-range: '", v, "': expected LO,HI (two numbers)");
        if (!(hi > lo)) usage_fail("--color-range: HI ", hi, " must be greater than LO ", lo);
        patch.color_range = std::make_pair(lo, hi);
      })
      .value("--samples", [&](const std::string& v) {
        request.samples = static_cast<int>(parse_integer("--samples", v, 1, kMaxSamples));
        as_usage([&] { return samples_per_side(request.samples, "--samples"); });
      })
      .integer("--repeat", request.repeat, 1, 1000)
      .positional([&](const std::string& a) {
        if (!source.scene_path.empty())
          usage_fail("render: more than one scene given ('", source.scene_path, "' and '", a, "')");
        source.scene_path = a;
      });
  if (!t.parse(args)) return 0;
  if (!source.scene_path.empty() && !source.particles_path.empty())
    usage_fail("render: give a scene or --particles, not both (a scene file loads particles with \"nodes_file\")");
  if (source.particles_path.empty() && (source.radius || source.strength))
    usage_fail("render: --radius and --strength need --particles (in a scene file: nodes_file.radius and .strength)");
  if (source.scene_path.empty() && source.particles_path.empty())
    usage_fail("render: no scene given: give SCENE.json or --particles FILE (see blobcast render --help)");
  if (request.outputs.empty()) usage_fail("render: no output given: add -o OUT.png or -o OUT.exr");
  request.keep_pixels = false;  // written and counted, never looked at again (frames too)
  RenderSession session(device);
  if (frames) {
    if (!stats_json.empty()) usage_fail("render: --stats-json is for a single render, not --frames");
    return render_sequence(session, {request, *frames, shard, force}) ? 1 : 0;
  }
  if (shard) usage_fail("render: --shard needs --frames (a sequence to divide)");
  if (force) usage_fail("render: --force needs --frames (a single render always writes its outputs)");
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

// The library's messages name settings (camera.width, render.tile); on the command line they
// are flags. Only the CLI knows the map: the flags of the settings a message names.
std::string flag_hint(const std::string& message)
{
  static const std::pair<const char*, const char*> kSettingFlags[] = {
      {"camera.width", "--width"},           {"camera.height", "--height"},
      {"render.tile", "--tile"},             {"render.method", "--method"},
      {"render.newton_tolerance", "--newton-tolerance"}, {"render.max_iterations", "--max-iterations"},
      {"render.interval_budget", "--interval-budget"},   {"render.k_largest", "--k-largest"},
      {"render.ambient_resolution", "--ambient-resolution"}, {"render.samples", "--samples"},
      {"field.kernel", "--kernel"},          {"field.mode", "--mode"},
      {"field.threshold", "--threshold"},    {"material.color_by", "--color-by"},
      {"material.color_range", "--color-range"}, {"device selector", "--device"}};
  std::string hint;
  for (const auto& [setting, flag] : kSettingFlags)
    if (message.find(setting) != std::string::npos && hint.find(flag) == std::string::npos)
      hint += std::string(hint.empty() ? "" : ", ") + setting + ": " + flag;
  return hint.empty() ? "" : " (on the command line: " + hint + ")";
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
    std::vector<std::string> args(argv + 2, argv + argc);
    if (cmd == "render") return cmd_render(args);
    if (cmd == "devices") return cmd_devices(args);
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
    std::fprintf(stderr, "blobcast: error: %s%s\n", e.what(), flag_hint(e.what()).c_str());
    return exit_status_of(e);  // 2: the command line is wrong; 1: the run failed
  }
}
