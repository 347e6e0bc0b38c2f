#pragma once
// A Lagrangian fluid in a tank after Müller, Charypar and Gross, "Particle-Based Fluid
// Simulation for Interactive Applications" (SCA 2003): SPH density with the poly6 kernel,
// pressure forces with the spiky gradient from the equation of state p = k (rho - rho0),
// viscosity with the viscosity kernel's Laplacian, gravity. It runs on the OpenCL device of
// the renderer (the same context and queue), with a uniform-grid neighbour search on the
// device, CFL-limited sub-steps, an axis-aligned tank and a nozzle that pours particles in
// (the poster's figure 2). Its particles reach the renderer as a device buffer of Node
// records, with no host round trip. Units SI (m, kg, s). docs/simulation.md.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "cl/cl_runtime.h"
#include "scene/scene.h"

namespace bc {

struct TankConfig {
  // The tank: the box [0, tank_size] (m); gravity pulls along -y.
  glm::vec3 tank_size{0.12f, 0.16f, 0.12f};
  float particle_spacing = 0.02f;  // d (m): the lattice spacing of the fluid at rest
  float support_radius = 0.04f;    // h (m): the SPH kernels' support, usually 2 d
  float rest_density = 1000;       // rho0 (kg/m^3)
  // m (kg); 0: calibrated so a cubic lattice of spacing d has density rho0 (about rho0 d^3).
  float particle_mass = 0;
  float stiffness = 200;           // k (m^2/s^2 = Pa per kg/m^3): p = k (rho - rho0), clamped at 0
  float viscosity = 3;             // mu (Pa s) of Müller's viscosity force (they use 3.5; water's 1e-3 never settles)
  glm::vec3 gravity{0, -9.81f, 0}; // m/s^2
  float time_step = 0.002f;        // s advanced by one step(); split into CFL-limited sub-steps
  float cfl = 0.4f;                // dt <= cfl h / (c + |v|max), c = sqrt(k) the speed of sound
  int max_substeps = 200;          // per step(): more means the fluid blew up (fails, names it)
  float wall_restitution = 0.1f;   // normal velocity kept (reversed) by a particle that hits a wall
  float wall_friction = 0.0f;      // share of the tangential velocity lost at a wall contact

  // The fluid at reset: a lattice block [block_min, block_max] at spacing d (empty when min >= max).
  glm::vec3 block_min{0, 0, 0};
  glm::vec3 block_max{0, 0, 0};

  // The source (nozzle): particles on a disc of nozzle_radius around source_position,
  // perpendicular to source_velocity, emitted at source_rate per second from t = 0 until
  // max_particles are in the tank. Particle k leaves at t = k / rate from disc point k mod P.
  glm::vec3 source_position{0.03f, 0.12f, 0.06f};
  glm::vec3 source_velocity{0.8f, -0.6f, 0};  // m/s
  float nozzle_radius = 0.02f;                // m (the disc holds the lattice points within it)
  float source_rate = 250;                    // particles/s (0: no source)
  uint32_t max_particles = 100;

  // Rendering: each particle is a node of support render_radius and strength render_strength.
  float render_radius = 0.04f;
  float render_strength = 1;

  // The poster's ~100-particle tank (the defaults) and a 10k-particle one (a dam-break
  // block of 8000 and a nozzle pouring 2000 more).
  static TankConfig small();
  static TankConfig preset_10k();
  // "small" or "10k"; fails naming `where` and the preset otherwise.
  static TankConfig preset(const std::string& name, const std::string& where = "--preset");
};

// Checks every field (finite, positive where needed, the block and nozzle inside the tank,
// the source not faster than one nozzle layer per spacing, the grid not absurdly large);
// fails naming the field and the cause.
void validate_tank_config(const TankConfig& config);

struct SimStats {
  uint32_t particles = 0;
  double time = 0;
  uint64_t substeps = 0;             // since reset
  double last_dt = 0;                // the last sub-step (s)
  double max_speed = 0;              // m/s
  // Density error against rho0 for the current positions: rho / rho0 over all particles,
  // and |rho / rho0 - 1| over the interior particles (Müller's colour-field gradient
  // |n| h < 0.5: not on the free surface, where the kernel's support is cut off; and
  // rho > rho0 / 2: not spray, lone droplets whose support is all but empty).
  double density_ratio_min = 0, density_ratio_max = 0;
  double mean_abs_density_error = 0;           // all particles
  double interior_mean_abs_density_error = 0;  // interior particles
  double interior_max_abs_density_error = 0;
  uint32_t interior_particles = 0;
  double max_compression = 0;  // max(rho / rho0 - 1, 0) over all particles
  glm::vec3 position_min{0}, position_max{0};
  bool finite = true;  // no NaN or infinity in positions, velocities or densities
};

class SphTank {
 public:
  SphTank(ClRuntime& runtime, const TankConfig& config);
  ~SphTank();
  SphTank(const SphTank&) = delete;
  SphTank& operator=(const SphTank&) = delete;

