#pragma once
// One render job for every front end: the CLI's `render` and each frame of a sequence, and the
// Python package. A job loads its scene, applies a settings patch, validates once, resolves
// `sph` volumes, prepares the frame, renders it and writes the outputs; a RenderSession keeps
// the OpenCL context and the compiled kernels for the jobs after the first.
#include <cstdio>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "io/image_output.h"
#include "render/frame_setup.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace bc {

// Settings that override the scene's (the CLI's flags, Python's keyword arguments); an empty
// field leaves the scene's value. Applied in the order of the fields, before validation, so a
// bad value is reported like one in the file, naming the setting (camera.width, field.kernel).
struct SettingsPatch {
  std::optional<Camera> camera;  // the whole camera (Python's camera=...; a sequence's fixed one)
  std::optional<int> width, height;
  std::optional<int> kernel, mode;  // BC_KERNEL_*, BC_MODE_*
  std::optional<double> threshold;
  std::optional<int> method;  // BC_METHOD_*
  std::optional<int> tile_size;
  std::optional<double> newton_tolerance, hit_tolerance;
  std::optional<int> max_newton_iterations, interval_budget, k_largest, ambient_resolution;
  std::optional<std::string> color_by;
  std::optional<std::pair<double, double>> color_range;
};
void apply_settings_patch(const SettingsPatch& patch, Scene& scene);

// Where the scene comes from: a scene file, a particle file (framed as `render --particles`), or
// a scene already in memory.
struct SceneSource {
  std::string scene_path;
  std::string particles_path;
  std::optional<double> radius, strength;  // particles_path's defaults for files without them
  std::optional<Scene> scene;
};

// Who renders: the OpenCL device, or on the host the independent judge (--reference) or the
// render path compiled in double (--double-reference).
enum class RenderEngine { Device, Judge, DoubleReference };
// The log's "device:" line for the two host engines.
const char* host_engine_description(RenderEngine engine);

struct RenderRequest {
  SceneSource source;
  SettingsPatch patch;
  std::vector<std::string> outputs;  // .png .exr, or what OpenImageIO writes
  ImageWriteOptions image_options;
  RenderEngine engine = RenderEngine::Device;
  Binning binning = Binning::Auto;
  int repeat = 1;  // render this many times and keep the fastest (timing)
  int samples = 1;  // rays a pixel, s x s (app/antialiasing.h)
  // RenderResult::image.pixels even when no output needs them (callers that look at the
  // image). Without: a device render whose outputs are all PNG brings back only the 8-bit
  // image and the counts, not 48 bytes a ray.
  bool keep_pixels = true;
};

// The render variant a job expects (expected_variant_defines, and what render_program_defines
// adds for the device), for the device's thread to load from the program cache.
struct ExpectedVariant {
  std::map<std::string, std::string> frame_defines;
  int tile_size = 0;
  bool image_only = false;
};

// The OpenCL device and the render kernels, made on the first device job and reused by the next.
class RenderSession {
 public:
  explicit RenderSession(std::string device = {}) : device_(std::move(device)) {}
  // On a runtime made elsewhere (the viewer's, which shares the window's GL context): the
  // session does not own it, and it must outlive the session.
  explicit RenderSession(ClRuntime& runtime) : external_(&runtime) {}
  ~RenderSession();
  RenderSession(const RenderSession&) = delete;
  RenderSession& operator=(const RenderSession&) = delete;
  // Opens the device on a thread of its own, so that the job reads its scene, resolves `sph`
  // volumes and bins its tiles meanwhile (an OpenCL implementation takes tens of milliseconds
  // to load and start: PoCL's LLVM). runtime() waits for it and rethrows its error, if any.
  void start_runtime();
  // The variant the job will render, once its scene is read: the device's thread loads it from
  // the program cache after the start, beside the job's volumes and binning (a cached program
  // is milliseconds of LLVM bitcode parsing in clBuildProgram). Not cached, or no start
  // pending: nothing.
  void expect_variant(ExpectedVariant variant);
  ClRuntime& runtime();
  DeviceRenderer& renderer();
  bool has_runtime() const { return external_ || runtime_ || starting_.valid(); }
  bool runtime_starting() const { return starting_.valid(); }  // started, not yet taken by runtime()
  size_t jobs() const { return jobs_; }
  void count_job() { ++jobs_; }
  const std::string& device() const { return device_; }

