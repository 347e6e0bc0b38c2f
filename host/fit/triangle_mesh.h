#pragma once
// A triangle mesh as a fitting target: loading (OBJ, PLY), the checks that refuse meshes
// the fitter cannot use, and the outward orientation the residuals rely on.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace bc::fit {

struct TriangleMesh {
  std::string source;  // file name, for messages
  std::vector<glm::dvec3> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
};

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

// By extension: .obj (Wavefront: v and f records, polygons fanned) or .ply (vertex x y z,
// face vertex_indices lists, polygons fanned; ASCII or binary, via io/ply_file.h).
TriangleMesh load_mesh(const std::string& path);
TriangleMesh parse_obj(const std::string& text, const std::string& source);
TriangleMesh parse_ply_mesh(const std::string& data, const std::string& source);

// Refuses an empty mesh, non-finite vertices, non-manifold or inconsistently oriented
// edges and meshes that enclose no volume; drops zero-area triangles and turns the
// triangles outward (positive enclosed volume). Boundary edges (holes) are allowed:
// inside/outside comes from generalized winding numbers.
MeshSummary prepare_mesh(TriangleMesh& mesh);

}  // namespace bc::fit
