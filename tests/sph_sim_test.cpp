// The SPH tank (host/sim/sph_tank.h) and the blend demo on the real PoCL device: the pour
// keeps its particles inside the tank with bounded density error, the device grid gives the
// host's brute-force densities and forces, a lattice at rest stays at rest, the source emits
// what it is told, the render nodes are the particles, and `blobcast sim` writes frames that
// `blobcast render` reads. docs/simulation.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "cli_runner.h"
#include "core/error.h"
#include "io/particle_reader.h"
#include "sim/blend_demo.h"
#include "sim/sph_math_cpu.h"
#include "sim/sph_tank.h"
#include "test_support.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

// Tolerance on "inside the tank": the clamp puts a particle exactly on a wall plane (float).
constexpr float kInsideTolerance = 1e-6f;

void expect_inside(const TankConfig& c, const std::vector<glm::vec3>& x, const char* when)
{
  for (size_t i = 0; i < x.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      ASSERT_TRUE(std::isfinite(x[i][a])) << when << ": particle " << i;
      ASSERT_GE(x[i][a], -kInsideTolerance) << when << ": particle " << i << " axis " << a;
      ASSERT_LE(x[i][a], c.tank_size[a] + kInsideTolerance) << when << ": particle " << i << " axis " << a;
    }
  }
}

std::vector<Node> read_nodes(cl_mem buffer, size_t count)
{
  std::vector<Node> nodes(count);
  cl_check(clEnqueueReadBuffer(test::runtime().queue(), buffer, CL_TRUE, 0, count * sizeof(Node), nodes.data(), 0,
                               nullptr, nullptr),
           "read render nodes");
  return nodes;
}

// Particle k leaves the nozzle at t = k / rate (k = 0 at t = 0).
uint32_t expected_emitted(const TankConfig& c, double t)
{
  return std::min<uint32_t>(c.max_particles, uint32_t(std::floor(t * c.source_rate + 1e-9)) + 1);
}

TEST(SphTank, PourOfAThousandStepsKeepsEveryParticleInsideWithBoundedDensityError)
{
  TankConfig c = TankConfig::small();
  SphTank tank(test::runtime(), c);
  for (int block = 1; block <= 10; ++block) {
    tank.step(100);
    EXPECT_EQ(tank.particle_count(), expected_emitted(c, tank.time())) << "t = " << tank.time();
    expect_inside(c, tank.positions(), "pour");
  }
  EXPECT_NEAR(tank.time(), 1000 * double(c.time_step), 1e-9);
  // The source stopped at 0.4 s: exactly max_particles, nothing lost or duplicated.
  ASSERT_EQ(tank.particle_count(), c.max_particles);
  SimStats s = tank.stats();
  ASSERT_TRUE(s.finite);
  EXPECT_EQ(s.particles, c.max_particles);
  // Settled (1.6 s after the pour ended): measured 0.5% mean error over all particles,
  // 0.8% mean and 1.5% max inside, rho/rho0 up to 1.015, |v| a few cm/s.
  EXPECT_LT(s.mean_abs_density_error, 0.03);
  EXPECT_GT(s.interior_particles, 20u);
  EXPECT_LT(s.interior_mean_abs_density_error, 0.03);
  EXPECT_LT(s.interior_max_abs_density_error, 0.08);
  EXPECT_LT(s.density_ratio_max, 1.08);
  EXPECT_LT(s.max_speed, 0.2);
  // The pool lies on the floor: about 100 d^3 over the 0.12 x 0.12 floor is 2-3 layers.
  EXPECT_LT(s.position_max.y, 4 * c.particle_spacing);
}

