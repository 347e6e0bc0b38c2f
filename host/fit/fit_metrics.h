#pragma once
// How far the fitted iso-surface F = T lies from the target mesh, measured both ways by
// sampling both surfaces, as fractions of the target's bounding-box diagonal.
//   fit -> target: points on F = T where a grid edge changes sign (bracketed roots), over
//     the whole support box, so stray blobs and inner voids count; area-weighted.
//   target -> fit: area-uniform mesh points, each moved onto F = T by Newton steps along the
//     gradient, and also matched to the nearest grid-edge point; the shorter of the two
//     (both are points of the fitted surface, so each is an upper bound of the distance).
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "fit/blob_field.h"
#include "fit/mesh_bvh.h"

namespace bc::fit {

struct DistanceStats {
  double rms = 0, mean = 0, max = 0;  // x diagonal
  double p99 = 0;                     // 99th percentile (of the samples, unweighted)
  glm::dvec3 max_at{0};               // the sample point where the maximum occurs
  size_t samples = 0;
};

struct FitError {
  DistanceStats target_to_fit, fit_to_target;
  double rms = 0;        // sqrt of the mean of both directions' mean squares
  double hausdorff = 0;  // the larger maximum
  double normal_mean_degrees = 0;  // angle between the target's normal and -grad F, at the projected points
  size_t unreached = 0;  // target points with no fitted surface anywhere (then distance = diagonal)
  size_t components = 0; // connected parts of the fitted solid F > T (on the measurement grid)
  std::vector<glm::dvec3> component_at;  // a point inside each, largest first
  std::vector<size_t> component_cells;   // grid points inside each, largest first
  int grid_resolution = 0;
};

struct MetricOptions {
  int grid_resolution = 160;   // cells along the target's longest side
  size_t target_samples = 20000;
  uint64_t seed = 12345;
  int threads = 2;
};

// Points on F = T found on the sign-changing edges of a grid over the field's support box,
// with area weights 1 / (|n_x| + |n_y| + |n_z|) (the crossings per unit area along the axes).
// The same grid also gives the solid's connected components: grid points with F > T joined
// along the grid's axes (6-connected, so parts joined only by a neck thinner than a cell
// count apart).
struct IsoSurfacePoints {
  std::vector<glm::dvec3> points;
  std::vector<double> weights;
  std::vector<size_t> component_cells;   // grid points inside each component, largest first
  std::vector<glm::dvec3> component_at;  // a grid point inside each component
};
IsoSurfacePoints iso_surface_points(const BlobField& field, glm::dvec3 lo, glm::dvec3 hi, double spacing, int threads);

// The distance from a point to the fitted surface F = T: the shorter of a Newton projection
// along the gradient and the nearest iso-surface point (both end on F = T, so each is an
// upper bound); INFINITY when neither finds the surface.
class FitDistance {
 public:
  // iso: the points of iso_surface_points at grid spacing `spacing`; both must outlive this.
  FitDistance(const BlobField& field, const IsoSurfacePoints& iso, double spacing, double diagonal);
  // projected (optional): the Newton projection's end, or p when it did not converge.
  double operator()(glm::dvec3 p, glm::dvec3* projected = nullptr, bool* newton = nullptr) const;

 private:
  const BlobField& field_;
  SphereGrid grid_;
  double max_step_;
};

// The measurement's fitted surface, kept for a later look (the comparison image's error panel).
struct MeasuredSurface {
  IsoSurfacePoints iso;
  double spacing = 0;
};

FitError measure_fit(const BlobField& field, const MeshBvh& target, glm::dvec3 lo, glm::dvec3 hi,
                     const MetricOptions& options, MeasuredSurface* surface = nullptr);

}  // namespace bc::fit
