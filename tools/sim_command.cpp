// `blobcast sim tank|blend`: runs the SPH tank (the poster's figure 2) or the three-node blend
// (figure 4) on the OpenCL device and writes PLY frames plus a scene that renders them.
// docs/simulation.md.
#include "sim_command.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/command_line.h"
#include "cl/cl_runtime.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "scene/scene_writer.h"
#include "sim/blend_demo.h"
#include "sim/particle_frame.h"
#include "sim/sph_tank.h"

namespace bc {
namespace {

const char* kSimUsage =
    "usage: blobcast sim tank  --steps N --out DIR [--every K] [--preset small|10k] [--device D]\n"
    "       blobcast sim blend --steps N --out DIR [--every K] [--device D]\n"
    "  tank    SPH after Mueller, Charypar & Gross 2003: a nozzle pours liquid into a tank (the\n"
    "          poster's figure 2); on the OpenCL device. --preset small: the ~100-particle tank\n"
    "          (default); 10k: a dam-break block of 8000 plus 2000 poured.\n"
    "  blend   three nodes blending under attraction, repulsion and gravity (figure 4)\n"
    "  --steps N     steps to run (tank: 2 ms each, CFL sub-stepped; blend: 1/60 s)\n"
    "  --out DIR     writes DIR/frame_%04d.ply (x y z vx vy vz radius strength [density]),\n"
    "                DIR/scene.json (renders the sequence: blobcast render DIR/scene.json\n"
    "                --frames 0-LAST -o 'out/frame_%04d.png') and DIR/last_frame.json\n"
    "                (renders the last frame); DIR is created when missing\n"
    "  --every K     a frame every K steps (default: about one per 1/60 s of simulated time);\n"
    "                frame f holds the state after min((f + 1) K, N) steps\n"
    "  --device D    OpenCL device (also $BLOBCAST_DEVICE)\n"
    "Prints steps/s (frame writing excluded). docs/simulation.md.\n";

struct SimRequest {
  std::string what, out, preset = "small", device;
  std::optional<int> steps, every;
};

// The command line; false when --help printed the usage.
bool parse(const std::vector<std::string>& args, SimRequest& q)
{
  OptionTable t("sim", kSimUsage);
  t.integer("--steps", q.steps, 1, 10'000'000)
      .integer("--every", q.every, 1, 10'000'000)
      .text("--out|-o", q.out)
      .text("--preset", q.preset)
      .text("--device", q.device)
      .positional([&](const std::string& a) {
        if (!q.what.empty()) usage_fail("sim: more than one simulation given ('", q.what, "' and '", a, "')");
        q.what = a;
      });
  if (!t.parse(args)) return false;
  if (q.what.empty()) usage_fail("sim: no simulation given: tank or blend (see blobcast sim --help)");
  if (q.what != "tank" && q.what != "blend") usage_fail("sim: unknown simulation '", q.what, "' (use tank or blend)");
  if (!q.steps) usage_fail("sim: --steps N missing");
  if (q.out.empty()) usage_fail("sim: --out DIR missing");
  if (q.what == "blend" && q.preset != "small") usage_fail("--preset: applies to sim tank only");
  return true;
}

// The output folder, created when missing.
void prepare_out(const std::string& dir)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) fail("--out: '", dir, "' exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) fail("--out: cannot create the folder '", dir, "' (", ec.message(), ")");
}

// A scene whose nodes come from `frame_file` (a pattern or one frame), next to it in DIR.
void write_frames_scene(const Scene& scene, const std::string& frame_file, const std::string& path)
{
  nlohmann::json doc = nlohmann::json::parse(scene_to_json(scene));
  doc.erase("nodes");
  doc["nodes_file"] = {{"path", frame_file}};
  write_file_atomically(path, doc.dump(2) + "\n");
}

// A frame of either simulation, its header comment naming it and its time.
ParticleFrame sim_frame(const char* sim, std::vector<glm::vec3> positions, std::vector<glm::vec3> velocities,
                        float radius, float strength, double time)
{
  ParticleFrame f;
  f.positions = std::move(positions);
  f.velocities = std::move(velocities);
  f.radius = radius;
  f.strength = strength;
  char comment[128];
  std::snprintf(comment, sizeof comment, "blobcast sim %s t=%.6f s", sim, time);
  f.comment = comment;
  return f;
}

std::string frame_name(long frame)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%04ld.ply", frame);
  return buf;
}

struct Driver {
  std::string title;
  double step_seconds = 0;  // simulated time per step
  Scene scene;
  std::function<void(int)> step;
  std::function<ParticleFrame()> frame;
  std::function<std::string()> report;
  std::function<void()> finish;  // waits for the device
  std::function<uint32_t()> count;
  std::function<double()> time;
};

}  // namespace

