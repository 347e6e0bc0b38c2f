#include "sim/sph_tank.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#include "scene/camera_framing.h"
#include "sim/sph_math_cpu.h"

namespace bc {

// SphParams is a kernel argument by value: the host's float copy must match the device's.
static_assert(sizeof(sph32::SphParams) == 22 * 4);
static_assert(offsetof(sph32::SphParams, nx) == 17 * 4);
static_assert(sizeof(sph32::real4) == 16);

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr size_t kMaxCells = size_t(1) << 24;
constexpr uint32_t kMaxTankParticles = 50'000'000;
constexpr size_t kGroup = 64;  // work-group multiple of the per-particle launches

bool finite3(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

template <typename... Parts>
[[noreturn]] void bad_field(const char* field, const Parts&... parts)
{
  fail("tank config: ", field, ": ", parts...);
}

void need_positive(const char* field, double v)
{
  if (!(std::isfinite(v) && v > 0)) bad_field(field, v, " must be finite and > 0");
}

void need_unit(const char* field, double v)
{
  if (!(std::isfinite(v) && v >= 0 && v <= 1)) bad_field(field, v, " must be in 0..1");
}

glm::ivec3 grid_cells(const TankConfig& c)
{
  return glm::max(glm::ivec3(1), glm::ivec3(glm::ceil(c.tank_size / c.support_radius)));
}

glm::ivec3 block_counts(const TankConfig& c)
{
  glm::vec3 extent = c.block_max - c.block_min;
  if (!(extent.x > 0 && extent.y > 0 && extent.z > 0)) return glm::ivec3(0);
  // Lattice cells of spacing d that fit (a 0.1% slack for extents given as multiples of d).
  return glm::ivec3(glm::floor(extent / c.particle_spacing + 1e-3f));
}

// The SPH constants as the kernels take them, for `boundary` wall and `fluid` fluid particles.
template <typename Params>
Params sph_params(const TankConfig& c, double mass, uint32_t boundary, uint32_t fluid)
{
  double h = c.support_radius;
  double h3 = h * h * h, h6 = h3 * h3, h9 = h6 * h3;
  glm::ivec3 cells = grid_cells(c);
  Params p{};
  p.h = h;
  p.h2 = h * h;
  p.poly6_coef = 315 / (64 * kPi * h9);
  p.spiky_coef = 45 / (kPi * h6);
  p.viscosity_coef = 45 / (kPi * h6);
  p.mass = mass;
  p.rest_density = c.rest_density;
  p.stiffness = c.stiffness;
  p.viscosity = c.viscosity;
  p.gx = c.gravity.x;
  p.gy = c.gravity.y;
  p.gz = c.gravity.z;
  p.tank_x = c.tank_size.x;
  p.tank_y = c.tank_size.y;
  p.tank_z = c.tank_size.z;
  p.restitution = c.wall_restitution;
  p.friction = c.wall_friction;
  p.nx = cells.x;
  p.ny = cells.y;
  p.nz = cells.z;
  p.boundary = boundary;
  p.count = boundary + fluid;
  return p;
}

// m such that an infinite cubic lattice of spacing d has density rho0 with W_poly6.
double lattice_mass(const TankConfig& c)
{
  sph64::SphParams p = sph_params<sph64::SphParams>(c, 1, 0, 0);
  int reach = int(std::ceil(c.support_radius / c.particle_spacing));
  double sum = 0;
  for (int z = -reach; z <= reach; ++z)
    for (int y = -reach; y <= reach; ++y)
      for (int x = -reach; x <= reach; ++x) {
        double d = c.particle_spacing;
        sum += sph64::sph_poly6(p, d * d * (x * x + y * y + z * z));
      }
  return c.rest_density / sum;
}

// The positions (and velocities) of particles [first, first + n) written to the device.
void upload_particles(cl_command_queue q, cl_mem pos, cl_mem vel, uint32_t first,
                             const std::vector<glm::vec3>& x, const std::vector<glm::vec3>& v)
{
  if (x.empty()) return;
  std::vector<float4> px(x.size()), pv(v.size());
  for (size_t i = 0; i < x.size(); ++i) {
    px[i] = {x[i].x, x[i].y, x[i].z, 0};
    pv[i] = {v[i].x, v[i].y, v[i].z, 0};
  }
  cl_check(clEnqueueWriteBuffer(q, pos, CL_TRUE, size_t(first) * 16, px.size() * 16, px.data(), 0, nullptr, nullptr),
           "clEnqueueWriteBuffer(SPH positions)");
  cl_check(clEnqueueWriteBuffer(q, vel, CL_TRUE, size_t(first) * 16, pv.size() * 16, pv.data(), 0, nullptr, nullptr),
           "clEnqueueWriteBuffer(SPH velocities)");
}

}  // namespace

sph64::SphParams tank_params64(const TankConfig& config, double mass, uint32_t wall_particles, uint32_t fluid_particles)
{
  return sph_params<sph64::SphParams>(config, mass, wall_particles, fluid_particles);
}

TankConfig TankConfig::small() { return TankConfig{}; }

TankConfig TankConfig::preset_10k()
{
  TankConfig c;
  c.tank_size = {0.8f, 0.5f, 0.4f};
  c.stiffness = 400;
  c.block_min = {0, 0, 0};
  c.block_max = {0.4f, 0.4f, 0.4f};  // 20^3 = 8000 at d = 0.02
  c.source_position = {0.70f, 0.42f, 0.20f};
  c.source_velocity = {-0.6f, -0.8f, 0};
  c.nozzle_radius = 0.05f;  // 21 lattice points
  c.source_rate = 1000;     // one layer (21 particles) per 0.021 m of flow
  c.max_particles = 10000;
  return c;
}

TankConfig TankConfig::preset(const std::string& name, const std::string& where)
{
  if (name == "small") return small();
  if (name == "10k") return preset_10k();
  fail(where, ": unknown preset '", name, "' (use small or 10k)");
}

std::vector<glm::vec3> block_lattice(const TankConfig& c)
{
  std::vector<glm::vec3> out;
  glm::ivec3 n = block_counts(c);
  out.reserve(size_t(n.x) * n.y * n.z);
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x)
        out.push_back(c.block_min + c.particle_spacing * (glm::vec3(x, y, z) + 0.5f));
  return out;
}

