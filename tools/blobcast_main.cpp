// blobcast: the command-line tool. Subcommands: render, devices.
// Errors are exceptions inside the library; this main has the one catch.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "bench_command.h"
#include "cl/cl_runtime.h"
#include "io/image_output.h"
#include "io/particle_reader.h"
#include "render/frame_setup.h"
#include "render/renderer.h"
#include "render/sph_volumes.h"
#include "scene/scene.h"
#include "fit/fit_command.h"

namespace {

using namespace bc;

const char* kUsage =
    "usage: blobcast <command> [options]\n"
    "commands:\n"
    "  render SCENE.json -o OUT.png|OUT.exr [...]   render a scene (blobcast render --help)\n"
    "  fit TARGET.obj -o SCENE.json --nodes N [...] fit nodes to a mesh (blobcast fit --help)\n"
    "  devices                                      list OpenCL platforms and devices\n"
    "  bench tradeoff SCENE... --csv F --plot F     the speed-accuracy sweep (blobcast bench --help)\n"
    "  help                                         this text\n";

const char* kRenderUsage =
    "usage: blobcast render SCENE.json -o OUT.png|OUT.exr [-o ...] [options]\n"
    "       blobcast render --particles FILE [--radius R] [--strength S] -o OUT.png [options]\n"
    "  -o PATH                 output; .png: shaded 8-bit image; .exr: R G B A Z N.X N.Y N.Z\n"
    "                          iterations status evaluations (float). Repeat for several.\n"
    "  --width N, --height N   image size (overrides camera.width/height)\n"
    "  --kernel K, --mode M    field.kernel (poly6 blob wyvill cubic blinn), field.mode (sum ratio sph)\n"
    "  --threshold T           field.threshold\n"
    "  --method M              newton | newton+interval | interval (render.method)\n"
    "  --tile N                tile size in pixels (render.tile)\n"
    "  --newton-tolerance X    Newton step tolerance, relative to the median radius\n"
    "  --max-iterations N      Newton iteration budget per initial guess\n"
    "  --interval-budget N     interval-bound evaluations per ray before 'unresolved'\n"
    "  --device NAME|INDEX     OpenCL device (also $BLOBCAST_DEVICE; default: a GPU, else the first)\n"
    "  --reference             render with the host reference (C++, double) instead of OpenCL\n"
    "  --repeat N              render N times and report the fastest (timing)\n"
    "particles without a scene file (docs/particles.md):\n"
    "  --particles FILE        render the particles of FILE (.vtk .bgeo .ply .xyz .csv) as nodes, with\n"
    "                          kernel cubic, mode sum, threshold 0.5, the default lights and a camera that\n"
    "                          frames them (their bounding sphere in a 40 degree fov_y, 3/4 view, up +y)\n"
    "  --radius R              node radius R for files without a per-particle radius (required then)\n"
    "  --strength S            node strength for files without a per-particle strength (default 1)\n";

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
  std::string scene_path, device, particles_path;
  std::optional<double> radius;
  std::optional<double> strength;
  std::vector<std::string> outputs;
  bool reference = false;
  int repeat = 1;
  std::vector<std::function<void(Scene&)>> overrides;
  while (!args.done()) {
    std::string a = args.next();
    if (a == "--help" || a == "-h") {
      std::fputs(kRenderUsage, stdout);
      return 0;
    } else if (a == "-o" || a == "--output") {
      outputs.push_back(args.value(a));
    } else if (a == "--width") {
      int v = args.integer(a);
      overrides.push_back([v](Scene& s) { s.camera.width = v; });
    } else if (a == "--height") {
      int v = args.integer(a);
      overrides.push_back([v](Scene& s) { s.camera.height = v; });
    } else if (a == "--method") {
      int v = parse_method_name(args.value(a), "--method");
      overrides.push_back([v](Scene& s) { s.render.method = v; });
    } else if (a == "--kernel") {
      int v = parse_kernel_name(args.value(a), "--kernel");
      overrides.push_back([v](Scene& s) { s.field.kernel = v; });
    } else if (a == "--mode") {
      int v = parse_mode_name(args.value(a), "--mode");
      overrides.push_back([v](Scene& s) { s.field.mode = v; });
    } else if (a == "--threshold") {
      double v = args.number(a);
      overrides.push_back([v](Scene& s) { s.field.threshold = v; });
    } else if (a == "--tile") {
      int v = args.integer(a);
      overrides.push_back([v](Scene& s) { s.render.tile_size = v; });
    } else if (a == "--newton-tolerance") {
      double v = args.number(a);
      overrides.push_back([v](Scene& s) { s.render.newton_tolerance = v; });
    } else if (a == "--max-iterations") {
      int v = args.integer(a);
      overrides.push_back([v](Scene& s) { s.render.max_newton_iterations = v; });
    } else if (a == "--interval-budget") {
      int v = args.integer(a);
      overrides.push_back([v](Scene& s) { s.render.interval_budget = v; });
    } else if (a == "--particles") {
      particles_path = args.value(a);
    } else if (a == "--radius") {
      radius = args.number(a);
    } else if (a == "--strength") {
      strength = args.number(a);
    } else if (a == "--device") {
      device = args.value(a);
    } else if (a == "--reference") {
      reference = true;
    } else if (a == "--repeat") {
      repeat = args.integer(a);
      if (repeat < 1 || repeat > 1000) fail("--repeat: ", repeat, " is outside 1..1000");
    } else if (!a.empty() && a[0] == '-') {
      fail("render: unknown option '", a, "' (see blobcast render --help)");
    } else if (scene_path.empty()) {
      scene_path = a;
    } else {
      fail("render: more than one scene given ('", scene_path, "' and '", a, "')");
    }
  }
  if (!scene_path.empty() && !particles_path.empty())
    fail("render: give a scene or --particles, not both (a scene file loads particles with \"nodes_file\")");
  if (particles_path.empty() && (radius || strength))
    fail("render: --radius and --strength need --particles (in a scene file: nodes_file.radius and .strength)");
  if (scene_path.empty() && particles_path.empty())
    fail("render: no scene given: give SCENE.json or --particles FILE (see blobcast render --help)");
  if (outputs.empty()) fail("render: no output given: add -o OUT.png or -o OUT.exr");

