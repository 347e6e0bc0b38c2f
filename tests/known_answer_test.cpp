// Known answers: a single node's surface is the sphere where s*k(q) = T, in both modes.
// The profiles are written out again here, independently of field_kernels.h.
#include <cmath>
#include <functional>

#include "test_support.h"

namespace bc::test {
namespace {

double profile(int kernel, double q, double a)
{
  if (q >= 1) return 0;
  switch (kernel) {
    case BC_KERNEL_POLY6: return std::pow(1 - q, 3);
    case BC_KERNEL_BLOB: return std::pow(1 - q, 2);
    case BC_KERNEL_WYVILL: return 1 - 4.0 / 9 * q * q * q + 17.0 / 9 * q * q - 22.0 / 9 * q;
    case BC_KERNEL_CUBIC: {
      double s = 2 * std::sqrt(q);
      return s <= 1 ? 1 - 1.5 * s * s + 0.75 * s * s * s : 0.25 * std::pow(2 - s, 3);
    }
    default: return (std::exp(-a * q) - std::exp(-a)) / (1 - std::exp(-a));
  }
}

// The iso-radius where s*k(|x|^2/R^2) = T: closed forms where they exist, else bisection.
double iso_radius(int kernel, double R, double s, double T, double a)
{
  double y = T / s, q;
  if (kernel == BC_KERNEL_POLY6) q = 1 - std::cbrt(y);
  else if (kernel == BC_KERNEL_BLOB) q = 1 - std::sqrt(y);
  else if (kernel == BC_KERNEL_BLINN) q = -std::log(y * (1 - std::exp(-a)) + std::exp(-a)) / a;
  else {
    double lo = 0, hi = 1;
    for (int i = 0; i < 100; ++i) (profile(kernel, 0.5 * (lo + hi), a) > y ? lo : hi) = 0.5 * (lo + hi);
    q = 0.5 * (lo + hi);
  }
  return R * std::sqrt(q);
}

struct Case {
  int kernel, mode, method;
};

void PrintTo(const Case& c, std::ostream* os) { *os << kernel_name(c.kernel) << "/" << mode_name(c.mode) << "/" << method_name(c.method); }

class SingleNode : public ::testing::TestWithParam<Case> {};

TEST_P(SingleNode, SurfaceIsTheAnalyticSphere)
{
  const Case c = GetParam();
  const double R = 1.3, s = 1.0, T = 0.45, D = 4.0;
  Scene scene = basic_scene(c.kernel, c.mode, T, 65, D, 45);
  scene.render.method = c.method;
  scene.nodes = {{{0, 0, 0}, R, s}};
  RenderedImage img = render_device(scene);
  double r_iso = iso_radius(c.kernel, R, s, T, scene.field.sharpness);

  // Centre pixel: the ray runs along -z through the centre.
  const PixelResult& centre = img.pixels[32 * 65 + 32];
  ASSERT_TRUE(is_hit(centre)) << "status " << centre.status;
  EXPECT_NEAR(centre.normal_depth.w, D - r_iso, 2e-4 * R);
  EXPECT_NEAR(centre.normal_depth.z, 1.0, 1e-3);

  // Every pixel against ray-sphere intersection; a band around the silhouette is grazing.
  int hits = 0, misses = 0, wrong = 0, grazing = 0;
  double worst_depth = 0;
  glm::dvec3 c0(0, 0, -D);  // centre relative to the camera
  for (int j = 0; j < 65; ++j)
    for (int i = 0; i < 65; ++i) {
      glm::dvec3 d = pixel_ray(scene, i, j);
      double b = glm::dot(c0, d), perp = glm::length(c0 - b * d);
      bool expect_hit = perp < r_iso;
      const PixelResult& px = img.pixels[j * 65 + i];
      if (std::fabs(perp - r_iso) < 1e-3 * R) {
        ++grazing;
        continue;
      }
      (expect_hit ? hits : misses)++;
      if (is_hit(px) != expect_hit) ++wrong;
      if (expect_hit && is_hit(px)) {
        double t = b - std::sqrt(r_iso * r_iso - perp * perp);
        worst_depth = std::max(worst_depth, std::fabs(px.normal_depth.w - t));
      }
    }
  EXPECT_GT(hits, 200);
  EXPECT_GT(misses, 200);
  EXPECT_EQ(wrong, 0) << "silhouette pixels on the wrong side (" << grazing << " grazing pixels skipped)";
  EXPECT_LT(worst_depth, 5e-3 * R);
}

std::vector<Case> all_cases()
{
  std::vector<Case> v;
  for (int k = 0; k < 5; ++k)
    for (int m = 0; m < 2; ++m)
      for (int method : {BC_METHOD_NEWTON, BC_METHOD_NEWTON_INTERVAL, BC_METHOD_INTERVAL}) v.push_back({k, m, method});
  return v;
}

INSTANTIATE_TEST_SUITE_P(AllKernels, SingleNode, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           std::string m = info.param.method == BC_METHOD_NEWTON ? "newton"
                                           : info.param.method == BC_METHOD_INTERVAL ? "interval"
                                                                                     : "newton_interval";
                           return std::string(kernel_name(info.param.kernel)) + "_" + mode_name(info.param.mode) +
                                  "_" + m;
                         });

// Two equal nodes at +-d on x: the image is mirror-symmetric, and the centre ray meets the
// surface where 2 k((d^2 + z^2)/R^2) = T (poly6: closed form).
TEST(TwoNodeBlend, SymmetricAndAnalyticAtTheMidPlane)
{
  const double R = 1.0, d = 0.45, T = 0.5, D = 5.0;
  for (int mode : {BC_MODE_SUM, BC_MODE_RATIO}) {
    Scene scene = basic_scene(BC_KERNEL_POLY6, mode, T, 65, D, 40);
    scene.nodes = {{{-d, 0, 0}, R, 1.0}, {{d, 0, 0}, R, 1.0}};
    RenderedImage img = render_device(scene);
    int asymmetric = 0;
    double worst = 0;
    for (int j = 0; j < 65; ++j)
      for (int i = 0; i < 65; ++i) {
        const PixelResult &a = img.pixels[j * 65 + i], &b = img.pixels[j * 65 + (64 - i)];
        if (is_hit(a) != is_hit(b)) ++asymmetric;
        else if (is_hit(a)) worst = std::max(worst, double(std::fabs(a.normal_depth.w - b.normal_depth.w)));
      }
    EXPECT_LE(asymmetric, 2) << mode_name(mode);
    EXPECT_LT(worst, 1e-4) << mode_name(mode);
    // On the mid-plane both nodes contribute equally: sum: 2k = T; ratio: F = k = T.
    double k_target = mode == BC_MODE_SUM ? T / 2 : T;
    double q = 1 - std::cbrt(k_target);
    double z = std::sqrt(q * R * R - d * d);
    const PixelResult& centre = img.pixels[32 * 65 + 32];
    ASSERT_TRUE(is_hit(centre)) << mode_name(mode);
    EXPECT_NEAR(centre.normal_depth.w, D - z, 2e-4) << mode_name(mode);
  }
}

TEST(EmptyScene, RendersTheBackground)
{
  Scene scene = basic_scene(BC_KERNEL_POLY6, BC_MODE_SUM, 0.5, 17);
  RenderedImage img = render_device(scene);
  for (const PixelResult& p : img.pixels) {
    ASSERT_EQ(p.status, unsigned(BC_STATUS_MISS));
    ASSERT_EQ(p.rgba.w, 0.0f);
  }
  // The background is a vertical gradient from bottom to top colour.
  EXPECT_GT(img.pixels[0].rgba.z, img.pixels[16 * 17].rgba.z);
}

// Sum-mode hulls (cl_kernels/node_setup.h): each node's solo sphere at the level T / overlap,
// overlap = the positive nodes whose supports meet its own, itself included.
TEST(SumModeHulls, LevelIsTheThresholdOverTheOverlapCount)
{
  Scene s = basic_scene(BC_KERNEL_POLY6, BC_MODE_SUM, 0.5);
  s.nodes = {{{0, 0, 0}, 1.0, 1.0},      // meets the next: overlap 2
             {{1.5, 0, 0}, 1.0, 1.0},    // meets the first: 2 (the subtractive one does not count)
             {{10, 0, 0}, 1.0, 1.0},     // alone: 1
             {{1.5, 0.5, 0}, 1.0, -0.5}};  // subtractive: hull 0
  FrameSetup f = prepare_frame(s);
  const RenderParams& p = f.params;
  auto hull = [&](size_t i) { return f.nodes64[i].strength_hull.y / (1 + 1e-6); };
  EXPECT_NEAR(hull(0), solo_radius_fraction(p, 1.0, 0.5 / 2), 1e-12);
  EXPECT_NEAR(hull(1), solo_radius_fraction(p, 1.0, 0.5 / 2), 1e-12);
  EXPECT_NEAR(hull(2), solo_radius_fraction(p, 1.0, 0.5), 1e-12);
  EXPECT_EQ(hull(3), 0.0);
  EXPECT_LT(hull(0), 0.99) << "tighter than the support";
  for (size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(f.nodes[i].strength_hull.y, f.nodes64[i].strength_hull.y, 1e-6) << "float node " << i;

  FrameSetup support = prepare_frame(s, Binning::Host, NodeHulls::Support);
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(support.nodes64[i].strength_hull.y, 1.0, 1e-5) << i;

  // Ratio mode keeps the solo spheres (F <= the largest K there).
  s.field.mode = BC_MODE_RATIO;
  FrameSetup ratio = prepare_frame(s);
  EXPECT_NEAR(ratio.nodes64[0].strength_hull.y / (1 + 1e-6), solo_radius_fraction(ratio.params, 1.0, 0.5), 1e-12);
}

// Where F >= T, some node's term is at least T / overlap: a crowd of nodes just below what
// the old support hulls needed still renders every surface point (against the same scene
// with support hulls), and fewer rays need the interval search.
TEST(SumModeHulls, TighterHullsRenderTheSameSurfaceWithFewerFallbacks)
{
  Scene s = basic_scene(BC_KERNEL_POLY6, BC_MODE_SUM, 0.6, 97, 6.0);
  for (int i = 0; i < 5; ++i) s.nodes.push_back({{0.55 * (i - 2), 0.2 * (i % 2), 0}, 1.0, 0.45});
  ClRuntime& rt = runtime();
  DeviceRenderer renderer(rt);
  RenderedImage counted = renderer.render(prepare_frame(s));
  RenderedImage support = renderer.render(prepare_frame(s, Binning::Host, NodeHulls::Support));
  ASSERT_GT(counted.stats.hits, 300u);
  EXPECT_EQ(counted.stats.hits, support.stats.hits);
  EXPECT_EQ(counted.stats.unresolved, 0u);
  size_t differ = 0;
  for (size_t k = 0; k < counted.pixels.size(); ++k) {
    const PixelResult &a = counted.pixels[k], &b = support.pixels[k];
    if (is_hit(a) != is_hit(b) || (is_hit(a) && std::fabs(a.normal_depth.w - b.normal_depth.w) > 1e-4f * b.normal_depth.w)) ++differ;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_LT(counted.stats.fell_back, support.stats.fell_back);
}

}  // namespace
}  // namespace bc::test