int run_sim_command(const std::vector<std::string>& args)
{
  SimRequest q;
  if (!parse(args, q)) return 0;
  std::optional<TankConfig> tank_config;
  BlendConfig blend_config;
  if (q.what == "tank") {
    tank_config = TankConfig::preset(q.preset, "--preset");
    validate_tank_config(*tank_config);
  } else {
    validate_blend_config(blend_config);
  }
  prepare_out(q.out);
  namespace fs = std::filesystem;
  const std::string pattern = "frame_%04d.ply";
  Scene scene = tank_config ? tank_scene(*tank_config) : blend_scene(blend_config);
  // Written first: an unwritable folder fails before any simulation.
  try {
    write_frames_scene(scene, pattern, (fs::path(q.out) / "scene.json").string());
  } catch (const Error& e) {
    fail("--out: ", e.what());
  }

  ClRuntime runtime(q.device);
  std::printf("blobcast: device: %s\n", runtime.description().c_str());
  std::unique_ptr<SphTank> tank;
  std::unique_ptr<BlendDemo> blend;
  Driver d;
  if (tank_config) {
    const TankConfig& c = *tank_config;
    tank = std::make_unique<SphTank>(runtime, c);
    SphTank* t = tank.get();
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "sim tank (preset %s): tank %g x %g x %g m, spacing %g m, h %g m, mass %g kg, rho0 %g, k %g, mu %g, "
                  "step %g s (CFL %g), %u particles at t = 0, up to %u (source %g/s)",
                  q.preset.c_str(), c.tank_size.x, c.tank_size.y, c.tank_size.z, c.particle_spacing, c.support_radius,
                  t->particle_mass(), c.rest_density, c.stiffness, c.viscosity, c.time_step, c.cfl,
                  t->particle_count(), c.max_particles, c.source_rate);
    d.title = buf;
    d.step_seconds = c.time_step;
    d.step = [t](int n) { t->step(n); };
    d.frame = [t, c]() {
      ParticleFrame f = sim_frame("tank", t->positions(), t->velocities(), c.render_radius, c.render_strength, t->time());
      f.densities = t->densities();
      return f;
    };
    d.report = [t]() {
      SimStats s = t->stats();
      char buf[640];
      std::snprintf(buf, sizeof buf,
                    "%u particles at t = %.4f s after %llu sub-steps (last %.3g s); |v|max %.3g m/s; rho/rho0 "
                    "%.4f..%.4f; |rho/rho0 - 1| mean %.4f (all), %.4f mean / %.4f max (%u interior); positions "
                    "[%.4g, %.4g, %.4g]..[%.4g, %.4g, %.4g]%s",
                    s.particles, s.time, (unsigned long long)s.substeps, s.last_dt, s.max_speed, s.density_ratio_min,
                    s.density_ratio_max, s.mean_abs_density_error, s.interior_mean_abs_density_error,
                    s.interior_max_abs_density_error, s.interior_particles, s.position_min.x, s.position_min.y,
                    s.position_min.z, s.position_max.x, s.position_max.y, s.position_max.z,
                    s.finite ? "" : "; NOT FINITE");
      return std::string(buf);
    };
    d.finish = [&runtime]() { cl_check(clFinish(runtime.queue()), "clFinish(sim)"); };
    d.count = [t]() { return t->particle_count(); };
    d.time = [t]() { return t->time(); };
  } else {
    blend = std::make_unique<BlendDemo>(runtime, blend_config);
    BlendDemo* b = blend.get();
    const BlendConfig& c = blend_config;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "sim blend: 3 nodes, R %g, rest distance %g, cutoff %g, spring %g, damping %g, step %g s in %d "
                  "sub-steps",
                  c.node_radius, c.rest_distance, c.cutoff, c.spring, c.damping, c.time_step, c.substeps);
    d.title = buf;
    d.step_seconds = c.time_step;
    d.step = [b](int n) { b->step(n); };
    d.frame = [b, c]() { return sim_frame("blend", b->positions(), b->velocities(), c.node_radius, c.node_strength, b->time()); };
    d.report = [b]() {
      std::vector<glm::vec3> x = b->positions();
      char buf[256];
      std::snprintf(buf, sizeof buf, "t = %.4f s; nodes at [%.3f %.3f %.3f] [%.3f %.3f %.3f] [%.3f %.3f %.3f]",
                    b->time(), x[0].x, x[0].y, x[0].z, x[1].x, x[1].y, x[1].z, x[2].x, x[2].y, x[2].z);
      return std::string(buf);
    };
    d.finish = [&runtime]() { cl_check(clFinish(runtime.queue()), "clFinish(sim)"); };
    d.count = [b]() { return b->particle_count(); };
    d.time = [b]() { return b->time(); };
  }
  std::printf("blobcast: %s\n", d.title.c_str());
  std::fflush(stdout);

  const long steps = *q.steps;
  const long every = q.every ? *q.every : std::max(1L, std::lround(1.0 / (60 * d.step_seconds)));
  double sim_seconds = 0, write_seconds = 0;
  long frame = 0, done = 0;
  std::string last;
  while (done < steps) {
    long n = std::min(every, steps - done);
    auto t0 = std::chrono::steady_clock::now();
    d.step(int(n));
    d.finish();
    auto t1 = std::chrono::steady_clock::now();
    done += n;
    last = frame_name(frame);
    write_particle_frame(d.frame(), (fs::path(q.out) / last).string());
    auto t2 = std::chrono::steady_clock::now();
    double seconds = std::chrono::duration<double>(t1 - t0).count();
    sim_seconds += seconds;
    write_seconds += std::chrono::duration<double>(t2 - t1).count();
    std::printf("blobcast: frame %ld: %u particles, t = %.4f s, %ld steps at %.1f steps/s; wrote %s\n", frame,
                d.count(), d.time(), n, n / seconds, last.c_str());
    ++frame;
  }
  write_frames_scene(scene, last, (fs::path(q.out) / "last_frame.json").string());
  std::printf("blobcast: %s\n", d.report().c_str());
  std::printf("blobcast: %ld steps (%.3f s simulated) in %.3f s: %.1f steps/s (frame reads and writes excluded, "
              "%.3f s)\n",
              steps, steps * d.step_seconds, sim_seconds, steps / sim_seconds, write_seconds);
  std::printf("blobcast: wrote %ld frames %s/%s (0..%ld), %s/scene.json, %s/last_frame.json\n", frame, q.out.c_str(),
              pattern.c_str(), frame - 1, q.out.c_str(), q.out.c_str());
  std::printf("blobcast: render: blobcast render %s/scene.json --frames 0-%ld -o 'OUT/frame_%%04d.png'\n",
              q.out.c_str(), frame - 1);
  return 0;
}

}  // namespace bc