std::vector<glm::vec3> wall_particles(const TankConfig& c)
{
  // The rest lattice (spacing d, from d/2) extended by `layers` cells beyond the floor and the
  // four sides; the points outside the tank are the wall. No lid: the clamp is the lid.
  const int layers = int(std::ceil(c.support_radius / c.particle_spacing - 1e-4f));
  glm::ivec3 n = glm::ivec3(glm::round(c.tank_size / c.particle_spacing));
  std::vector<glm::vec3> out;
  for (int z = -layers; z < n.z + layers; ++z)
    for (int y = -layers; y < n.y; ++y)
      for (int x = -layers; x < n.x + layers; ++x) {
        bool inside = x >= 0 && x < n.x && y >= 0 && z >= 0 && z < n.z;
        if (!inside) out.push_back(c.particle_spacing * (glm::vec3(x, y, z) + 0.5f));
      }
  return out;
}

std::vector<glm::vec3> nozzle_points(const TankConfig& c)
{
  std::vector<glm::vec3> out;
  float speed = glm::length(c.source_velocity);
  if (!(speed > 0)) return {c.source_position};
  glm::vec3 axis = c.source_velocity / speed;
  // A basis of the disc: the world axis least aligned with the flow, made perpendicular.
  glm::vec3 a = std::fabs(axis.x) < 0.6f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  glm::vec3 e1 = glm::normalize(glm::cross(axis, a)), e2 = glm::cross(axis, e1);
  int reach = int(std::floor(c.nozzle_radius / c.particle_spacing + 1e-4f));
  for (int j = -reach; j <= reach; ++j)
    for (int i = -reach; i <= reach; ++i)
      if (float(i * i + j * j) * c.particle_spacing * c.particle_spacing <=
          c.nozzle_radius * c.nozzle_radius * (1 + 1e-4f))
        out.push_back(c.source_position + c.particle_spacing * (float(i) * e1 + float(j) * e2));
  return out;
}

