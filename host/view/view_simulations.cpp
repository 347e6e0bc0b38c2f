#include "view/view_simulations.h"

#include <chrono>
#include <cstdio>

#include "core/error.h"
#include "sim/blend_demo.h"
#include "sim/sph_tank.h"

namespace bc {
namespace {

using Clock = std::chrono::steady_clock;

std::string status_line(const char* name, size_t count, double time, double step_seconds)
{
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s: %zu particles, t = %.3f s, step %.1f ms", name, count, time, step_seconds * 1e3);
  return buf;
}

std::vector<SceneNode> as_nodes(const std::vector<glm::vec3>& positions, double radius, double strength)
{
  std::vector<SceneNode> nodes;
  nodes.reserve(positions.size());
  for (const glm::vec3& p : positions) nodes.push_back({glm::dvec3(p), radius, strength});
  return nodes;
}

class TankView : public ViewSimulation {
 public:
  TankView(ClRuntime& runtime, const TankConfig& config) : tank_(runtime, config) {}
  void step() override
  {
    auto t0 = Clock::now();
    tank_.step();
    step_seconds_ = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  void reset() override { tank_.reset(); }
  DeviceNodes nodes() override
  {
    const TankConfig& c = tank_.config();
    return {tank_.render_nodes(), tank_.particle_count(), nullptr, c.render_radius};
  }
  std::vector<SceneNode> host_nodes() override
  {
    const TankConfig& c = tank_.config();
    return as_nodes(tank_.positions(), c.render_radius, c.render_strength);
  }
  std::string status() override { return status_line("tank", tank_.particle_count(), tank_.time(), step_seconds_); }

 private:
  SphTank tank_;
  double step_seconds_ = 0;
};

class BlendView : public ViewSimulation {
 public:
  BlendView(ClRuntime& runtime, const BlendConfig& config) : demo_(runtime, config) {}
  void step() override
  {
    auto t0 = Clock::now();
    demo_.step();
    step_seconds_ = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  void reset() override { demo_.reset(); }
  DeviceNodes nodes() override
  {
    return {demo_.render_nodes(), demo_.particle_count(), nullptr, demo_.config().node_radius};
  }
  std::vector<SceneNode> host_nodes() override
  {
    return as_nodes(demo_.positions(), demo_.config().node_radius, demo_.config().node_strength);
  }
  std::string status() override { return status_line("blend", demo_.particle_count(), demo_.time(), step_seconds_); }

 private:
  BlendDemo demo_;
  double step_seconds_ = 0;
};

}  // namespace

SimulationChoice choose_simulation(const std::string& name, const std::string& preset)
{
  SimulationChoice c;
  if (name == "tank") {
    TankConfig config = TankConfig::preset(preset.empty() ? "small" : preset, "--preset");
    validate_tank_config(config);
    c.scene = tank_scene(config);
    c.make = [config](ClRuntime& rt) { return std::make_unique<TankView>(rt, config); };
  } else if (name == "blend") {
    if (!preset.empty()) fail("view: --preset is for --sim tank (small, 10k); blend has one setting");
    BlendConfig config;
    validate_blend_config(config);
    c.scene = blend_scene(config);
    c.make = [config](ClRuntime& rt) { return std::make_unique<BlendView>(rt, config); };
  } else {
    fail("view: --sim: '", name, "' is neither tank nor blend");
  }
  return c;
}

}  // namespace bc
