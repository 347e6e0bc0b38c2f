// The independent judge (judge/independent_judge.h) against analytic answers, and the renderer
// against the judge where a ray meets more nodes than its cache holds (BC_RAY_CAPACITY, 64):
// subtractive crowds in sum mode, hull-less crowds in ratio mode and dense positive crowds,
// at 1x, 2x and 10x the capacity. No node may be dropped on a ray: a full cache continues the
// ray (windows, streaming) or marks it unresolved, never a silent miss.
#include <cmath>
#include <cstdio>
#include <random>

#include "judge/independent_judge.h"
#include "judge/reference_compare.h"
#include "test_support.h"

namespace bc::test {
namespace {

constexpr int kCapacity = 64;  // ray_math.h's BC_RAY_CAPACITY

// The radius r at which a lone node of strength s and radius R reaches T: s k(r^2/R^2) = T.
double solo_surface_radius(int kernel, double s, double R, double T, double sharpness = 4)
{
  RenderParams p{};
  p.kernel_family = kernel;
  p.sharpness = static_cast<float>(sharpness);
  p.blinn_floor = static_cast<float>(std::exp(-double(p.sharpness)));
  double lo = 0, hi = 1;  // k decreases in q: bisect q
  for (int it = 0; it < 200; ++it) {
    double q = 0.5 * (lo + hi);
    double k = kernel == BC_KERNEL_POLY6    ? std::pow(1 - q, 3)
               : kernel == BC_KERNEL_BLOB   ? (1 - q) * (1 - q)
               : kernel == BC_KERNEL_WYVILL ? 1 + q * (-22.0 / 9 + q * (17.0 / 9 - 4.0 / 9 * q))
               : kernel == BC_KERNEL_CUBIC  ? (2 * std::sqrt(q) <= 1 ? 1 - 1.5 * 4 * q + 0.75 * std::pow(2 * std::sqrt(q), 3)
                                                                     : 0.25 * std::pow(2 - 2 * std::sqrt(q), 3))
                                            : (std::exp(-sharpness * q) - std::exp(-sharpness)) / (1 - std::exp(-sharpness));
    (s * k > T ? lo : hi) = q;
  }
  return R * std::sqrt(0.5 * (lo + hi));
}

// The judge's depth on a lone node is the analytic sphere's, for every kernel: written from the
// profiles' formulas here, not through field_kernels.h.
TEST(IndependentJudge, LoneNodeIsTheAnalyticSphereForEveryKernel)
{
  for (int kernel = 0; kernel < 5; ++kernel) {
    for (int mode : {BC_MODE_SUM, BC_MODE_RATIO}) {
      Scene s = basic_scene(kernel, mode, 0.5, 33, 4, 40);
      s.nodes = {{{0.1, -0.05, 0.2}, 1.0, 1.0}};
      FirstHits h = judge_first_hits(s, s.field.threshold);
      double r = solo_surface_radius(kernel, 1.0, 1.0, 0.5);
      size_t checked = 0;
      for (int j = 0; j < 33; ++j)
        for (int i = 0; i < 33; ++i) {
          glm::dvec3 d = pixel_ray(s, i, j), o = s.camera.position, c = s.nodes[0].centre;
          double b = glm::dot(c - o, d), h2 = glm::dot(c - o, c - o) - b * b;
          size_t k = static_cast<size_t>(j) * 33 + i;
          bool expect = h2 < r * r;
          if (std::fabs(std::sqrt(h2) - r) < 1e-6) continue;  // tangent to 1e-6: either answer
          ASSERT_EQ(h.hit[k] != 0, expect) << kernel_name(kernel) << " " << mode_name(mode) << " pixel " << i << "," << j;
          if (expect) {
            EXPECT_NEAR(h.depth[k], b - std::sqrt(r * r - h2), 1e-8) << kernel_name(kernel) << " pixel " << i << "," << j;
            ++checked;
          }
        }
      EXPECT_GT(checked, 50u) << kernel_name(kernel);
    }
  }
}

// A camera inside the surface: the first crossing is the exit.
TEST(IndependentJudge, CameraInsideFindsTheExit)
{
  Scene s = basic_scene(BC_KERNEL_BLOB, BC_MODE_SUM, 0.5, 9, 0.2, 60);
  s.nodes = {{{0, 0, 0}, 1.0, 1.0}};
  FirstHits h = judge_first_hits(s, 0.5);
  double r = solo_surface_radius(BC_KERNEL_BLOB, 1, 1, 0.5);
  size_t centre = 4 * 9 + 4;
  ASSERT_TRUE(h.hit[centre]);
  EXPECT_NEAR(h.depth[centre], 0.2 + r, 1e-8);  // through the centre, out the far side
  EXPECT_EQ(h.hits, 81u);
}

// Two nodes whose fields cancel in sum mode: the judge must see no surface where F < T,
// and the layer behind a subtractive node.
TEST(IndependentJudge, SubtractiveNodeCutsAHole)
{
  Scene s = basic_scene(BC_KERNEL_POLY6, BC_MODE_SUM, 0.5, 21, 4, 30);
  s.nodes = {{{0, 0, 0}, 1.0, 1.0}, {{0, 0, 0.8}, 0.6, -2.0}};
  FirstHits h = judge_first_hits(s, 0.5);
  size_t centre = 10 * 21 + 10;
  ASSERT_TRUE(h.hit[centre]);
  // Along the axis the negative node's support begins at z = 1.4 and reaches z = 0.2, where
  // F = (1 - 0.04)^3 > T: the surface lies inside that support, deeper than the lone sphere's
  // (z = r), where F = (1 - z^2)^3 - 2 (1 - (0.8 - z)^2 / 0.36)^3 = T.
  double r = solo_surface_radius(BC_KERNEL_POLY6, 1, 1, 0.5);
  double t = h.depth[centre], z = 4 - t;
  EXPECT_GT(t, 4 - r + 1e-3);
  EXPECT_LT(t, 4 - 0.2);
  double f = std::pow(1 - z * z, 3) - 2 * std::pow(1 - (0.8 - z) * (0.8 - z) / 0.36, 3);
  EXPECT_NEAR(f, 0.5, 1e-6) << "at z = " << z;
}

// ---- more nodes on one ray than the cache holds -----------------------------------------

enum class Crowd { SubtractiveSum, HulllessRatio, DensePositive };

const char* crowd_name(Crowd c)
{
  return c == Crowd::SubtractiveSum ? "subtractive crowd (sum)" : c == Crowd::HulllessRatio ? "hull-less crowd (ratio)"
                                                                                            : "dense positive crowd";
}

Scene crowd_scene(Crowd crowd, int count, uint32_t seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Scene s = basic_scene(BC_KERNEL_BLOB, crowd == Crowd::HulllessRatio ? BC_MODE_RATIO : BC_MODE_SUM, 0.5, 32, 6, 28);
  s.source = std::string(crowd_name(crowd)) + " x" + std::to_string(count);
  switch (crowd) {
    case Crowd::SubtractiveSum:
      // A positive sphere at the origin; in front of it, between it and the camera and outside
      // its support, `count` near-coincident nodes of strength -1 (no hull: they only subtract).
      s.nodes.push_back({{0, 0, 0}, 1.0, 1.0});
      for (int k = 0; k < count; ++k) s.nodes.push_back({{0.3 + 0.01 * u(rng), 0.01 * u(rng), 2.5 + 0.01 * u(rng)}, 0.7, -1.0});
      break;
    case Crowd::HulllessRatio:
      // Ratio mode: crowd nodes of strength 0.3 < T never reach T alone (solo radius 0, no hull)
      // but dilute sum K^2 / sum K wherever their supports reach; the sphere in the middle.
      s.nodes.push_back({{0, 0, 0}, 1.0, 1.0});
      for (int k = 0; k < count; ++k) s.nodes.push_back({{0.6 * u(rng), 0.6 * u(rng), 1.2 + 0.6 * u(rng)}, 0.9, 0.3});
      break;
    case Crowd::DensePositive:
      // `count` nodes jittered inside a tenth of their radius: one blob every ray meets whole.
      for (int k = 0; k < count; ++k) s.nodes.push_back({{0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)}, 1.0, 2.0 / count});
      break;
  }
  return s;
}

TEST(RayCapacity, NoNodeIsDroppedWhenARayMeetsMoreThanTheCache)
{
  for (Crowd crowd : {Crowd::SubtractiveSum, Crowd::HulllessRatio, Crowd::DensePositive}) {
    for (int multiple : {1, 2, 10}) {
      Scene s = crowd_scene(crowd, kCapacity * multiple + (crowd == Crowd::DensePositive ? 0 : 6), 1234u + multiple);
      SCOPED_TRACE(s.source);
      ReferenceHits ref = independent_reference(s);
      ASSERT_GT(ref.exact.hits, 40u) << "the surface must show";
      for (int method : {BC_METHOD_NEWTON_INTERVAL, BC_METHOD_INTERVAL}) {
        Scene m = s;
        m.render.method = method;
        RenderedImage img = render_device(m);
        ErrorReport e = compare_to_reference(m, img, ref);
        std::printf("  %-28s x%-4zu %-16s judge hits %4zu, rendered hits %4zu: wrong %zu (hit/miss %zu, later %zu, off %zu), "
                    "unresolved %zu, ambiguous %zu\n",
                    crowd_name(crowd), s.nodes.size(), method_name(method), ref.exact.hits, size_t(img.stats.hits),
                    e.wrong, e.wrong_hit_miss, e.later_layer, e.off_surface, e.unresolved, e.ambiguous);
        EXPECT_EQ(e.wrong, 0u) << method_name(method) << ": hit/miss " << e.wrong_hit_miss << ", later layer "
                               << e.later_layer << ", off surface " << e.off_surface;
        EXPECT_EQ(e.unresolved, 0u) << method_name(method);
        EXPECT_LT(e.ambiguous, img.pixels.size() / 20) << method_name(method);
      }
    }
  }
}

// With the interval search a window ends after 32 nodes (ray_math.h, BC_RAY_WINDOW_OF) unless
// more are alive where it begins: a crowd of 40 or 56 nodes alive at one point must all be
// cached (no streaming below the capacity), and a ray through a chain of 120 weak nodes before a
// sphere crosses several windows to reach it.
TEST(RayWindow, WindowsShorterThanTheCacheDropNoNode)
{
  struct Case {
    std::string name;
    Scene scene;
  };
  std::vector<Case> cases;
  for (int count : {40, 56}) {
    Scene s = crowd_scene(Crowd::DensePositive, count, 99u + count);
    cases.push_back({s.source, s});
  }
  {
    // Blob nodes of radius 0.5 every 0.05 along the view axis (about 20 alive at a point), each
    // of strength 0.02 (their sum stays below T = 0.5), then a sphere of radius 1 behind them.
    Scene s = basic_scene(BC_KERNEL_BLOB, BC_MODE_SUM, 0.5, 32, 9, 20);
    s.source = "chain of 120 weak nodes before a sphere";
    for (int k = 0; k < 120; ++k) s.nodes.push_back({{0.002 * k, 0.001 * k, 7.0 - 0.05 * k}, 0.5, 0.02});
    s.nodes.push_back({{0, 0, -1.5}, 1.0, 1.0});
    cases.push_back({s.source, s});
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ReferenceHits ref = independent_reference(c.scene);
    ASSERT_GT(ref.exact.hits, 40u) << "the surface must show";
    RenderedImage img = render_device(c.scene);
    ErrorReport e = compare_to_reference(c.scene, img, ref);
    EXPECT_EQ(e.wrong, 0u) << "hit/miss " << e.wrong_hit_miss << ", later layer " << e.later_layer << ", off surface "
                           << e.off_surface;
    EXPECT_EQ(e.unresolved, 0u);
    EXPECT_EQ(img.stats.streamed, 0u) << "fewer nodes than the capacity are alive at any point";
    EXPECT_EQ(img.stats.hits, ref.exact.hits);
  }
}

}  // namespace
}  // namespace bc::test
