#pragma once
// A triangle mesh as a fitting target: the checks that refuse meshes the fitter cannot use,
// and the outward orientation the residuals rely on. Reading OBJ and PLY files is io's
// (io/mesh_reader.h); its names are fit's too.
#include <cstddef>
#include <string>

#include <glm/glm.hpp>

#include "io/mesh_reader.h"

namespace bc::fit {

using bc::load_mesh;
using bc::parse_obj;
using bc::parse_ply_mesh;
using bc::TriangleMesh;

struct MeshSummary {
  size_t vertices = 0, triangles = 0;
  size_t boundary_edges = 0;     // edges of one triangle only: the mesh has holes
  size_t degenerate_dropped = 0; // zero-area triangles removed
  size_t components = 0;         // connected pieces of the surface (triangles sharing vertices)
  bool flipped = false;          // triangles were inward-facing and have been reversed
  double area = 0, volume = 0;
  glm::dvec3 lo{0}, hi{0};       // bounding box
  double diagonal() const { return glm::length(hi - lo); }
};

// Refuses an empty mesh, non-finite vertices, non-manifold or inconsistently oriented
// edges and meshes that enclose no volume; drops zero-area triangles and turns the
// triangles outward (positive enclosed volume). Boundary edges (holes) are allowed:
// inside/outside comes from generalized winding numbers.
MeshSummary prepare_mesh(TriangleMesh& mesh);

}  // namespace bc::fit