void validate_tank_config(const TankConfig& c)
{
  if (!finite3(c.tank_size) || !(c.tank_size.x > 0 && c.tank_size.y > 0 && c.tank_size.z > 0))
    bad_field("tank_size", "every side must be finite and > 0");
  if (std::max({c.tank_size.x, c.tank_size.y, c.tank_size.z}) > 1e3f) bad_field("tank_size", "sides above 1000 m");
  need_positive("particle_spacing", c.particle_spacing);
  // The wall particles continue the rest lattice, so every side holds whole spacings.
  for (int a = 0; a < 3; ++a) {
    double cells = double(c.tank_size[a]) / c.particle_spacing;
    if (cells < 0.999 || std::fabs(cells - std::round(cells)) > 1e-3 + 1e-6 * cells)
      bad_field("tank_size", "side ", "xyz"[a], " = ", c.tank_size[a], " m is not a whole number of particle_spacing ",
                c.particle_spacing, " m (", cells, ")");
  }
  need_positive("support_radius", c.support_radius);
  if (c.support_radius < 1e-3f || c.support_radius > 100)
    bad_field("support_radius", c.support_radius, " is outside 0.001..100 m (the kernel constants 1/h^9 in float)");
  if (c.support_radius < c.particle_spacing || c.support_radius > 4 * c.particle_spacing)
    bad_field("support_radius", c.support_radius, " must be 1..4 times particle_spacing ", c.particle_spacing,
              " (2 is usual: about 30 neighbours)");
  need_positive("rest_density", c.rest_density);
  if (!(std::isfinite(c.particle_mass) && c.particle_mass >= 0))
    bad_field("particle_mass", c.particle_mass, " must be finite and >= 0 (0: calibrated from the lattice)");
  need_positive("stiffness", c.stiffness);
  if (!(std::isfinite(c.viscosity) && c.viscosity >= 0)) bad_field("viscosity", c.viscosity, " must be finite and >= 0");
  if (!finite3(c.gravity)) bad_field("gravity", "must be finite");
  need_positive("time_step", c.time_step);
  if (c.time_step > 1) bad_field("time_step", c.time_step, " s is above 1 s");
  if (!(std::isfinite(c.cfl) && c.cfl > 0 && c.cfl <= 1)) bad_field("cfl", c.cfl, " must be in (0, 1]");
  if (c.max_substeps < 1 || c.max_substeps > 100000) bad_field("max_substeps", c.max_substeps, " is outside 1..100000");
  need_unit("wall_restitution", c.wall_restitution);
  need_unit("wall_friction", c.wall_friction);
  // The wall particles: the lattice ceil(h / d) layers deep around the floor and sides.
  glm::dvec3 lattice = glm::round(glm::dvec3(c.tank_size) / double(c.particle_spacing));
  double layers = std::ceil(c.support_radius / c.particle_spacing - 1e-4);
  double walls = (lattice.x + 2 * layers) * (lattice.y + layers) * (lattice.z + 2 * layers) -
                 lattice.x * lattice.y * lattice.z;
  if (walls > kMaxTankParticles)
    bad_field("tank_size", "the tank's walls take ", walls, " wall particles at particle_spacing ",
              c.particle_spacing, " m (limit ", kMaxTankParticles, ")");
  glm::ivec3 cells = grid_cells(c);
  if (double(cells.x) * cells.y * cells.z > double(kMaxCells))
    bad_field("tank_size", "the tank spans ", double(cells.x) * cells.y * cells.z, " grid cells of the support radius (limit ",
              kMaxCells, ")");
  if (!finite3(c.block_min) || !finite3(c.block_max)) bad_field("block_min/block_max", "must be finite");
  glm::vec3 extent = c.block_max - c.block_min;
  if (extent.x > 0 && extent.y > 0 && extent.z > 0 &&
      (glm::any(glm::lessThan(c.block_min, glm::vec3(0))) || glm::any(glm::greaterThan(c.block_max, c.tank_size))))
    bad_field("block_min/block_max", "the block reaches outside the tank [0, tank_size]");
  glm::ivec3 n = block_counts(c);  // now bounded by the tank
  double block = double(n.x) * n.y * n.z;
  if (!(std::isfinite(c.source_rate) && c.source_rate >= 0))
    bad_field("source_rate", c.source_rate, " must be finite and >= 0");
  if (c.max_particles > kMaxTankParticles) bad_field("max_particles", c.max_particles, " is above ", kMaxTankParticles);
  if (block > c.max_particles)
    bad_field("max_particles", c.max_particles, " is below the ", block, " particles of the block");
  if (c.source_rate > 0 && c.max_particles > block) {
    if (!finite3(c.source_position) || !finite3(c.source_velocity)) bad_field("source_position/velocity", "must be finite");
    float speed = glm::length(c.source_velocity);
    if (!(speed > 0)) bad_field("source_velocity", "is zero: emitted particles would pile up on the nozzle");
    if (!(std::isfinite(c.nozzle_radius) && c.nozzle_radius >= 0 &&
          c.nozzle_radius <= std::max({c.tank_size.x, c.tank_size.y, c.tank_size.z})))
      bad_field("nozzle_radius", c.nozzle_radius, " must be finite, >= 0 and within the tank's largest side");
    std::vector<glm::vec3> pts = nozzle_points(c);
    for (const glm::vec3& q : pts)
      if (glm::any(glm::lessThan(q, glm::vec3(0))) || glm::any(glm::greaterThan(q, c.tank_size)))
        bad_field("source_position", "the nozzle disc reaches outside the tank (point [", q.x, ", ", q.y, ", ", q.z,
                  "])");
    // Successive layers of the disc leave speed * P / rate apart; closer than 0.75 d would
    // start them overlapping (a pressure spike).
    double layer = speed * double(pts.size()) / c.source_rate;
    if (layer < 0.75 * c.particle_spacing)
      bad_field("source_rate", c.source_rate, " particles/s puts the nozzle's layers ", layer,
                " m apart, under 0.75 particle_spacing; at most ", speed * pts.size() / (0.75 * c.particle_spacing),
                " for this nozzle and speed");
  }
  if (block == 0 && !(c.source_rate > 0 && c.max_particles > 0))
    bad_field("block_min/block_max, source_rate", "no fluid: the block is empty and the source emits nothing");
  need_positive("render_radius", c.render_radius);
  if (!std::isfinite(c.render_strength)) bad_field("render_strength", c.render_strength, " is not finite");
}

