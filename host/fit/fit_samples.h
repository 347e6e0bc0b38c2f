#pragma once
// What the fit sees of the target: points on its surface with outward normals, and points
// inside and outside it with their distance to the surface.
#include <cstdint>
#include <random>
#include <vector>

#include <glm/glm.hpp>

#include "fit/mesh_bvh.h"
#include "fit/triangle_mesh.h"

namespace bc::fit {

struct SurfaceSample {
  glm::dvec3 point;
  glm::dvec3 normal;  // unit, outward
};

struct VolumeSample {
  glm::dvec3 point;
  int side;      // +1 inside the target, -1 outside
  double depth;  // distance to the target surface
  bool on_axis = false;  // an inscribed ball's centre: F should reach T a fraction of `depth` out
};

struct FitSamples {
  std::vector<SurfaceSample> surface;
  std::vector<VolumeSample> volume;
  glm::dvec3 lo{0}, hi{0};  // the target's bounding box
  double diagonal = 1;
  size_t interior_count() const;
};

struct SamplingOptions {
  int surface_samples = 6000;
  int volume_samples = 6000;        // half uniform in the padded box, half near the surface
  double min_depth = 0.003;         // volume samples closer to the surface than this are dropped (x diagonal)
  double near_surface_depth = 0.04; // near-surface samples lie up to this far off the surface (x diagonal)
  uint64_t seed = 1;
  int threads = 2;
};

// Area-uniform points on the mesh with normals interpolated from area-weighted vertex normals.
std::vector<SurfaceSample> sample_surface(const TriangleMesh& mesh, size_t count, std::mt19937_64& rng);

// Surface and volume samples; inside/outside from generalized winding numbers.
FitSamples sample_target(const MeshBvh& bvh, const MeshSummary& summary, const SamplingOptions& options);

}  // namespace bc::fit
