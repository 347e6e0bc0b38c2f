#include "app/render_job.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/antialiasing.h"
#include "core/error.h"
#include "core/shared_types_host.h"
#include "io/particle_reader.h"
#include "judge/reference_compare.h"
#include "render/ambient_render.h"
#include "render/sph_volumes.h"
#include "scene/camera_matrices.h"

namespace bc {
namespace {

// The one thread that opens devices for RenderSession::start_runtime, for the whole process: it
// never ends. A thread that loaded the OpenCL implementation (PoCL's LLVM and its thread-local
// storage) and then ended crashed AddressSanitizer at the thread's exit in every device test of
// the sanitizer stage ("failed to deallocate ... unable to unmap", gcc 12, glibc 2.36), so no
// such thread ends before the process does.
class DeviceStarter {
 public:
  // Runs `step` on the thread, after the steps queued before it.
  static std::future<void> run(std::function<void()> step)
  {
    static DeviceStarter* starter = new DeviceStarter;  // never destroyed: its thread outlives static destruction
    std::packaged_task<void()> task(std::move(step));
    std::future<void> done = task.get_future();
    {
      std::lock_guard<std::mutex> lock(starter->mutex_);
      starter->tasks_.push_back(std::move(task));
    }
    starter->wake_.notify_one();
    return done;
  }

 private:
  DeviceStarter() { std::thread([this] { loop(); }).detach(); }
  [[noreturn]] void loop()
  {
    for (;;) {
      std::packaged_task<void()> task;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return !tasks_.empty(); });
        task = std::move(tasks_.front());
        tasks_.pop_front();
      }
      task();  // an error goes to the future
    }
  }
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::packaged_task<void()>> tasks_;
};

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <typename... Args>
void log_line(std::FILE* log, const char* format, Args... args)
{
  if (log) std::fprintf(log, format, args...);
}

// The scene before the patch: read from its file, framed from its particles, or given.
Scene source_scene(const SceneSource& source, RenderResult& result, std::FILE* log)
{
  if (source.scene) {
    Scene scene = *source.scene;
    if (scene.nodes_file) load_nodes_file(scene);
    return scene;
  }
  if (!source.particles_path.empty()) {
    auto t0 = std::chrono::steady_clock::now();
    ParticleSet particles = read_particles(source.particles_path);
    result.read_seconds = seconds_since(t0);
    result.particles_read = particles.positions.size();
    log_line(log, "blobcast: read %zu particles from %s in %.3f s (per-particle:%s%s%s%s)\n",
             particles.positions.size(), source.particles_path.c_str(), result.read_seconds,
             particles.radius.empty() ? "" : " radius", particles.strength.empty() ? "" : " strength",
             particles.velocity.empty() ? "" : " velocity",
             particles.radius.empty() && particles.strength.empty() && particles.velocity.empty() ? " none" : "");
    return particle_scene(particles, source.radius, source.strength.value_or(1.0));
  }
  if (source.scene_path.empty()) fail("render: no scene given (a scene file, a particle file or a scene)");
  auto t0 = std::chrono::steady_clock::now();
  Scene scene = parse_scene_settings(read_scene_text(source.scene_path), source.scene_path);
  load_nodes_file(scene);
  result.read_seconds = seconds_since(t0);
  return scene;
}

void print_stats(std::FILE* log, const RenderStats& s, int repeat)
{
  if (!s.ambient_summary.empty()) log_line(log, "blobcast: %s\n", s.ambient_summary.c_str());
  log_line(log, "blobcast: binning: %s, %.3f ms (%zu tile entries, longest list %u)\n",
           s.device_binning ? "device" : "host", s.binning_seconds * 1e3, s.tile_entries, s.longest_list);
  double seconds = s.binning_seconds + s.ambient_build_seconds + s.kernel_seconds;
  log_line(log, "blobcast: rendered in %.4f s (binning %.4f s, %zu tile entries; render %.4f s%s): %.2f Mrays/s\n",
           seconds, s.binning_seconds, s.tile_entries, s.kernel_seconds, repeat > 1 ? ", fastest" : "",
           s.rays / seconds * 1e-6);
  log_line(log, "blobcast: %.2f field evaluations/ray, %.2f Newton iterations/ray\n", s.mean_evaluations,
           s.mean_iterations);
  log_line(log, "blobcast: %zu hits (%zu by Newton, %zu certified by interval), %zu rays fell back, %zu unresolved%s\n",
           s.hits, s.newton_hits, s.interval_hits, s.fell_back, s.unresolved,
           s.streamed ? (", " + std::to_string(s.streamed) + " rays streamed past the ray cache").c_str() : "");
  if (s.uncertified)
    log_line(log,
             "blobcast: %zu rays skipped a segment thinner than render.hit_tolerance that the bounds could not "
             "exclude (flag %u in the EXR's flags channel)\n",
             s.uncertified, BC_FLAG_UNCERTIFIED);
}

}  // namespace