struct SphTank::Device {
  cl_program program = nullptr;
  ClKernel count_cells, scan_cells, fill_cells, sort_cells, density, forces, integrate, write_nodes;
  ClBuffer pos, vel, accel, dens, cell_of, rank, sorted, cell_count, cell_start, max_bits, nodes;
  uint32_t capacity = 0, cells = 0;  // capacity: wall plus the most fluid particles
  size_t scan_group = 0;
};

SphTank::SphTank(ClRuntime& runtime, const TankConfig& config) : runtime_(runtime), config_(config)
{
  validate_tank_config(config_);
  mass_ = config_.particle_mass > 0 ? config_.particle_mass : float(lattice_mass(config_));
  dev_ = std::make_unique<Device>();
  Device& d = *dev_;
  // The scan's work-group: 256, or the largest power of two the device allows.
  d.scan_group = 256;
  while (d.scan_group > runtime.max_work_group_size()) d.scan_group /= 2;
  d.program = runtime.program("sph_sim.cl", {{"BC_SCAN_WG", std::to_string(d.scan_group)}});
  auto kernel = [&](ClKernel& k, const char* name) { k = make_kernel(d.program, name); };
  kernel(d.count_cells, "sph_count_cells");
  kernel(d.scan_cells, "sph_scan_cells");
  kernel(d.fill_cells, "sph_fill_cells");
  kernel(d.sort_cells, "sph_sort_cells");
  kernel(d.density, "sph_density");
  kernel(d.forces, "sph_forces");
  kernel(d.integrate, "sph_integrate");
  kernel(d.write_nodes, "sph_write_nodes");
  glm::ivec3 cells = grid_cells(config_);
  d.cells = uint32_t(cells.x * cells.y * cells.z);
  std::vector<glm::vec3> walls = wall_particles(config_);
  boundary_count_ = uint32_t(walls.size());
  d.capacity = boundary_count_ + std::max<uint32_t>(config_.max_particles, 1);
  size_t total = 0;
  const char* particles = "lower max_particles (or tank_size: fewer wall particles)";
  const char* cells_setting = "lower tank_size or raise support_radius (fewer grid cells)";
  auto buffer = [&](ClBuffer& b, size_t bytes, const char* what, const char* setting) {
    make_buffer(runtime, b, bytes, nullptr, what, setting, total, true);
  };
  const size_t n = d.capacity;
  buffer(d.pos, n * 16, "SPH positions", particles);
  buffer(d.vel, n * 16, "SPH velocities", particles);
  buffer(d.accel, n * 16, "SPH accelerations", particles);
  buffer(d.dens, n * 4, "SPH densities", particles);
  buffer(d.cell_of, n * 4, "SPH particle cells", particles);
  buffer(d.rank, n * 4, "SPH cell ranks", particles);
  buffer(d.sorted, n * 4, "SPH sorted particles", particles);
  buffer(d.cell_count, size_t(d.cells) * 4, "SPH cell counts", cells_setting);
  buffer(d.cell_start, (size_t(d.cells) + 1) * 4, "SPH cell starts", cells_setting);
  buffer(d.max_bits, 8, "SPH speed bound", "(a fixed size)");
  buffer(d.nodes, std::max<size_t>(config_.max_particles, 1) * sizeof(Node), "SPH render nodes", particles);
  nodes_buffer_ = d.nodes.h;
  upload_particles(runtime.queue(), d.pos.h, d.vel.h, 0, walls, std::vector<glm::vec3>(walls.size(), glm::vec3(0)));
  reset();
}