TEST(SphTank, DeviceGridMatchesHostBruteForceOnARandomBlock)
{
  TankConfig c = TankConfig::small();
  c.max_particles = 400;
  SphTank tank(test::runtime(), c);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<glm::vec3> x(400), v(400);
  // A random block across the floor corner (wall particles in range) and into the middle.
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = {0.07f * u(rng), 0.06f * u(rng), 0.002f + 0.09f * u(rng)};
    v[i] = {u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f};
  }
  tank.set_fluid(x, v);
  std::vector<float> rho = tank.densities();
  ASSERT_EQ(rho.size(), x.size());

  std::vector<glm::vec3> walls = wall_particles(c);
  ASSERT_EQ(walls.size(), tank.wall_particle_count());
  sph64::SphParams p = tank_params64(c, tank.particle_mass(), uint32_t(walls.size()), uint32_t(x.size()));
  std::vector<glm::dvec3> all;
  for (const glm::vec3& w : walls) all.push_back(w);
  for (const glm::vec3& q : x) all.push_back(q);
  // Densities: every pair, O(N^2), with the same BC_FN kernel.
  std::vector<double> host_rho(x.size());
  double worst = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    double sum = 0;
    for (const glm::dvec3& q : all) {
      glm::dvec3 d = glm::dvec3(x[i]) - q;
      sum += sph64::sph_poly6(p, glm::dot(d, d));
    }
    host_rho[i] = p.mass * sum;
    worst = std::max(worst, std::fabs(rho[i] - host_rho[i]) / host_rho[i]);
  }
  EXPECT_LT(worst, 1e-5) << "largest relative density difference";

  // Accelerations from the same densities: the device's grid loop against every pair.
  std::vector<glm::vec3> xs = tank.positions();
  ASSERT_EQ(xs, x);
  double max_a = 0, max_diff = 0;
  std::vector<glm::dvec3> host_a(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    double acc[3] = {p.gx, p.gy, p.gz}, colour[3] = {0, 0, 0};
    sph64::real4 xi{x[i].x, x[i].y, x[i].z, 0}, vi{v[i].x, v[i].y, v[i].z, 0};
    double pi = sph64::sph_pressure(p, host_rho[i]);
    for (size_t j = 0; j < all.size(); ++j) {
      if (j == walls.size() + i) continue;
      sph64::real4 xj{all[j].x, all[j].y, all[j].z, 0};
      if (j < walls.size()) {
        sph64::real4 rest{0, 0, 0, 0};
        sph64::sph_pair_terms(p, xi, vi, host_rho[i], pi, xj, rest, p.rest_density, 0, acc, colour);
      } else {
        size_t k = j - walls.size();
        sph64::real4 vj{v[k].x, v[k].y, v[k].z, 0};
        sph64::sph_pair_terms(p, xi, vi, host_rho[i], pi, xj, vj, host_rho[k], sph64::sph_pressure(p, host_rho[k]),
                              acc, colour);
      }
    }
    host_a[i] = {acc[0], acc[1], acc[2]};
    max_a = std::max(max_a, glm::length(host_a[i]));
  }
  std::vector<glm::vec3> a = tank.accelerations();
  ASSERT_EQ(a.size(), x.size());
  ASSERT_GT(max_a, 1.0);
  for (size_t i = 0; i < x.size(); ++i) max_diff = std::max(max_diff, glm::length(glm::dvec3(a[i]) - host_a[i]));
  // float against double over ~30 neighbours, with pressures k (rho - rho0) that cancel.
  EXPECT_LT(max_diff, 1e-4 * max_a) << "largest acceleration difference, |a|max " << max_a;
}

TEST(SphTank, LatticeAtRestWithoutGravityStaysExactlyAtRest)
{
  // The wall particles continue the rest lattice, so a block filling the tank's floor is in
  // equilibrium at rho0 everywhere but its free top: nothing may move.
  TankConfig c = TankConfig::small();
  c.gravity = glm::vec3(0);
  c.source_rate = 0;
  c.block_min = {0, 0, 0};
  c.block_max = {0.12f, 0.08f, 0.12f};
  c.max_particles = 6 * 4 * 6;
  SphTank tank(test::runtime(), c);
  ASSERT_EQ(tank.particle_count(), 144u);
  std::vector<glm::vec3> x0 = tank.positions();
  SimStats s0 = tank.stats();
  EXPECT_NEAR(s0.density_ratio_max, 1.0, 1e-4);  // lattice-calibrated mass: rho0 up to the walls
  tank.step(200);
  SimStats s = tank.stats();
  EXPECT_LT(s.max_speed, 1e-6);
  std::vector<glm::vec3> x = tank.positions();
  for (size_t i = 0; i < x.size(); ++i) EXPECT_LT(glm::length(x[i] - x0[i]), 1e-6f) << i;
}

