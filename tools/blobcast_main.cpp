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

#include "judge/reference_compare.h"
#include "cl/cl_runtime.h"
#include "core/module_loader.h"
#include "io/image_output.h"
#include "io/particle_reader.h"
#include "render/frame_sequence.h"
#include "render/ambient_render.h"
#include "render/frame_setup.h"
#include "render/kernel_layout.h"
#include "render/renderer.h"
#include "render/sph_volumes.h"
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
    "  help                                         this text\n";

const char* kRenderUsage =
    "usage: blobcast render SCENE.json -o OUT.png|OUT.exr [-o ...] [options]\n"
    "       blobcast render --particles FILE [--radius R] [--strength S] -o OUT.png [options]\n"
    "  -o PATH                 output; .png: shaded 8-bit image; .exr: R G B A Z N.X N.Y N.Z\n"
    "                          iterations status evaluations (float); another extension OpenImageIO\n"
    "                          writes (.tif .jpg .hdr ...): the shaded image. Repeat for several.\n"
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
  for (const DeviceInfo& d : list_devices()) {
    std::printf("[%d] %s | %s | %s | %s | render: %s\n", d.index, d.platform.c_str(), d.name.c_str(),
                d.type.c_str(), d.version.c_str(), device_layout_summary(d).c_str());
  }
  return 0;
}

// blobcast render --frames: one runtime and kernel for the whole sequence, a fixed camera,
// per-frame failures reported without stopping the rest (docs/particles.md, "Sequences").
// The host renderers: --reference (the independent judge), --double-reference (ray_math.h in double).
enum class HostRender { None, Judge, Double };

const char* host_render_description(HostRender kind)
{
  return kind == HostRender::Judge ? "independent judge (C++, double precision, every node, 2 threads)"
                                   : "double render (the render path's algorithm in C++ double, 2 threads)";
}

RenderedImage render_on_host(HostRender kind, const Scene& scene, const FrameSetup& frame)
{
  if (kind == HostRender::Judge && scene.render.k_largest > 0)
    std::printf("blobcast: the judge renders the exact field, not render.k_largest's approximation "
                "(--double-reference renders that)\n");
  RenderedImage img = kind == HostRender::Judge ? render_judge_image(scene, frame) : render_host_reference(frame);
  img.stats.binning_seconds = frame.binning_seconds;
  img.stats.tile_entries = frame.bins.node_index.size();
  return img;
}

struct SequenceRequest {
  std::string scene_path, particles_path, device;
  std::optional<double> radius, strength;
  std::vector<std::string> outputs;
  HostRender host_render = HostRender::None;
  bool force = false;
  int repeat = 1;
  std::vector<std::function<void(Scene&)>>* overrides = nullptr;
  FrameRange range;
  std::optional<Shard> shard;
  Binning binning = Binning::Device;
  ImageWriteOptions image_options;
};

