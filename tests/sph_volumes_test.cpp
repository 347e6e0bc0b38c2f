// The sph field mode: per-particle normalised volumes on the device against the host
// reference, and the level set's known values (one particle; the inside of a lattice).
#include <random>

#include "core/ray_math_cpu.h"
#include "render/sph_volumes.h"
#include "test_support.h"

namespace bc::test {
namespace {

Scene particle_cloud(int count, unsigned seed)
{
  Scene s = basic_scene(BC_KERNEL_CUBIC, BC_MODE_SPH, 0.6, 33);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int i = 0; i < count; ++i) s.nodes.push_back({{u(rng) + 1e4, u(rng), u(rng)}, 0.1, 1.0});  // far from the origin
  s.camera.position = {1e4, 0, 2};
  s.camera.look_at = {1e4, 0, 0};
  return s;
}

TEST(SphVolumes, DeviceMatchesHostReference)
{
  Scene s = particle_cloud(3000, 3);
  Scene dev = resolve_sph_volumes(s, &runtime());
  Scene host = resolve_sph_volumes(s, nullptr);
  ASSERT_EQ(dev.field.mode, BC_MODE_SUM);
  double worst = 0;
  for (size_t i = 0; i < s.nodes.size(); ++i)
    worst = std::max(worst, std::fabs(dev.nodes[i].strength / host.nodes[i].strength - 1));
  EXPECT_LT(worst, 1e-5);
  // Each volume is 1 / (1 + the neighbours' kernel sum): at most 1, and below 1 with neighbours.
  for (const SceneNode& n : host.nodes) ASSERT_TRUE(n.strength > 0 && n.strength <= 1.0);
}

// The host's volumes do not depend on its threads (a render job uses one beside the device's
// start, the judge two), and each is the particle's own: the sum over its neighbours, found
// here by brute force.
TEST(SphVolumes, HostVolumesAreTheSameOnAnyThreadsAndMatchBruteForce)
{
  Scene s = particle_cloud(2500, 7);
  Scene one = resolve_sph_volumes(s, nullptr, nullptr, 1), two = resolve_sph_volumes(s, nullptr, nullptr, 2);
  RenderParams p{};
  p.kernel_family = BC_KERNEL_CUBIC;
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    ASSERT_EQ(one.nodes[i].strength, two.nodes[i].strength) << i;
    double sum = 0;
    for (const SceneNode& n : s.nodes) {
      glm::dvec3 d = n.centre - s.nodes[i].centre;
      sum += cpu64::kernel_value(&p, glm::dot(d, d) / (0.1 * 0.1));
    }
    ASSERT_NEAR(one.nodes[i].strength, 1 / sum, 1e-9 / sum) << i;  // the host sums relative to the centroid
  }
}

TEST(SphVolumes, LoneParticleIsTheCubicIsoSphere)
{
  Scene s = basic_scene(BC_KERNEL_CUBIC, BC_MODE_SPH, 0.6, 33);
  s.nodes = {{{0, 0, 0}, 1.0, 5.0}};  // its given strength is replaced by its volume, 1
  Scene r = resolve_sph_volumes(s, &runtime());
  ASSERT_EQ(r.nodes.size(), 1u);
  EXPECT_DOUBLE_EQ(r.nodes[0].strength, 1.0);
  RenderedImage img = render_device(r);
  // cubic: 1 - 1.5 sigma^2 + 0.75 sigma^3 = 0.6 at sigma = 2 r / R
  double lo = 0, hi = 1;
  for (int i = 0; i < 60; ++i) {
    double m = 0.5 * (lo + hi);
    (1 - 1.5 * m * m + 0.75 * m * m * m > 0.6 ? lo : hi) = m;
  }
  double radius = 0.5 * (lo + hi) / 2;
  EXPECT_NEAR(img.pixels[16 * 33 + 16].normal_depth.w, 4.0 - radius, 1e-4);
}

TEST(SphVolumes, LatticeInteriorIsNearOne)
{
  // A cubic lattice of spacing R/4: the normalised density inside is 1 by construction
  // (the partition of unity sum_i V_i W_i at a particle), so the surface sits near the edge.
  Scene s = basic_scene(BC_KERNEL_CUBIC, BC_MODE_SPH, 0.6, 33, 3.0);
  const double R = 0.2, h = R / 4;
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 16; ++j)
      for (int k = 0; k < 16; ++k) s.nodes.push_back({{(i - 7.5) * h, (j - 7.5) * h, (k - 7.5) * h}, R, 1.0});
  Scene r = resolve_sph_volumes(s, nullptr);
  double centre_sum = 0;
  for (const SceneNode& n : r.nodes) {
    double q = glm::dot(n.centre - glm::dvec3(0.5 * h, 0.5 * h, 0.5 * h), n.centre - glm::dvec3(0.5 * h, 0.5 * h, 0.5 * h)) / (R * R);
    if (q < 1) {
      double sigma = 2 * std::sqrt(q);
      double k = sigma <= 1 ? 1 - 1.5 * sigma * sigma + 0.75 * sigma * sigma * sigma : 0.25 * std::pow(2 - sigma, 3);
      centre_sum += n.strength * k;
    }
  }
  EXPECT_NEAR(centre_sum, 1.0, 0.02);  // at a particle, exactly 1; between particles, close
  RenderedImage img = render_device(r);
  const PixelResult& c = img.pixels[16 * 33 + 16];
  ASSERT_TRUE(is_hit(c));
  // The block's face is at z = 7.5 h; the level 0.6 lies within half a support of it.
  EXPECT_NEAR(c.normal_depth.w, 3.0 - 7.5 * h, 0.5 * R);
}

TEST(SphVolumes, NeedsOneSupportRadius)
{
  Scene s = particle_cloud(10, 1);
  s.nodes[4].radius = 0.2;
  try {
    resolve_sph_volumes(s, nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nodes[4]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("one support radius"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bc::test