const char* host_engine_description(RenderEngine engine)
{
  return engine == RenderEngine::Judge ? "independent judge (C++, double precision, every node, 2 threads)"
                                       : "double render (the render path's algorithm in C++ double, 2 threads)";
}

std::string kernel_variant_origin(const RenderResult& r)
{
  if (r.build_loaded_ahead) return "loaded from cache beside the scene's read";
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, " in %.2f s", r.image.stats.build_seconds);
  return (r.build_cached ? "loaded from cache" : "built") + std::string(seconds);
}

ExrCamera exr_camera(const Camera& camera)
{
  CameraMatrices m = camera_matrices(camera);
  ExrCamera out;
  // glm's column-major array of a column-vector matrix is Imath's row-major row-vector one.
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      out.world_to_camera[4 * c + r] = static_cast<float>(m.world_to_camera[c][r]);
      out.world_to_ndc[4 * c + r] = static_cast<float>(m.world_to_ndc[c][r]);
    }
  return out;
}

void apply_settings_patch(const SettingsPatch& p, Scene& s)
{
  if (p.camera) s.camera = *p.camera;
  if (p.width) s.camera.width = *p.width;
  if (p.height) s.camera.height = *p.height;
  if (p.kernel) s.field.kernel = *p.kernel;
  if (p.mode) s.field.mode = *p.mode;
  if (p.threshold) s.field.threshold = *p.threshold;
  if (p.method) s.render.method = *p.method;
  if (p.tile_size) s.render.tile_size = *p.tile_size;
  if (p.newton_tolerance) s.render.newton_tolerance = *p.newton_tolerance;
  if (p.hit_tolerance) s.render.hit_tolerance = *p.hit_tolerance;
  if (p.max_newton_iterations) s.render.max_newton_iterations = *p.max_newton_iterations;
  if (p.interval_budget) s.render.interval_budget = *p.interval_budget;
  if (p.k_largest) s.render.k_largest = *p.k_largest;
  if (p.ambient_resolution) s.render.ambient_resolution = *p.ambient_resolution;
  if (p.color_by) s.material.color_by = *p.color_by;
  if (p.color_range) s.material.color_range = *p.color_range;
}

RenderSession::~RenderSession()
{
  // A job that failed before it needed the device: the start still finishes (and its error,
  // if any, is dropped: the job's own is the one reported).
  if (starting_.valid()) starting_.wait();
  if (preloading_.valid()) preloading_.wait();
}

void RenderSession::start_runtime()
{
  if (external_ || runtime_ || starting_.valid()) return;
  started_ = std::make_shared<std::unique_ptr<ClRuntime>>();
  starting_ = DeviceStarter::run(
      [device = device_, started = started_] { *started = std::make_unique<ClRuntime>(device); });
}

void RenderSession::expect_variant(ExpectedVariant variant)
{
  if (!starting_.valid() || preloading_.valid()) return;
  // After the start, on its thread: the runtime is the thread's until runtime() waits for both.
  preloading_ = DeviceStarter::run([started = started_, v = std::move(variant)] {
    if (!*started) return;  // the start failed: runtime() reports it
    try {
      load_cached_render_variant(**started, v.frame_defines, v.tile_size, v.image_only);
    } catch (const std::exception&) {
      // Only the early load failed: the render makes the program itself and reports its error.
    }
  });
}

ClRuntime& RenderSession::runtime()
{
  if (external_) return *external_;
  if (!runtime_ && starting_.valid()) {
    starting_.get();  // rethrows the start's error
    if (preloading_.valid()) preloading_.get();
    runtime_ = std::move(*started_);
  }
  if (!runtime_) runtime_ = std::make_unique<ClRuntime>(device_);
  return *runtime_;
}

DeviceRenderer& RenderSession::renderer()
{
  if (!renderer_) renderer_ = std::make_unique<DeviceRenderer>(runtime());
  return *renderer_;
}

Scene load_patched_scene(const SceneSource& source, const SettingsPatch& patch)
{
  RenderResult unused;
  Scene scene = source_scene(source, unused, nullptr);
  apply_settings_patch(patch, scene);
  validate_scene(scene);
  return scene;
}

bool sph_volumes_on_host(size_t particles, const RenderSession* session)
{
  return !session || particles <= kHostSphVolumesMax;
}