  Scene scene;
  if (!particles_path.empty()) {
    auto t0 = std::chrono::steady_clock::now();
    ParticleSet particles = read_particles(particles_path);
    double read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("blobcast: read %zu particles from %s in %.3f s (per-particle:%s%s%s%s)\n", particles.positions.size(),
                particles_path.c_str(), read_seconds, particles.radius.empty() ? "" : " radius",
                particles.strength.empty() ? "" : " strength", particles.velocity.empty() ? "" : " velocity",
                particles.radius.empty() && particles.strength.empty() && particles.velocity.empty() ? " none" : "");
    scene = particle_scene(particles, radius, strength.value_or(1.0));
    scene_path = particles_path;
    const Camera& c = scene.camera;
    std::printf("blobcast: camera framed: position [%g, %g, %g], look_at [%g, %g, %g], fov_y %g\n", c.position.x,
                c.position.y, c.position.z, c.look_at.x, c.look_at.y, c.look_at.z, c.fov_y);
  } else {
    scene = load_scene(scene_path);
  }
  for (auto& o : overrides) o(scene);
  validate_scene(scene);
  std::unique_ptr<ClRuntime> runtime;
  if (!reference) {
    runtime = std::make_unique<ClRuntime>(device);
    std::printf("blobcast: device: %s\n", runtime->description().c_str());
  }
  if (scene.field.mode == BC_MODE_SPH) {
    double seconds = 0;
    scene = resolve_sph_volumes(scene, runtime.get(), &seconds);
    std::printf("blobcast: sph: normalised volumes of %zu particles in %.4f s (%s)\n", scene.nodes.size(), seconds,
                runtime ? "device" : "host reference");
  }
  FrameSetup frame = prepare_frame(scene);
  const RenderParams& p = frame.params;
  std::printf("blobcast: scene %s: %zu nodes, %s/%s, T = %g, %dx%d, tile %d, method %s\n", scene_path.c_str(),
              scene.nodes.size(), kernel_name(p.kernel_family), mode_name(p.field_mode), scene.field.threshold,
              p.width, p.height, p.tile_size, method_name(p.method));

  RenderedImage img;
  if (reference) {
    std::printf("blobcast: device: host reference (C++, double precision, 2 threads)\n");
    img = render_reference(frame, Precision::Double, false).image;
    img.stats.binning_seconds = frame.binning_seconds;
    img.stats.tile_entries = frame.bins.node_index.size();
  } else {
    DeviceRenderer renderer(*runtime);
    for (int r = 0; r < repeat; ++r) {
      RenderedImage next = renderer.render(frame);
      if (r == 0 || next.stats.kernel_seconds < img.stats.kernel_seconds) img = std::move(next);
      if (r == 0)
        std::printf("blobcast: kernel variant: %s (%s in %.2f s)\n", renderer.build_options().c_str(),
                    runtime->last_build_was_cached() ? "loaded from cache" : "built", img.stats.build_seconds);
    }
  }
  const RenderStats& s = img.stats;
  double seconds = s.binning_seconds + s.kernel_seconds;
  std::printf("blobcast: rendered in %.4f s (binning %.4f s, %zu tile entries; render %.4f s%s): %.2f Mrays/s\n",
              seconds, s.binning_seconds, s.tile_entries, s.kernel_seconds, repeat > 1 ? ", fastest" : "",
              s.rays / seconds * 1e-6);
  std::printf("blobcast: %.2f field evaluations/ray, %.2f Newton iterations/ray\n", s.mean_evaluations,
              s.mean_iterations);
  std::printf("blobcast: %zu hits (%zu by Newton, %zu certified by interval), %zu rays fell back, %zu unresolved%s\n",
              s.hits, s.newton_hits, s.interval_hits, s.fell_back, s.unresolved,
              s.streamed ? (", " + std::to_string(s.streamed) + " rays streamed past the ray cache").c_str() : "");
  for (const std::string& out : outputs) {
    write_image(out, img);
    std::printf("blobcast: wrote %s\n", out.c_str());
  }
  if (s.unresolved) std::fprintf(stderr, "blobcast: warning: %zu pixels unresolved (status 3 in the EXR)\n", s.unresolved);
  return 0;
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
    if (cmd == "bench") return run_bench_command(argc, argv, 2);
    if (cmd == "fit") return run_fit_command(std::vector<std::string>(argv + 2, argv + argc));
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