SphTank::~SphTank() = default;

namespace {

void launch(ClRuntime& rt, cl_kernel k, size_t items, const char* name, size_t local = 0)
{
  if (local) enqueue_1d(rt, k, items, local, name);
  else enqueue_1d_rounded(rt, k, items, kGroup, name);
}

}  // namespace

void SphTank::reset()
{
  std::vector<glm::vec3> x = block_lattice(config_);
  emitted_ = 0;
  block_count_ = uint32_t(x.size());
  upload_particles(runtime_.queue(), dev_->pos.h, dev_->vel.h, boundary_count_, x,
                   std::vector<glm::vec3>(x.size(), glm::vec3(0)));
  count_ = block_count_;
  time_ = 0;
  substeps_ = 0;
  last_dt_ = 0;
  last_max_speed_ = 0;
  emit_until(0);
  cl_uint boundary = boundary_count_, count = count_;
  set_args(dev_->write_nodes.h, "sph_write_nodes", boundary, count, dev_->pos.h, config_.render_radius,
           config_.render_strength, dev_->nodes.h);
  launch(runtime_, dev_->write_nodes.h, count_, "sph_write_nodes");
  cl_check(clFinish(runtime_.queue()), "clFinish(SPH reset)");
}

void SphTank::set_fluid(const std::vector<glm::vec3>& x, const std::vector<glm::vec3>& v)
{
  if (x.size() != v.size()) fail("SphTank::set_fluid: ", x.size(), " positions but ", v.size(), " velocities");
  if (x.size() > config_.max_particles)
    fail("SphTank::set_fluid: ", x.size(), " particles exceed max_particles ", config_.max_particles);
  for (size_t i = 0; i < x.size(); ++i)
    if (!finite3(x[i]) || !finite3(v[i]) || glm::any(glm::lessThan(x[i], glm::vec3(0))) ||
        glm::any(glm::greaterThan(x[i], config_.tank_size)))
      fail("SphTank::set_fluid: particle ", i, " at [", x[i].x, ", ", x[i].y, ", ", x[i].z,
           "] is not finite or outside the tank");
  upload_particles(runtime_.queue(), dev_->pos.h, dev_->vel.h, boundary_count_, x, v);
  count_ = uint32_t(x.size());
  block_count_ = count_;
  emitted_ = config_.max_particles - block_count_;  // the source is done
  cl_uint boundary = boundary_count_, count = count_;
  set_args(dev_->write_nodes.h, "sph_write_nodes", boundary, count, dev_->pos.h, config_.render_radius,
           config_.render_strength, dev_->nodes.h);
  launch(runtime_, dev_->write_nodes.h, count_, "sph_write_nodes");
}

