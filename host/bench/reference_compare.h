#pragma once
// Judges a rendered frame against the double-precision, interval-certified host reference:
// wrong hit/miss, hits on a later layer than the first, hit points off the surface, and
// the geometric and normal error of the hits.
#include <vector>

#include "render/frame_setup.h"
#include "render/renderer.h"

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

// The reference: double precision, interval method, every node for every ray; plus the same
// at T(1 - d) and T(1 + d), which mark the pixels whose answer a relative change d of the
// threshold flips (tangent rays: numerically ambiguous, not counted as wrong).
struct CertifiedReference {
  ReferenceImage exact, lower, upper;
  double threshold_slack = 1e-4;
};
// brute_force: every node for every ray; otherwise the tile lists (faster on big scenes).
CertifiedReference certified_reference(const Scene& scene, double threshold_slack = 1e-4, bool brute_force = true);

struct ErrorReport {
  size_t wrong = 0;           // wrong_hit_miss + later_layer + off_surface
  size_t wrong_hit_miss = 0;
  size_t later_layer = 0;
  size_t off_surface = 0;
  size_t ambiguous = 0;       // skipped: the reference itself flips within the slack
  size_t unresolved = 0;
  double geometric_p50 = 0, geometric_p99 = 0, geometric_max = 0;  // |F - T| / |grad F| per median radius
  double normal_p50_deg = 0, normal_p99_deg = 0, normal_max_deg = 0;
};

// surface_tolerance: hit points farther than this (relative to the local node radius) from
// F = T are off the surface; depth_tolerance (relative to the median radius) separates layers.
ErrorReport compare_to_reference(const Scene& scene, const RenderedImage& image, const CertifiedReference& ref,
                                 double surface_tolerance = 1e-3, double depth_tolerance = 1e-3);

}  // namespace bc