TEST(SphTank, HydrostaticBlockSettlesAndStaysAtRest)
{
  TankConfig c = TankConfig::small();
  c.source_rate = 0;
  c.block_min = {0, 0, 0};
  c.block_max = {0.12f, 0.08f, 0.12f};
  c.max_particles = 6 * 4 * 6;
  SphTank tank(test::runtime(), c);
  tank.step(750);  // 1.5 s: the block settles under gravity
  std::vector<glm::vec3> settled = tank.positions();
  double worst_speed = 0;
  for (int k = 0; k < 5; ++k) {
    tank.step(50);
    worst_speed = std::max(worst_speed, tank.stats().max_speed);
  }
  // Measured: |v|max under 0.04 m/s over the second second; the fluid falls 0.08 m from rest.
  EXPECT_LT(worst_speed, 0.1);
  std::vector<glm::vec3> x = tank.positions();
  double drift = 0;
  for (size_t i = 0; i < x.size(); ++i) drift = std::max(drift, double(glm::length(x[i] - settled[i])));
  EXPECT_LT(drift, 0.5 * c.particle_spacing);
  std::printf("hydrostatic: |v|max %.4f m/s, largest drift %.5f m over 0.5 s\n", worst_speed, drift);
  SimStats s = tank.stats();
  EXPECT_LT(s.interior_mean_abs_density_error, 0.02);
  expect_inside(c, x, "hydrostatic");
}

TEST(SphTank, SourceEmitsTheConfiguredCountFromTheNozzle)
{
  TankConfig c = TankConfig::small();
  c.max_particles = 37;
  SphTank tank(test::runtime(), c);
  EXPECT_EQ(tank.particle_count(), 1u);  // particle 0 leaves at t = 0
  std::vector<glm::vec3> nozzle = nozzle_points(c);
  ASSERT_EQ(nozzle.size(), 5u);  // the lattice points within 0.02 m: the centre and 4 neighbours
  for (int k = 0; k < 20; ++k) {
    tank.step(5);
    EXPECT_EQ(tank.particle_count(), expected_emitted(c, tank.time())) << "t = " << tank.time();
    // The newest particle left less than one step ago: within |v| dt (+ the sub-step's fall) of its nozzle point.
    std::vector<glm::vec3> x = tank.positions();
    uint32_t n = tank.particle_count();
    if (n == c.max_particles) break;
    glm::vec3 newest = x[n - 1];
    float gap = glm::length(newest - nozzle[(n - 1) % nozzle.size()]);
    EXPECT_LT(gap, glm::length(c.source_velocity) * c.time_step * 5 + 1e-4f) << "particle " << n - 1;
  }
  tank.step(200);
  EXPECT_EQ(tank.particle_count(), 37u);
  tank.reset();
  EXPECT_EQ(tank.particle_count(), 1u);
  EXPECT_EQ(tank.time(), 0);
}

TEST(SphTank, RenderNodesAreTheParticlesInWorldSpace)
{
  TankConfig c = TankConfig::small();
  SphTank tank(test::runtime(), c);
  tank.step(60);
  cl_check(clFinish(test::runtime().queue()), "clFinish");
  std::vector<glm::vec3> x = tank.positions();
  std::vector<Node> nodes = read_nodes(tank.render_nodes(), x.size());
  ASSERT_GT(x.size(), 10u);
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(nodes[i].centre_radius.x, x[i].x);
    EXPECT_EQ(nodes[i].centre_radius.y, x[i].y);
    EXPECT_EQ(nodes[i].centre_radius.z, x[i].z);
    EXPECT_EQ(nodes[i].centre_radius.w, c.render_radius);
    EXPECT_EQ(nodes[i].strength_hull.x, c.render_strength);
    EXPECT_EQ(nodes[i].strength_hull.y, 0);
    EXPECT_EQ(nodes[i].strength_hull.z, 0);
    EXPECT_EQ(nodes[i].strength_hull.w, 0);
  }
  Scene s = tank_scene(c);
  EXPECT_TRUE(s.nodes.empty());
  EXPECT_EQ(s.field.kernel, BC_KERNEL_CUBIC);
  // The camera sees the whole tank: its centre is straight ahead.
  glm::dvec3 centre = glm::dvec3(c.tank_size) / 2.0;
  glm::dvec3 f = glm::normalize(s.camera.look_at - s.camera.position);
  EXPECT_GT(glm::dot(glm::normalize(centre - s.camera.position), f), 0.999);
}

