// Precision far from the camera (issue 13, item 4): a small cluster seen from 10 to 10^5 radii
// through a lens narrow enough that it fills the view. Against the independent judge, hit points
// must lie within max(1e-3 R, 2 ulp of t) of F = T, on the first layer, and Newton must be
// accepted about as often as near the camera (tolerances relative to t's float resolution).
#include <cmath>
#include <cstdio>

#include "judge/reference_compare.h"
#include "test_support.h"

namespace bc::test {
namespace {

// Three overlapping nodes of radius R around `centre`, seen from `distance` along a slanted axis.
Scene far_cluster(int kernel, int mode, double R, double distance, glm::dvec3 centre)
{
  Scene s = basic_scene(kernel, mode, 0.5, 48);
  s.source = "far-cluster";
  for (glm::dvec3 c : {glm::dvec3(-0.7, 0, 0), glm::dvec3(0.6, 0.2, 0), glm::dvec3(0, 0.8, -0.3)})
    s.nodes.push_back({centre + R * c, R, 1.0});
  glm::dvec3 axis = glm::normalize(glm::dvec3(0.3, 0.4, 1));
  s.camera.position = centre + distance * axis;
  s.camera.look_at = centre + R * glm::dvec3(0, 0.3, 0);
  s.camera.fov_y = 2 * std::atan(1.5 * R / distance) * 180 / M_PI;
  s.render.interval_budget = 4096;
  return s;
}

struct FarFigures {
  size_t hits = 0, newton = 0, wrong = 0, unresolved = 0, ambiguous = 0;
  double worst = 0;  // the largest hit-point distance from F = T, over the allowed one
};

FarFigures judge(const Scene& s, int method)
{
  Scene m = s;
  m.render.method = method;
  RenderedImage img = render_device(m);
  ReferenceHits ref = independent_reference(m);
  ErrorReport e = compare_to_reference(m, img, ref);
  FarFigures f;
  f.hits = img.stats.hits;
  for (const PixelResult& p : img.pixels) f.newton += p.status == BC_STATUS_NEWTON;
  f.wrong = e.wrong;
  f.unresolved = e.unresolved;
  f.ambiguous = e.ambiguous;
  f.worst = e.surface_excess_max;
  if (e.wrong)
    std::printf("    wrong: hit/miss %zu, later layer %zu, off surface %zu; first: %s, t %.9g, reference %.9g\n",
                e.wrong_hit_miss, e.later_layer, e.off_surface, e.first_wrong_kind.c_str(), e.first_wrong_t,
                e.first_wrong_reference_t);
  return f;
}

class FarCamera : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(FarCamera, ExactAndNewtonAcceptedAtEveryDistance)
{
  auto [kernel, mode] = GetParam();
  const glm::dvec3 origins[] = {glm::dvec3(0), glm::dvec3(3e6, -2e6, 1e6)};
  for (glm::dvec3 centre : origins)
    for (double R : {1.0, 1e-3}) {
      double near_newton_share = 0;
      for (double radii : {10.0, 1e3, 1e4, 1e5}) {
        SCOPED_TRACE(testing::Message() << "R " << R << ", camera " << radii << " R away, cluster at " << centre.x);
        Scene s = far_cluster(kernel, mode, R, radii * R, centre);
        FarFigures c = judge(s, BC_METHOD_NEWTON_INTERVAL);
        EXPECT_GT(c.hits, 48u * 48 / 10) << "the cluster must fill the view";
        EXPECT_EQ(c.unresolved, 0u);
        EXPECT_EQ(c.wrong, 0u) << "newton+interval against the independent judge";
        // At 10^5 R the float resolution is a quarter of a pixel here: silhouette pixels are undecided.
        EXPECT_LT(c.ambiguous, c.hits / 6) << "pixels the judge leaves to the float resolution";
        double share = c.hits ? double(c.newton) / double(c.hits) : 0;
        if (radii == 10) near_newton_share = share;
        else EXPECT_GE(share, 0.9 * near_newton_share) << "Newton accepted for " << c.newton << " of " << c.hits << " hits";
        std::printf("  %-7s %-5s R %-6g at %-7g R: hits %4zu, newton accepted %5.1f%%, wrong %zu, ambiguous %zu, worst/allowed %.3f\n",
                    kernel_name(kernel), mode_name(mode), R, radii, c.hits, 100 * share, c.wrong, c.ambiguous, c.worst);
      }
    }
}

INSTANTIATE_TEST_SUITE_P(AllKernels, FarCamera, all_kernels_and_modes(), kernel_mode_test_name);

}  // namespace
}  // namespace bc::test
