#pragma once
// Closed target meshes built in code, with thin parts (legs, a thin tube, a thin bar, a
// tail), for developing and testing the fit without shared files. Each is the zero set of a
// signed distance (a union of boxes, capsules, spheres, a torus) meshed by marching
// tetrahedra, which gives a watertight, consistently oriented triangle mesh.
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "fit/triangle_mesh.h"

namespace bc::fit {

// Negative inside, positive outside; its zero set is the surface.
using SignedDistance = std::function<double(glm::dvec3)>;

// The surface {sdf = 0} of the region {sdf < 0} inside the box lo..hi (the sdf must be
// positive on the box's boundary), by marching tetrahedra (six per cube, Kuhn split) on a
// grid of side `cell`: closed, manifold, triangles facing outward. `name` becomes the
// mesh's source.
TriangleMesh mesh_of_signed_distance(const SignedDistance& sdf, glm::dvec3 lo, glm::dvec3 hi, double cell,
                                     const std::string& name);

struct ProceduralTarget {
  std::string name;
  std::string description;
  SignedDistance sdf;
  glm::dvec3 lo{0}, hi{0};  // the shape's bounding box
  double thinnest = 0;      // diameter of its thinnest part (world units)
  glm::dvec3 thinnest_at{0};  // a point inside that part
  int components = 1;       // connected solid parts
};

// table, chair, torus, dumbbell, quadruped.
std::vector<std::string> procedural_target_names();
// Fails naming the known names for an unknown one. `thinnest_fraction` > 0 rescales the
// thinnest part's diameter to that fraction of the bounding-box diagonal (0 keeps the
// shape's own, about 2%).
ProceduralTarget procedural_target(const std::string& name, double thinnest_fraction = 0);
// The mesh, with cells a quarter of the thinnest diameter (so it spans four cells).
TriangleMesh procedural_mesh(const ProceduralTarget& target);

// "procedural:NAME" (as the fit command takes it) -> NAME, or "" for a file path.
std::string procedural_name_of(const std::string& target);

}  // namespace bc::fit
