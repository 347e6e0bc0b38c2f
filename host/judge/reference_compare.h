#pragma once
// Judges a rendered frame against a reference's first hits (the independent judge, or the
// double render as a second check): wrong hit/miss, hits on a later layer than the first, hit
// points off the surface, and the geometric and normal error of the hits.
#include <string>
#include <vector>

#include "render/frame_setup.h"
#include "render/renderer.h"
#include "judge/independent_judge.h"

namespace bc {

// F and grad F in double at camera-relative points, over every node.
class FieldProbe {
 public:
  explicit FieldProbe(const FrameSetup& frame) : frame_(frame) {}
  double value(glm::dvec3 x) const;
  // F(x) - T, the gradient, and the radius of the node contributing most at x.
  void evaluate(glm::dvec3 x, double& g, glm::dvec3& grad, double& local_radius) const;

 private:
  FrameSetup frame_;
};

// The second check, different from the judge (judge/independent_judge.h): the render path's
// own algorithm (ray_math.h: tiles or not, node cache, windows, root finders) compiled in double
// with the interval method, at T and T(1 -+ slack). It measures float against double of one
// algorithm, so it cannot see what that algorithm gets wrong in both precisions.
// brute_force: every node for every ray; otherwise the tile lists (faster on big scenes).
ReferenceHits double_render_reference(const Scene& scene, double threshold_slack = 1e-4, bool brute_force = true);

struct ErrorReport {
  size_t wrong = 0;           // wrong_hit_miss + later_layer + off_surface
  size_t wrong_hit_miss = 0;
  size_t later_layer = 0;
  size_t off_surface = 0;
  size_t ambiguous = 0;       // skipped: ReferenceHits::ambiguous (the reference flips within the slack)
  size_t unresolved = 0;
  double geometric_p50 = 0, geometric_p99 = 0, geometric_max = 0;  // |F - T| / |grad F| per median radius
  double surface_excess_max = 0;  // the largest hit-point distance from F = T over the allowed one
  double normal_p50_deg = 0, normal_p99_deg = 0, normal_max_deg = 0;
  // The first wrong pixel (row-major), for messages: its index, the rendered and reference t
  // (0 for a miss), and the hit point's distance from F = T in local radii.
  long first_wrong = -1;
  double first_wrong_t = 0, first_wrong_reference_t = 0, first_wrong_distance = 0;
  std::string first_wrong_kind;
};

// The judge's picture (render --reference): its first hits at T, normals from F's gradient in
// double over every node, shaded as the device shades; status 2 on a hit, 3 where undecided.
RenderedImage render_judge_image(const Scene& scene, const FrameSetup& frame);

// surface_tolerance: hit points farther than this (relative to the local node radius) from
// F = T are off the surface; depth_tolerance (relative to the median radius) separates layers;
// each at least depth_resolution(t), where the float Z cannot say more.
ErrorReport compare_to_reference(const Scene& scene, const RenderedImage& image, const ReferenceHits& ref,
                                 double surface_tolerance = 1e-3, double depth_tolerance = 1e-3);

}  // namespace bc