int render_sequence(const SequenceRequest& q)
{
  namespace fs = std::filesystem;
  // The input pattern: --particles, or the scene's nodes_file.path.
  std::string pattern;
  nlohmann::json scene_doc;
  bool scene_has_camera = false;
  if (!q.particles_path.empty()) {
    pattern = q.particles_path;
    check_frame_pattern(pattern, "--particles");
  } else {
    std::ifstream in(q.scene_path, std::ios::binary);
    if (!in) fail(q.scene_path, ": cannot open the scene file");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    scene_doc = nlohmann::json::parse(text, nullptr, false);
    if (scene_doc.is_discarded()) parse_scene(text, q.scene_path);  // throws the parser's message
    if (!scene_doc.is_object() || !scene_doc.contains("nodes_file") || !scene_doc["nodes_file"].is_object() ||
        !scene_doc["nodes_file"].contains("path") || !scene_doc["nodes_file"]["path"].is_string())
      fail(q.scene_path, ": --frames needs nodes_file.path in the scene, with the frame number in it (frame_%04d.vtk)");
    pattern = scene_doc["nodes_file"]["path"].get<std::string>();
    check_frame_pattern(pattern, q.scene_path + ": nodes_file.path");
    scene_has_camera = scene_doc.contains("camera");
  }
  for (const std::string& o : q.outputs) {
    check_frame_pattern(o, "-o");
    check_image_format(o);  // the frame number is in the name, not the extension
  }
  Shard shard = q.shard ? *q.shard : shard_from_slurm().value_or(Shard{});
  std::vector<int> all = range_frames(q.range);
  std::vector<int> mine = shard_frames(all, shard);

  auto input_of = [&](int frame) {
    std::string path = expand_frame_pattern(pattern, frame, "--particles");
    if (q.particles_path.empty() && fs::path(path).is_relative())
      path = (fs::path(q.scene_path).parent_path() / path).string();
    return path;
  };
  std::vector<FrameJob> jobs;
  for (int f : mine) {
    FrameJob job{f, input_of(f), {}};
    for (const std::string& o : q.outputs) job.outputs.push_back(expand_frame_pattern(o, f, "-o"));
    jobs.push_back(job);
  }
  std::printf("blobcast: sequence: frames %s of %s (%zu frames)", range_text(q.range).c_str(), pattern.c_str(),
              all.size());
  if (shard.count > 1 || !shard.origin.empty())
    std::printf(", shard %d/%d (%s): %zu frames", shard.index, shard.count, shard.origin.c_str(), mine.size());
  std::printf("\n");
  size_t pending = 0;
  for (const FrameJob& j : jobs) pending += q.force || !frame_complete(j);
  if (jobs.empty()) {
    std::printf("blobcast: no frames in this shard\n");
    return 0;
  }

  // One frame's scene, before the fixed camera and the overrides.
  auto frame_scene = [&](int frame) -> Scene {
    if (!q.particles_path.empty()) {
      ParticleSet particles = read_particles(input_of(frame));
      return particle_scene(particles, q.radius, q.strength.value_or(1.0));
    }
    nlohmann::json doc = scene_doc;
    doc["nodes_file"]["path"] = expand_frame_pattern(pattern, frame, "nodes_file.path");
    return parse_scene(doc.dump(), q.scene_path);
  };

  std::optional<Camera> camera;
  std::unique_ptr<ClRuntime> runtime;
  std::unique_ptr<DeviceRenderer> renderer;
  if (pending) {
    // Fail early, not once per frame, on a missing output folder.
    for (const FrameJob& j : jobs) {
      if (!q.force && frame_complete(j)) continue;
      for (const std::string& o : j.outputs) check_image_output(o);
      break;
    }
    if (!scene_has_camera) {
      // The first readable frame of the whole range (not of this shard), so all shards agree.
      std::string first_error;
      for (int f : all) {
        try {
          camera = frame_scene(f).camera;
        } catch (const std::exception& e) {
          if (first_error.empty()) first_error = e.what();
          std::fprintf(stderr, "blobcast: warning: camera: frame %d cannot be read (%s); framing from the next\n", f,
                       e.what());
          continue;
        }
        std::printf("blobcast: camera framed from frame %d, fixed for the sequence: position [%g, %g, %g], "
                    "look_at [%g, %g, %g], fov_y %g\n",
                    f, camera->position.x, camera->position.y, camera->position.z, camera->look_at.x,
                    camera->look_at.y, camera->look_at.z, camera->fov_y);
        break;
      }
      if (!camera) fail("--frames ", range_text(q.range), ": no frame could be read to frame the camera; the first: ", first_error);
    }
    if (q.host_render == HostRender::None) {
      runtime = std::make_unique<ClRuntime>(q.device);
      renderer = std::make_unique<DeviceRenderer>(*runtime);
      std::printf("blobcast: device: %s\n", runtime->description().c_str());
    } else {
      std::printf("blobcast: device: %s\n", host_render_description(q.host_render));
    }
  }
  std::fflush(stdout);

  bool first_render = true;
  size_t unresolved_frames = 0;
  auto render_one = [&](const FrameJob& job) -> std::string {
    Scene scene = frame_scene(job.frame);
    if (camera) {
      Camera c = *camera;
      c.width = scene.camera.width;
      c.height = scene.camera.height;
      scene.camera = c;
    }
    for (auto& o : *q.overrides) o(scene);
    validate_scene(scene);
    if (scene.field.mode == BC_MODE_SPH) scene = resolve_sph_volumes(scene, runtime.get());
    FrameSetup frame = prepare_frame(scene, q.host_render != HostRender::None ? Binning::Host : q.binning);
    RenderedImage img;
    if (q.host_render != HostRender::None) {
      img = render_on_host(q.host_render, scene, frame);
    } else {
      for (int r = 0; r < q.repeat; ++r) {
        RenderedImage next = renderer->render(frame);
        if (r == 0 || next.stats.kernel_seconds < img.stats.kernel_seconds) img = std::move(next);
      }
      if (first_render)
        std::printf("blobcast: kernel variant: %s (%s in %.2f s)\n", renderer->build_options().c_str(),
                    runtime->last_build_was_cached() ? "loaded from cache" : "built", img.stats.build_seconds);
    }
    first_render = false;
    const RenderStats& s = img.stats;
    std::string wrote;
    for (const std::string& out : job.outputs) {
      write_image(out, img, q.image_options);
      wrote += (wrote.empty() ? "" : ", ") + out;
    }
    std::printf("blobcast: frame %d: %zu nodes from %s, %dx%d, render %.4f s, %zu hits, %zu unresolved; wrote %s\n",
                job.frame, scene.nodes.size(), job.input.c_str(), frame.params.width, frame.params.height,
                s.binning_seconds + s.kernel_seconds, s.hits, s.unresolved, wrote.c_str());
    if (s.unresolved) ++unresolved_frames;
    return std::to_string(scene.nodes.size()) + " nodes";
  };

  SequenceSummary sum = run_sequence(jobs, q.force, render_one, stderr, isatty(fileno(stderr)));
  std::printf("blobcast: sequence done in %.2f s: %zu rendered, %zu skipped%s, %zu failed (of %zu frames)\n",
              sum.seconds, sum.rendered, sum.skipped,
              sum.skipped ? " (their outputs exist; --force renders them again)" : "", sum.failed.size(), jobs.size());
  std::fflush(stdout);
  if (unresolved_frames)
    std::fprintf(stderr, "blobcast: warning: %zu frames have unresolved pixels (status 3 in the EXR)\n",
                 unresolved_frames);
  if (sum.failed.empty()) return 0;
  std::fprintf(stderr, "blobcast: error: %zu of %zu frames failed:", sum.failed.size(), jobs.size());
  for (const auto& [job, why] : sum.failed) std::fprintf(stderr, " %d", job.frame);
  std::fprintf(stderr, "\n");
  for (const auto& [job, why] : sum.failed) std::fprintf(stderr, "  frame %d: %s\n", job.frame, why.c_str());
  return 1;
}