TEST(SphTank, RendersFromTheDeviceBufferAsFromHostNodes)
{
  // The renderer takes render_nodes() as they are (DeviceNodes, no host round trip); the
  // same particles handed over as scene nodes must give the same image.
  TankConfig c = TankConfig::small();
  SphTank tank(test::runtime(), c);
  tank.step(300);
  Scene scene = tank_scene(c);
  scene.camera.width = scene.camera.height = 64;
  DeviceNodes dn{tank.render_nodes(), tank.particle_count(), nullptr, c.render_radius};
  DeviceRenderer renderer(test::runtime());
  RenderedImage from_device = renderer.render(prepare_frame(scene, dn));
  Scene host = scene;
  for (const glm::vec3& x : tank.positions()) host.nodes.push_back({glm::dvec3(x), c.render_radius, c.render_strength});
  RenderedImage from_host = renderer.render(prepare_frame(host));
  ASSERT_EQ(from_device.pixels.size(), from_host.pixels.size());
  ASSERT_GT(from_host.stats.hits, 50u);
  size_t differ = 0;
  for (size_t i = 0; i < from_host.pixels.size(); ++i)
    differ += (from_device.pixels[i].status == BC_STATUS_MISS) != (from_host.pixels[i].status == BC_STATUS_MISS);
  EXPECT_LE(differ, 2u) << "hit/miss differences of " << from_host.stats.hits << " hits";
}

TEST(SphTank, TenThousandPresetHoldsItsBlockAndRunsAStep)
{
  TankConfig c = TankConfig::preset("10k");
  SphTank tank(test::runtime(), c);
  EXPECT_EQ(tank.particle_count(), 8001u);  // the 20^3 block and the first particle of the nozzle
  tank.step(2);
  EXPECT_TRUE(tank.stats().finite);
  expect_inside(c, tank.positions(), "10k");
}