void SphTank::emit_until(double t)
{
  if (!(config_.source_rate > 0)) return;
  const uint32_t source_total = config_.max_particles - block_count_;
  std::vector<glm::vec3> pts = nozzle_points(config_);
  std::vector<glm::vec3> x, v;
  while (emitted_ + x.size() < source_total) {
    uint32_t k = emitted_ + uint32_t(x.size());
    double t_k = double(k) / config_.source_rate;
    if (t_k > t) break;
    // Where it would be had it left exactly at t_k.
    x.push_back(pts[k % pts.size()] + config_.source_velocity * float(t - t_k));
    v.push_back(config_.source_velocity);
  }
  for (glm::vec3& p : x) p = glm::clamp(p, glm::vec3(0), config_.tank_size);
  upload_particles(runtime_.queue(), dev_->pos.h, dev_->vel.h, boundary_count_ + count_, x, v);
  emitted_ += uint32_t(x.size());
  count_ += uint32_t(x.size());
}

void SphTank::refresh_forces(float* max_speed, float* max_accel)
{
  Device& d = *dev_;
  cl_command_queue q = runtime_.queue();
  sph32::SphParams p = sph_params<sph32::SphParams>(config_, mass_, boundary_count_, count_);
  const cl_uint zero = 0;
  cl_check(clEnqueueFillBuffer(q, d.cell_count.h, &zero, 4, 0, size_t(d.cells) * 4, 0, nullptr, nullptr),
           "clEnqueueFillBuffer(SPH cell counts)");
  set_args(d.count_cells.h, "sph_count_cells", p, d.pos.h, d.cell_count.h, d.cell_of.h, d.rank.h);
  launch(runtime_, d.count_cells.h, p.count, "sph_count_cells");  // wall and fluid
  cl_uint cells = d.cells;
  set_args(d.scan_cells.h, "sph_scan_cells", d.cell_count.h, d.cell_start.h, cells);
  launch(runtime_, d.scan_cells.h, d.scan_group, "sph_scan_cells", d.scan_group);
  set_args(d.fill_cells.h, "sph_fill_cells", p, d.cell_of.h, d.rank.h, d.cell_start.h, d.sorted.h);
  launch(runtime_, d.fill_cells.h, p.count, "sph_fill_cells");
  set_args(d.sort_cells.h, "sph_sort_cells", d.cell_start.h, d.sorted.h, cells);
  launch(runtime_, d.sort_cells.h, d.cells, "sph_sort_cells");
  set_args(d.density.h, "sph_density", p, d.pos.h, d.cell_start.h, d.sorted.h, d.dens.h);
  launch(runtime_, d.density.h, count_, "sph_density");
  cl_check(clEnqueueFillBuffer(q, d.max_bits.h, &zero, 4, 0, 8, 0, nullptr, nullptr),
           "clEnqueueFillBuffer(SPH speed bound)");
  set_args(d.forces.h, "sph_forces", p, d.pos.h, d.vel.h, d.dens.h, d.cell_start.h, d.sorted.h, d.accel.h,
           d.max_bits.h);
  launch(runtime_, d.forces.h, count_, "sph_forces");
  cl_uint bits[2] = {0, 0};
  cl_check(clEnqueueReadBuffer(q, d.max_bits.h, CL_TRUE, 0, 8, bits, 0, nullptr, nullptr),
           "clEnqueueReadBuffer(SPH speed bound)");
  std::memcpy(max_speed, &bits[0], 4);
  std::memcpy(max_accel, &bits[1], 4);
}

