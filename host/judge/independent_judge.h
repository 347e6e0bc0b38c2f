#pragma once
// The independent judge of first hits. It shares nothing with the render path but the kernel
// profiles (cl_kernels/field_kernels.h): its own camera rays, every node of the scene for every
// ray (no tiles, hulls, caches or windows), double precision, and a certified root isolation:
// along each ray the supports' entry and exit points cut t > 0 into pieces on which the set of
// contributing nodes is fixed; each piece is bounded by interval arithmetic (q(t) is a parabola,
// every profile decreases in q) and split front to back until the bound excludes T or the piece
// is shorter than the resolution, where a sign change of F - T is checked by evaluation.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace bc {

struct JudgeSettings {
  double resolution = 1e-9;          // pieces this short (relative to the median radius) are not split
  size_t bound_budget = 2000000;     // interval bounds per ray before the ray is left undecided
  int threads = 2;
};

// The first sign change of F - T along each pixel's ray, t > 0.
struct FirstHits {
  std::vector<uint8_t> hit;           // row-major, the camera's width x height
  std::vector<double> depth;         // t of the first crossing (the ray's length: its direction is unit)
  std::vector<uint8_t> undecided;    // a piece at the resolution touched T without a sign change
                                     // (a tangent ray), or the ray ran out of its bound budget
  size_t hits = 0, undecided_count = 0;
};

// The scene as the judge sees it: sum or ratio mode (an sph scene must have its volumes
// resolved first), at `threshold` in place of the scene's own.
FirstHits judge_first_hits(const Scene& scene, double threshold, const JudgeSettings& settings = {});

// A pixel's verdict from the reference's answers at T(1 - slack), T, T(1 + slack): the
// "ambiguous pixel" rule, in this one place. A pixel is ambiguous when the hit/miss answer
// flips within the slack, when the first layer's depth jumps by more than depth_jump within it,
// when the reference left it undecided at T, or, for a scene far from its camera, when the
// answer flips as the camera moves sideways by position_shift (the float resolution of the
// farthest support's distance from the camera). Where such a shift only moves the depth,
// depth_spread says by how much a renderer's float depth may differ.
struct ReferenceHits {
  std::string name;                  // "independent judge" or "double render"
  FirstHits exact, lower, upper;
  double threshold_slack = 1e-4;
  double position_shift = 0;         // 0: not needed (below 1e-4 median radii)
  std::vector<double> shift_jump;    // per pixel, the largest depth change under the shifts (inf: hit/miss flips)
  bool ambiguous(size_t pixel, double depth_jump) const;
  double depth_spread(size_t pixel) const;  // twice the shifts' depth change; 0 without shifts
};

// The median of the nodes' radii, 0 for a scene without nodes.
double median_node_radius(const Scene& scene);

// 2 ulp of a float depth t: the finest difference a float Z can state.
double depth_resolution(float t);

// 2 ulp of the float distance from the camera to the farthest point of any support (0 without nodes).
double float_position_resolution(const Scene& scene);

// The rule's far-camera part: for a scene whose float resolution (float_position_resolution)
// exceeds 1e-4 median radii, the first hits at T with the camera shifted by it four ways.
void add_position_shifts(ReferenceHits& ref, const Scene& scene, const std::function<FirstHits(const Scene&)>& first_hits);

// The judge at the three thresholds, and the shifts where they apply.
ReferenceHits independent_reference(const Scene& scene, double threshold_slack = 1e-4,
                                    const JudgeSettings& settings = {});

}  // namespace bc