TEST(SphTank, ConfigErrorsNameTheField)
{
  auto message = [](const TankConfig& c) {
    try {
      validate_tank_config(c);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  TankConfig c = TankConfig::small();
  EXPECT_EQ(message(c), "(accepted)");
  c.stiffness = -1;
  EXPECT_NE(message(c).find("stiffness"), std::string::npos) << message(c);
  c = TankConfig::small();
  c.tank_size.x = 0.125f;
  EXPECT_NE(message(c).find("tank_size"), std::string::npos) << message(c);
  c = TankConfig::small();
  c.source_rate = 5000;
  EXPECT_NE(message(c).find("source_rate"), std::string::npos) << message(c);
  c = TankConfig::small();
  c.source_position = {0.005f, 0.1f, 0.06f};
  EXPECT_NE(message(c).find("source_position"), std::string::npos) << message(c);
  c = TankConfig::small();
  c.support_radius = 0.1f;
  EXPECT_NE(message(c).find("support_radius"), std::string::npos) << message(c);
  c = TankConfig::small();
  c.source_rate = 0;
  EXPECT_NE(message(c).find("no fluid"), std::string::npos) << message(c);
  try {
    TankConfig::preset("huge");
    ADD_FAILURE() << "preset huge accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("huge"), std::string::npos);
  }
}

TEST(BlendDemo, IsDeterministicStaysOnTheFloorAndSettlesAtTheRestDistance)
{
  BlendConfig c;
  BlendDemo a(test::runtime(), c), b(test::runtime(), c);
  double contact = c.node_radius * std::sqrt(1 - std::sqrt(double(c.threshold) / c.node_strength));
  for (int k = 0; k < 60; ++k) {
    a.step(10);
    b.step(10);
    ASSERT_EQ(a.positions(), b.positions()) << "step " << (k + 1) * 10;
    for (const glm::vec3& x : a.positions()) ASSERT_GE(x.y, c.floor_y + contact - 1e-5) << "step " << (k + 1) * 10;
  }
  // 10 s: the three rest on the floor as a triangle of side rest_distance (repulsion inside,
  // attraction outside), at rest.
  std::vector<glm::vec3> x = a.positions();
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) EXPECT_NEAR(glm::length(x[i] - x[j]), c.rest_distance, 0.05) << i << "-" << j;
  for (const glm::vec3& v : a.velocities()) EXPECT_LT(glm::length(v), 0.05);
  for (const glm::vec3& p : x) EXPECT_NEAR(p.y, c.floor_y + contact, 1e-3);
  std::vector<Node> nodes = read_nodes(a.render_nodes(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(nodes[i].centre_radius.x, x[i].x);
    EXPECT_EQ(nodes[i].centre_radius.y, x[i].y);
    EXPECT_EQ(nodes[i].centre_radius.w, c.node_radius);
    EXPECT_EQ(nodes[i].strength_hull.x, c.node_strength);
  }
  a.reset();
  EXPECT_EQ(a.time(), 0);
  EXPECT_EQ(a.positions()[2], c.start[2]);
}

// `blobcast sim` through the binary.
fs::path sim_dir(const std::string& name)
{
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "sim" / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

TEST(SimCli, TankWritesFramesThatRenderReads)
{
  fs::path dir = sim_dir("tank");
  test::CliRun r = test::run_blobcast_logged("sim tank --steps 40 --every 20 --out " + dir.string(),
                                             test::test_log(dir.parent_path(), "sim_"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("steps/s"), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(dir / "frame_0000.ply"));
  ASSERT_TRUE(fs::exists(dir / "frame_0001.ply"));
  EXPECT_FALSE(fs::exists(dir / "frame_0002.ply"));
  ASSERT_TRUE(fs::exists(dir / "scene.json"));
  ASSERT_TRUE(fs::exists(dir / "last_frame.json"));
  // After 40 steps of 2 ms at 250 particles/s: 21 particles, each with radius and velocity.
  ParticleSet p = read_particles((dir / "frame_0001.ply").string());
  EXPECT_EQ(p.positions.size(), 21u);
  ASSERT_EQ(p.radius.size(), 21u);
  EXPECT_FLOAT_EQ(float(p.radius[0]), TankConfig::small().render_radius);
  EXPECT_EQ(p.velocity.size(), 21u);
  for (const glm::dvec3& q : p.positions) EXPECT_TRUE(q.x >= 0 && q.y >= 0 && q.z >= 0);

  test::CliRun one = test::run_blobcast_logged("render --particles " + (dir / "frame_0001.ply").string() +
                                                   " --width 48 --height 48 -o " + (dir / "p.png").string(),
                                               dir / "render_particles.log");
  EXPECT_EQ(one.exit_code, 0) << one.output;
  EXPECT_NE(one.output.find("read 21 particles"), std::string::npos) << one.output;
  EXPECT_TRUE(fs::exists(dir / "p.png"));
  test::CliRun last = test::run_blobcast_logged("render " + (dir / "last_frame.json").string() +
                                                    " --width 48 --height 48 -o " + (dir / "last.png").string(),
                                                dir / "render_last.log");
  EXPECT_EQ(last.exit_code, 0) << last.output;
  EXPECT_NE(last.output.find("21 nodes"), std::string::npos) << last.output;
  test::CliRun seq = test::run_blobcast_logged("render " + (dir / "scene.json").string() +
                                                   " --frames 0-1 --width 48 --height 48 -o '" +
                                                   (dir / "r_%04d.png").string() + "'",
                                               dir / "render_sequence.log");
  EXPECT_EQ(seq.exit_code, 0) << seq.output;
  EXPECT_TRUE(fs::exists(dir / "r_0000.png"));
  EXPECT_TRUE(fs::exists(dir / "r_0001.png"));
}

TEST(SimCli, BlendWritesThreeNodeFrames)
{
  fs::path dir = sim_dir("blend");
  test::CliRun r = test::run_blobcast_logged("sim blend --steps 3 --out " + dir.string(),
                                             test::test_log(dir.parent_path(), "sim_"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ParticleSet p = read_particles((dir / "frame_0002.ply").string());
  EXPECT_EQ(p.positions.size(), 3u);
  ASSERT_EQ(p.strength.size(), 3u);
  EXPECT_EQ(p.strength[0], 1.0);
}

TEST(SimCli, ErrorsNameTheOptionAndExitNonZero)
{
  fs::path dir = sim_dir("errors");
  fs::create_directories(dir);
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"sim tank --steps 0 --out " + dir.string(), "--steps"},
      {"sim tank --steps many --out " + dir.string(), "--steps: 'many'"},
      {"sim tank --out " + dir.string(), "--steps"},
      {"sim tank --steps 5", "--out"},
      {"sim tank --steps 5 --preset huge --out " + dir.string(), "--preset: unknown preset 'huge'"},
      {"sim pond --steps 5 --out " + dir.string(), "unknown simulation 'pond'"},
      {"sim tank --steps 5 --out /proc/blobcast_sim_out", "--out"},
      {"sim tank --steps 5 --every 0 --out " + dir.string(), "--every"},
  };
  int k = 0;
  for (const Case& c : cases) {
    test::CliRun r = test::run_blobcast_logged(c.args, dir / ("case" + std::to_string(k++) + ".log"));
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
  }
  // --out naming an existing file.
  std::ofstream(dir / "file.txt") << "x";
  test::CliRun r = test::run_blobcast_logged("sim tank --steps 5 --out " + (dir / "file.txt").string(), dir / "file.log");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("is not a folder"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace bc