Scene resolve_job_scene(Scene scene, RenderSession* session, double* seconds)
{
  if (seconds) *seconds = 0;
  if (scene.field.mode != BC_MODE_SPH) return scene;
  bool host = sph_volumes_on_host(scene.nodes.size(), session);
  // While the device starts on its own thread, one host thread beside it; else both cores.
  int threads = session && session->runtime_starting() ? 1 : 2;
  return resolve_sph_volumes(scene, host ? nullptr : &session->runtime(), seconds, threads);
}

RenderResult run_render_job(RenderSession& session, const RenderRequest& q, std::FILE* log)
{
  auto job_start = std::chrono::steady_clock::now();
  const bool on_device = q.engine == RenderEngine::Device;
  if (on_device) session.start_runtime();  // while the scene is read, its volumes resolved and its tiles binned
  if (q.repeat < 1 || q.repeat > 1000) fail("render.repeat: ", q.repeat, " is outside 1..1000");
  for (const std::string& out : q.outputs) check_image_output(out);  // before the render, not after
  RenderResult result;
  Scene scene = source_scene(q.source, result, log);
  if (!q.source.particles_path.empty()) {
    const Camera& c = scene.camera;
    log_line(log, "blobcast: camera framed: position [%g, %g, %g], look_at [%g, %g, %g], fov_y %g\n", c.position.x,
             c.position.y, c.position.z, c.look_at.x, c.look_at.y, c.look_at.z, c.fov_y);
  }
  apply_settings_patch(q.patch, scene);
  const int side = samples_per_side(q.samples);
  const Camera image_camera = scene.camera;
  if (side > 1) {
    // s x s sub-pixel rays: the frame at s times the size, resolved into pixels after the render.
    long long w = 1LL * scene.camera.width * side, h = 1LL * scene.camera.height * side;
    if (w > kMaxImageSide || h > kMaxImageSide || w * h > kMaxImagePixels)
      fail(scene.source, ": render.samples: ", q.samples, " samples a pixel at ", scene.camera.width, "x",
           scene.camera.height, " are ", w, "x", h, " rays, beyond the limit of ", kMaxImageSide, " a side and ",
           kMaxImagePixels, " in all");
    scene.camera.width = static_cast<int>(w);
    scene.camera.height = static_cast<int>(h);
  }
  validate_scene(scene);
  result.samples = q.samples;
  // Outputs that are all PNG: the device brings back only the 8-bit image and the counts.
  const bool png_only =
      side == 1 && !q.outputs.empty() &&
      std::all_of(q.outputs.begin(), q.outputs.end(), [](const std::string& o) { return writes_only_rgba8(o); });
  if (on_device && scene.render.k_largest <= 0)  // the ambient grid's path makes other programs
    session.expect_variant(
        {expected_variant_defines(scene, q.binning), scene.render.tile_size, png_only && !q.keep_pixels});

  if (scene.field.mode == BC_MODE_SPH) {
    bool host = sph_volumes_on_host(scene.nodes.size(), on_device ? &session : nullptr);
    scene = resolve_job_scene(std::move(scene), on_device ? &session : nullptr, &result.sph_seconds);
    log_line(log, "blobcast: sph: normalised volumes of %zu particles in %.4f s (%s)\n", scene.nodes.size(),
             result.sph_seconds, host ? "host, double" : "device");
  }
  FrameSetup frame = prepare_frame(scene, on_device ? q.binning : Binning::Host);
  if (on_device) {
    result.device = session.runtime().description();
    log_line(log, "blobcast: device: %s\n", result.device.c_str());
  } else {
    result.device = host_engine_description(q.engine);
  }
  const RenderParams& p = frame.params;
  result.params = p;
  log_line(log, "blobcast: scene %s: %zu nodes, %s/%s, T = %g, %dx%d, tile %d, method %s\n", scene.source.c_str(),
           scene.nodes.size(), kernel_name(p.kernel_family), mode_name(p.field_mode), scene.field.threshold,
           image_camera.width, image_camera.height, p.tile_size, method_name(p.method));
  if (side > 1)
    log_line(log, "blobcast: %d samples a pixel: %dx%d rays, %dx%d per pixel\n", q.samples, p.width, p.height, side, side);

  RenderedImage& img = result.image;
  if (!on_device) {
    log_line(log, "blobcast: device: %s\n", result.device.c_str());
    if (q.engine == RenderEngine::Judge && scene.render.k_largest > 0)
      log_line(log, "blobcast: the judge renders the exact field, not render.k_largest's approximation "
                    "(--double-reference renders that)\n");
    img = q.engine == RenderEngine::Judge ? render_judge_image(scene, frame) : render_host_reference(frame);
    img.stats.binning_seconds = frame.binning_seconds;
    img.stats.tile_entries = frame.bins.node_index.size();
  } else {
    DeviceRenderer& renderer = session.renderer();
    std::vector<uint8_t> rgba8;
    RenderOutputs outputs;
    if (png_only) {
      outputs.rgba8 = &rgba8;
      outputs.read_pixels = q.keep_pixels;
    }
    for (int r = 0; r < q.repeat; ++r) {
      RenderedImage next = renderer.render(frame, outputs);
      if (png_only) next.rgba8 = std::move(rgba8);
      if (r == 0 || next.stats.kernel_seconds < img.stats.kernel_seconds) img = std::move(next);
      if (r == 0) {
        result.build_options = renderer.build_options();
        result.build_cached = session.runtime().last_build_was_cached();
        result.build_loaded_ahead = session.runtime().last_build_was_loaded_ahead();
        log_line(log, "blobcast: kernel variant: %s (%s)\n", result.build_options.c_str(),
                 kernel_variant_origin(result).c_str());
      }
    }
  }
  print_stats(log, img.stats, q.repeat);
  if (side > 1) img = resolve_samples(img, side);
  scene.camera = image_camera;
  result.image_options = q.image_options;
  result.image_options.camera = exr_camera(scene.camera);
  auto write_start = std::chrono::steady_clock::now();
  for (const std::string& out : q.outputs) {
    write_image(out, img, result.image_options);
    result.written.push_back(out);
    log_line(log, "blobcast: wrote %s\n", out.c_str());
  }
  result.write_seconds = seconds_since(write_start);
  if (log && img.stats.unresolved)
    std::fprintf(stderr, "blobcast: warning: %zu pixels unresolved (status 3 in the EXR)\n", img.stats.unresolved);
  session.count_job();
  result.session_jobs = session.jobs();
  result.session_programs_made = session.has_runtime() ? session.runtime().programs_made() : 0;
  result.scene = std::move(scene);
  result.total_seconds = seconds_since(job_start);
  return result;
}

