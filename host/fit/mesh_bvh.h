#pragma once
// A bounding-volume hierarchy over a triangle mesh: closest points (distance to the
// surface), ray hits (the target's CPU rendering) and fast generalized winding numbers
// (inside/outside that tolerates holes; Barill et al. 2018, first-order dipole far field).
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "fit/triangle_mesh.h"

namespace bc::fit {

class MeshBvh {
 public:
  explicit MeshBvh(const TriangleMesh& mesh);

  struct ClosestPoint {
    double distance = 0;
    glm::dvec3 point{0};
    uint32_t triangle = 0;
  };
  ClosestPoint closest_point(glm::dvec3 p) const;

  struct RayHit {
    double t = 0;
    uint32_t triangle = 0;
  };
  // The nearest hit with t in (t_min, t_max); false when there is none.
  bool intersect(glm::dvec3 origin, glm::dvec3 dir, RayHit& hit, double t_min = 0, double t_max = 1e300) const;

  // 1 inside a closed outward-oriented mesh, 0 outside, in between near holes.
  double winding_number(glm::dvec3 p) const;

  glm::dvec3 face_normal(uint32_t triangle) const;  // unit, outward
  const TriangleMesh& mesh() const { return mesh_; }

 private:
  struct Node {
    glm::dvec3 lo, hi;
    glm::dvec3 area_normal;  // sum of (area * unit normal) over the node's triangles
    glm::dvec3 centroid;     // area-weighted
    double radius;           // of the ball around centroid holding every triangle
    uint32_t first, count;   // leaf: triangles order_[first, first + count); inner: count = 0
    uint32_t left, right;
  };
  uint32_t build(uint32_t first, uint32_t count, std::vector<glm::dvec3>& centres);

  const TriangleMesh& mesh_;
  std::vector<Node> nodes_;
  std::vector<uint32_t> order_;
};

}  // namespace bc::fit