double SphTank::substep(double remaining)
{
  Device& d = *dev_;
  sph32::SphParams p = sph_params<sph32::SphParams>(config_, mass_, boundary_count_, count_);
  float vmax = 0, amax = 0;
  refresh_forces(&vmax, &amax);
  if (!std::isfinite(vmax) || !std::isfinite(amax))
    fail("SPH tank: the simulation blew up at t = ", time_, " s (a speed or acceleration is not finite; lower "
         "time_step or stiffness, or raise viscosity)");
  last_max_speed_ = vmax;
  // CFL with the speed of sound c = sqrt(k) of p = k (rho - rho0), the force limit of
  // Monaghan, and the explicit viscosity limit.
  double h = config_.support_radius;
  double limit = config_.cfl * h / (std::sqrt(double(config_.stiffness)) + vmax);
  if (amax > 0) limit = std::min(limit, 0.25 * std::sqrt(h / amax));
  if (config_.viscosity > 0) limit = std::min(limit, 0.125 * h * h * config_.rest_density / config_.viscosity);
  double dt = remaining / std::ceil(remaining / limit * (1 - 1e-9));
  float dtf = float(dt);
  set_args(d.integrate.h, "sph_integrate", p, dtf, d.pos.h, d.vel.h, d.accel.h);
  launch(runtime_, d.integrate.h, count_, "sph_integrate");
  time_ += dt;
  ++substeps_;
  last_dt_ = dt;
  emit_until(time_);
  return dt;
}

void SphTank::step(int n)
{
  if (n < 0) fail("SphTank::step: ", n, " steps");
  for (int s = 0; s < n; ++s) {
    double remaining = config_.time_step;
    int taken = 0;
    while (remaining > 1e-9 * config_.time_step) {
      if (++taken > config_.max_substeps)
        fail("SPH tank: step at t = ", time_, " s needed more than max_substeps = ", config_.max_substeps,
             " sub-steps (last ", last_dt_, " s, |v|max ", last_max_speed_,
             " m/s): the fluid is blowing up; lower time_step or stiffness, or raise viscosity");
      remaining -= substep(remaining);
    }
  }
  cl_uint boundary = boundary_count_, count = count_;
  set_args(dev_->write_nodes.h, "sph_write_nodes", boundary, count, dev_->pos.h, config_.render_radius,
           config_.render_strength, dev_->nodes.h);
  launch(runtime_, dev_->write_nodes.h, count_, "sph_write_nodes");
}

namespace {

std::vector<glm::vec3> read_vec3(cl_command_queue q, cl_mem m, uint32_t first, uint32_t count, const char* what,
                                 std::vector<float>* w)
{
  std::vector<float4> raw(count);
  if (count)
    cl_check(clEnqueueReadBuffer(q, m, CL_TRUE, size_t(first) * 16, size_t(count) * 16, raw.data(), 0, nullptr, nullptr),
             what);
  std::vector<glm::vec3> out(count);
  if (w) w->resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    out[i] = {raw[i].x, raw[i].y, raw[i].z};
    if (w) (*w)[i] = raw[i].w;
  }
  return out;
}

}  // namespace

std::vector<glm::vec3> SphTank::positions()
{
  return read_vec3(runtime_.queue(), dev_->pos.h, boundary_count_, count_, "clEnqueueReadBuffer(SPH positions)",
                   nullptr);
}