nlohmann::json camera_json(const Camera& c)
{
  auto vec = [](const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
  return {{"position", vec(c.position)}, {"look_at", vec(c.look_at)}, {"up", vec(c.up)},
          {"fov_y", c.fov_y},           {"width", c.width},          {"height", c.height}};
}

nlohmann::json render_stats_json(const RenderResult& r)
{
  const RenderStats& s = r.image.stats;
  const RenderParams& p = r.params;
  double render_seconds = s.binning_seconds + s.ambient_build_seconds + s.kernel_seconds;
  nlohmann::json j;
  j["device"] = r.device;
  j["kernel_variant"] = r.build_options;
  j["kernel_variant_cached"] = r.build_cached;
  j["kernel_variant_loaded_ahead"] = r.build_loaded_ahead;
  j["scene"] = {{"source", r.scene.source},
                {"nodes", r.scene.nodes.size()},
                {"kernel", kernel_name(p.kernel_family)},
                {"mode", mode_name(r.scene.field.mode)},
                {"rendered_mode", mode_name(p.field_mode)},
                {"threshold", r.scene.field.threshold},
                {"width", r.image.width},
                {"height", r.image.height},
                {"tile", p.tile_size},
                {"method", method_name(p.method)}};
  j["camera"] = camera_json(r.scene.camera);
  j["seconds"] = {{"read", r.read_seconds},
                  {"sph_volumes", r.sph_seconds},
                  {"binning", s.binning_seconds},
                  {"binning_on_device", s.device_binning},
                  {"ambient_build", s.ambient_build_seconds},
                  {"kernel", s.kernel_seconds},
                  {"kernel_build", s.build_seconds},
                  {"render", render_seconds},
                  {"write", r.write_seconds},
                  {"job", r.total_seconds}};
  j["mrays_per_second"] = render_seconds > 0 ? s.rays / render_seconds * 1e-6 : 0.0;
  j.update({{"rays", s.rays}, {"samples", r.samples}, {"evaluations_per_ray", s.mean_evaluations},
            {"newton_iterations_per_ray", s.mean_iterations}, {"hits", s.hits}, {"newton_hits", s.newton_hits},
            {"interval_hits", s.interval_hits}, {"fell_back", s.fell_back}, {"streamed", s.streamed},
            {"unresolved", s.unresolved}, {"uncertified", s.uncertified}, {"tile_entries", s.tile_entries},
            {"longest_tile_list", s.longest_list}});
  if (!s.ambient_summary.empty()) j["ambient"] = s.ambient_summary;
  if (r.particles_read) j["particles_read"] = r.particles_read;
  j["outputs"] = r.written;
  // One process, several renders (Python, sequences): the context and kernels are made once.
  j["session"] = {{"jobs", r.session_jobs}, {"programs_made", r.session_programs_made}};
  return j;
}

}  // namespace bc
