#pragma once
// Triangle mesh files: Wavefront OBJ and PLY, read into vertices and triangles (polygons
// fanned). What a mesh must be to serve as a fitting target is fit's business
// (fit/triangle_mesh.h); here only the file is checked. Errors name the file, the line or
// byte offset, and the cause.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace bc {

struct TriangleMesh {
  std::string source;  // file name, for messages
  std::vector<glm::dvec3> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
};

// By extension: .obj (Wavefront: v and f records, polygons fanned) or .ply (vertex x y z,
// face vertex_indices lists, polygons fanned; ASCII or binary, via io/ply_file.h).
TriangleMesh load_mesh(const std::string& path);
TriangleMesh parse_obj(const std::string& text, const std::string& source);
TriangleMesh parse_ply_mesh(const std::string& data, const std::string& source);

}  // namespace bc