 private:
  std::string device_;
  ClRuntime* external_ = nullptr;
  std::unique_ptr<ClRuntime> runtime_;
  // start_runtime's runtime, made on the device's thread, and the futures of that start and of
  // expect_variant's load, until runtime() takes it.
  std::shared_ptr<std::unique_ptr<ClRuntime>> started_;
  std::future<void> starting_, preloading_;
  std::unique_ptr<DeviceRenderer> renderer_;
  size_t jobs_ = 0;
};

struct RenderResult {
  Scene scene;  // as rendered: patched, validated, sph volumes resolved
  RenderParams params;  // of the rays: s times the image's width and height with samples = s x s
  int samples = 1;
  RenderedImage image;  // one pixel per pixel (samples resolved)
  std::string device;          // the device's description, or the host renderer's
  std::string build_options;   // the kernel variant (device renders)
  bool build_cached = false;
  bool build_loaded_ahead = false;  // loaded from the cache beside the scene's read (expect_variant)
  size_t session_jobs = 0;           // this job included
  size_t session_programs_made = 0;  // kernel programs built or loaded by the session so far
  size_t particles_read = 0;   // SceneSource::particles_path
  double read_seconds = 0, sph_seconds = 0, write_seconds = 0, total_seconds = 0;
  std::vector<std::string> written;
  ImageWriteOptions image_options;  // as the outputs were written: the request's, with the camera
};
// The log's account of the kernel variant: "built in 1.20 s", "loaded from cache in 0.01 s", ...
std::string kernel_variant_origin(const RenderResult& result);

// The camera's matrices as the EXR attributes (scene/camera_matrices.h).
ExrCamera exr_camera(const Camera& camera);

// The source's scene with the patch applied, validated (once): what a job renders before `sph`
// volumes are resolved (the viewer's loads and reloads).
Scene load_patched_scene(const SceneSource& source, const SettingsPatch& patch);

// Where a job resolves `sph` volumes: on the host (in double) up to this many particles, while
// the device starts beside it (RenderSession::start_runtime, ~30 ms on PoCL, which keeps one of
// the 2 cores busy: so on one thread), and past it on the device. On the 2-core machine the SPH
// bunny frame's 7.7k particles took 12-15 ms on one thread (2 threads: 20-27 ms, the start
// competing for the cores), the dam break's 24k 40 ms, as long as PoCL's start and then 8-13 ms
// on the device.
constexpr size_t kHostSphVolumesMax = 30000;
bool sph_volumes_on_host(size_t particles, const RenderSession* session);

// The job's step after validation: with `field.mode: sph`, the particles' normalised volumes,
// on the host (no session, or up to kHostSphVolumesMax particles) or the session's device.
// `seconds` gets the time it took. The benches and the viewer, which prepare and render frames
// their own way, take their scenes from here and load_patched_scene, as a job does.
Scene resolve_job_scene(Scene scene, RenderSession* session, double* seconds = nullptr);

// Runs one job. `log` (stdout for the CLI, nullptr for none) gets the lines `blobcast render`
// prints, as the job goes. Throws bc::Error naming the input and the cause.
RenderResult run_render_job(RenderSession& session, const RenderRequest& request, std::FILE* log = stdout);

// Every figure of a result (`render --stats-json`, Python's Image.stats): device, times,
// Mrays/s, evaluations per ray, hits, fallbacks, unresolved, the camera.
nlohmann::json render_stats_json(const RenderResult& result);
// The camera in the scene format's keys (position, look_at, up, fov_y, width, height).
nlohmann::json camera_json(const Camera& camera);

}  // namespace bc