  // Advances n steps of config.time_step, each in CFL-limited sub-steps; the source emits
  // as time passes. Fails (bc::Error) when the fluid blows up (NaN or the sub-step limit).
  void step(int n = 1);
  // Back to t = 0: the block, plus what the source emits at t = 0.
  void reset();
  // Replaces the fluid with these particles (at most max_particles, inside the tank; fails
  // naming the particle otherwise) and stops the source; time and sub-step counts go on.
  void set_fluid(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& velocities);

  uint32_t particle_count() const { return count_; }
  double time() const { return time_; }
  const TankConfig& config() const { return config_; }

  // Device buffer of max_particles world-space Node records, the first particle_count()
  // filled after every step()/reset(): centre_radius = (x, y, z, render_radius),
  // strength_hull = (render_strength, 0, 0, 0). Owned by the SphTank; valid until it is
  // destroyed. Enqueued on runtime.queue(), so work enqueued after step() sees it.
  cl_mem render_nodes() const { return nodes_buffer_; }

  // Read back from the device (blocking): for frames and tests.
  std::vector<glm::vec3> positions();
  std::vector<glm::vec3> velocities();
  std::vector<float> densities();  // recomputed for the current positions
  std::vector<glm::vec3> accelerations();  // the same, gravity included
  SimStats stats();

  // The particle mass in use (config.particle_mass or the lattice calibration).
  float particle_mass() const { return mass_; }
  // Sub-steps taken since reset.
  uint64_t substeps() const { return substeps_; }
  uint32_t wall_particle_count() const { return boundary_count_; }

 private:
  struct Device;  // the programs, kernels and buffers
  void emit_until(double t);
  double substep(double remaining);
  // Rebuilds the grid, then densities and forces for the current positions; the largest |v| and |a|.
  void refresh_forces(float* max_speed, float* max_accel);
  ClRuntime& runtime_;
  TankConfig config_;
  std::unique_ptr<Device> dev_;
  cl_mem nodes_buffer_ = nullptr;
  uint32_t count_ = 0;
  uint32_t emitted_ = 0;  // by the source
  uint32_t block_count_ = 0;
  uint32_t boundary_count_ = 0;  // wall particles, before the fluid in the device buffers
  double time_ = 0;
  uint64_t substeps_ = 0;
  double last_dt_ = 0;
  double last_max_speed_ = 0;
  float mass_ = 0;
};

// The lattice of fluid particles of the block (spacing d, cell centres from block_min + d/2).
std::vector<glm::vec3> block_lattice(const TankConfig& config);
// The wall particles: the rest lattice continued ceil(h / d) layers behind the floor and the
// four sides (the tank is open at the top; the clamp at tank_size.y is its lid).
std::vector<glm::vec3> wall_particles(const TankConfig& config);
// The nozzle disc's points (world space), in emission order.
std::vector<glm::vec3> nozzle_points(const TankConfig& config);

// A scene that renders the tank's particles: no nodes (they come from render_nodes()),
// kernel cubic, mode sum, threshold 0.5 for nodes of render_radius ~ 2 d, a camera framing the
// whole tank, default lights.
Scene tank_scene(const TankConfig& config);

}  // namespace bc