int cmd_render(Args& args)
{
  std::string scene_path, device, particles_path;
  std::optional<double> radius;
  std::optional<double> strength;
  std::vector<std::string> outputs;
  HostRender host_render = HostRender::None;
  bool force = false;
  std::optional<FrameRange> frames;
  std::optional<Shard> shard;
  int repeat = 1;
  Binning binning = Binning::Device;  // --binning
  ImageWriteOptions image_options;
  std::vector<std::function<void(Scene&)>> overrides;
  while (!args.done()) {
    std::string a = args.next();
    if (a == "--help" || a == "-h") {
      std::fputs(kRenderUsage, stdout);
      return 0;
    } else if (a == "-o" || a == "--output") {
      outputs.push_back(args.value(a));
    } else if (a == "--exr-compression") {
      image_options.exr_compression = parse_exr_compression(args.value(a), a);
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
    } else if (a == "--k-largest") {
      int v = args.integer(a);
      overrides.push_back([v](Scene& s) { s.render.k_largest = v; });
    } else if (a == "--ambient-resolution") {
      int v = args.integer(a);
      overrides.push_back([v](Scene& s) { s.render.ambient_resolution = v; });
    } else if (a == "--particles") {
      particles_path = args.value(a);
    } else if (a == "--radius") {
      radius = args.number(a);
    } else if (a == "--strength") {
      strength = args.number(a);
    } else if (a == "--device") {
      device = args.value(a);
    } else if (a == "--reference") {
      host_render = HostRender::Judge;
    } else if (a == "--double-reference") {
      host_render = HostRender::Double;
    } else if (a == "--frames") {
      frames = parse_frame_range(args.value(a), a);
    } else if (a == "--shard") {
      shard = parse_shard(args.value(a), a);
    } else if (a == "--force") {
      force = true;
    } else if (a == "--binning") {
      binning = parse_binning_name(args.value(a), a);
    } else if (a == "--color-by") {
      std::string v = args.value(a);
      if (v != "velocity") fail("--color-by: '", v, "' is not a colouring (expected velocity)");
      overrides.push_back([v](Scene& s) { s.material.color_by = v; });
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
      overrides.push_back([lo, hi](Scene& s) { s.material.color_range = std::make_pair(lo, hi); });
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
  if (frames) {
    SequenceRequest q{scene_path, particles_path, device, radius, strength, outputs, host_render, force, repeat,
                      &overrides, *frames, shard, binning, image_options};
    return render_sequence(q);
  }
  if (shard) fail("render: --shard needs --frames (a sequence to divide)");
  if (force) fail("render: --force needs --frames (a single render always writes its outputs)");
  if (has_frame_pattern(particles_path) && !std::filesystem::exists(particles_path))
    fail("--particles: '", particles_path, "' has a frame number pattern: give --frames FIRST-LAST to render a sequence");

  for (const std::string& out : outputs) check_image_output(out);  // before the render, not after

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
  if (host_render == HostRender::None) {
    runtime = std::make_unique<ClRuntime>(device);
    std::printf("blobcast: device: %s\n", runtime->description().c_str());
  }
  if (scene.field.mode == BC_MODE_SPH) {
    double seconds = 0;
    scene = resolve_sph_volumes(scene, runtime.get(), &seconds);
    std::printf("blobcast: sph: normalised volumes of %zu particles in %.4f s (%s)\n", scene.nodes.size(), seconds,
                runtime ? "device" : "host reference");
  }
  FrameSetup frame = prepare_frame(scene, host_render != HostRender::None ? Binning::Host : binning);
  const RenderParams& p = frame.params;
  std::printf("blobcast: scene %s: %zu nodes, %s/%s, T = %g, %dx%d, tile %d, method %s\n", scene_path.c_str(),
              scene.nodes.size(), kernel_name(p.kernel_family), mode_name(p.field_mode), scene.field.threshold,
              p.width, p.height, p.tile_size, method_name(p.method));

  RenderedImage img;
  if (host_render != HostRender::None) {
    std::printf("blobcast: device: %s\n", host_render_description(host_render));
    img = render_on_host(host_render, scene, frame);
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
  if (!s.ambient_summary.empty()) std::printf("blobcast: %s\n", s.ambient_summary.c_str());
  std::printf("blobcast: binning: %s, %.3f ms (%zu tile entries, longest list %u)\n",
              s.device_binning ? "device" : "host", s.binning_seconds * 1e3, s.tile_entries, s.longest_list);
  double seconds = s.binning_seconds + s.ambient_build_seconds + s.kernel_seconds;
  std::printf("blobcast: rendered in %.4f s (binning %.4f s, %zu tile entries; render %.4f s%s): %.2f Mrays/s\n",
              seconds, s.binning_seconds, s.tile_entries, s.kernel_seconds, repeat > 1 ? ", fastest" : "",
              s.rays / seconds * 1e-6);
  std::printf("blobcast: %.2f field evaluations/ray, %.2f Newton iterations/ray\n", s.mean_evaluations,
              s.mean_iterations);
  std::printf("blobcast: %zu hits (%zu by Newton, %zu certified by interval), %zu rays fell back, %zu unresolved%s\n",
              s.hits, s.newton_hits, s.interval_hits, s.fell_back, s.unresolved,
              s.streamed ? (", " + std::to_string(s.streamed) + " rays streamed past the ray cache").c_str() : "");
  if (s.uncertified)
    std::printf("blobcast: %zu rays skipped a segment thinner than render.hit_tolerance that the bounds could not "
                "exclude (flag %u in the EXR's flags channel)\n", s.uncertified, BC_FLAG_UNCERTIFIED);
  for (const std::string& out : outputs) {
    write_image(out, img, image_options);
    std::printf("blobcast: wrote %s\n", out.c_str());
  }
  if (s.unresolved) std::fprintf(stderr, "blobcast: warning: %zu pixels unresolved (status 3 in the EXR)\n", s.unresolved);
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