std::vector<glm::vec3> SphTank::velocities()
{
  return read_vec3(runtime_.queue(), dev_->vel.h, boundary_count_, count_, "clEnqueueReadBuffer(SPH velocities)",
                   nullptr);
}

std::vector<float> SphTank::densities()
{
  float vmax = 0, amax = 0;
  refresh_forces(&vmax, &amax);
  std::vector<float> rho(count_);
  if (count_)
    cl_check(clEnqueueReadBuffer(runtime_.queue(), dev_->dens.h, CL_TRUE, size_t(boundary_count_) * 4,
                                 size_t(count_) * 4, rho.data(), 0, nullptr, nullptr),
             "clEnqueueReadBuffer(SPH densities)");
  return rho;
}

std::vector<glm::vec3> SphTank::accelerations()
{
  float vmax = 0, amax = 0;
  refresh_forces(&vmax, &amax);
  return read_vec3(runtime_.queue(), dev_->accel.h, boundary_count_, count_, "clEnqueueReadBuffer(SPH accelerations)",
                   nullptr);
}

SimStats SphTank::stats()
{
  SimStats s;
  s.particles = count_;
  s.time = time_;
  s.substeps = substeps_;
  s.last_dt = last_dt_;
  std::vector<float> rho = densities();  // refreshes the grid, densities and surface indicator
  std::vector<float> surface;
  read_vec3(runtime_.queue(), dev_->accel.h, boundary_count_, count_, "clEnqueueReadBuffer(SPH surface indicator)",
            &surface);
  std::vector<glm::vec3> x = positions(), v = velocities();
  if (count_ == 0) return s;
  const double rho0 = config_.rest_density;
  s.density_ratio_min = HUGE_VAL;
  s.density_ratio_max = -HUGE_VAL;
  s.position_min = glm::vec3(HUGE_VALF);
  s.position_max = glm::vec3(-HUGE_VALF);
  double sum_all = 0, sum_interior = 0;
  for (uint32_t i = 0; i < count_; ++i) {
    s.finite = s.finite && finite3(x[i]) && finite3(v[i]) && std::isfinite(rho[i]);
    double ratio = rho[i] / rho0, err = std::fabs(ratio - 1);
    s.density_ratio_min = std::min(s.density_ratio_min, ratio);
    s.density_ratio_max = std::max(s.density_ratio_max, ratio);
    s.max_compression = std::max(s.max_compression, ratio - 1);
    sum_all += err;
    // Interior: off the free surface (Müller's colour-field gradient) and not spray (a lone
    // droplet has no gradient either, but only a fifth of rho0).
    if (surface[i] < 0.5f && ratio > 0.5) {
      ++s.interior_particles;
      sum_interior += err;
      s.interior_max_abs_density_error = std::max(s.interior_max_abs_density_error, err);
    }
    s.max_speed = std::max(s.max_speed, double(glm::length(v[i])));
    s.position_min = glm::min(s.position_min, x[i]);
    s.position_max = glm::max(s.position_max, x[i]);
  }
  s.mean_abs_density_error = sum_all / count_;
  if (s.interior_particles) s.interior_mean_abs_density_error = sum_interior / s.interior_particles;
  return s;
}

Scene tank_scene(const TankConfig& config)
{
  Scene s = parse_scene(R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "nodes": []})", "tank scene");  // every default, lights included
  s.source = "tank scene";
  s.field.kernel = BC_KERNEL_CUBIC;
  s.field.mode = BC_MODE_SUM;
  s.field.threshold = 0.5;
  s.material.color = {0.25, 0.45, 0.85};
  s.material.specular = 0.6;
  // Frame the tank, not the fluid: the eight corners as small nodes.
  std::vector<SceneNode> corners;
  for (int k = 0; k < 8; ++k)
    corners.push_back({glm::dvec3((k & 1) ? config.tank_size.x : 0, (k & 2) ? config.tank_size.y : 0,
                                  (k & 4) ? config.tank_size.z : 0),
                       double(config.render_radius), 1});
  s.camera = frame_nodes(corners);
  return s;
}

}  // namespace bc
