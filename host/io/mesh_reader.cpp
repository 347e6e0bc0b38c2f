#include "io/mesh_reader.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "io/ply_file.h"
#include "io/read_file.h"

namespace bc {
namespace {

std::string lower_extension(const std::string& path)
{
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// One OBJ face corner "v", "v/t", "v//n" or "v/t/n"; negative indices count from the end.
uint32_t corner_index(const std::string& token, size_t vertex_count, const std::string& source, int line)
{
  char* end = nullptr;
  long v = std::strtol(token.c_str(), &end, 10);
  if (end == token.c_str() || (*end && *end != '/')) fail(source, ":", line, ": malformed face corner '", token, "'");
  long index = v > 0 ? v - 1 : static_cast<long>(vertex_count) + v;
  if (v == 0 || index < 0 || index >= static_cast<long>(vertex_count))
    fail(source, ":", line, ": face refers to vertex ", v, " but only ", vertex_count, " vertices are defined so far");
  return static_cast<uint32_t>(index);
}

}  // namespace

TriangleMesh parse_obj(const std::string& text, const std::string& source)
{
  TriangleMesh mesh;
  mesh.source = source;
  std::istringstream in(text);
  std::string line_text;
  int line = 0;
  std::vector<uint32_t> polygon;
  while (std::getline(in, line_text)) {
    ++line;
    std::istringstream fields(line_text);
    std::string tag;
    if (!(fields >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      std::string xs[3];
      double c[3];
      for (int k = 0; k < 3; ++k) {
        if (!(fields >> xs[k])) fail(source, ":", line, ": vertex needs 3 coordinates");
        char* end = nullptr;
        c[k] = std::strtod(xs[k].c_str(), &end);
        if (*end) fail(source, ":", line, ": vertex coordinate '", xs[k], "' is not a number");
      }
      mesh.vertices.push_back({c[0], c[1], c[2]});
    } else if (tag == "f") {
      polygon.clear();
      std::string corner;
      while (fields >> corner) polygon.push_back(corner_index(corner, mesh.vertices.size(), source, line));
      if (polygon.size() < 3) fail(source, ":", line, ": face needs at least 3 vertices");
      for (size_t k = 1; k + 1 < polygon.size(); ++k) mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
    // Other records (vt, vn, o, g, s, usemtl, mtllib, l, p) carry nothing the fit needs.
  }
  return mesh;
}

TriangleMesh parse_ply_mesh(const std::string& data, const std::string& source)
{
  ply::Header h = ply::parse_header(data, source);
  int vi = h.find("vertex"), fi = h.find("face");
  if (vi < 0) fail(source, ": no 'vertex' element in the PLY header");
  if (fi < 0) fail(source, ": no 'face' element in the PLY header (a mesh target needs triangles)");
  const ply::Element& ve = h.elements[vi];
  const ply::Element& fe = h.elements[fi];
  int x = ve.find("x"), y = ve.find("y"), z = ve.find("z");
  if (x < 0 || y < 0 || z < 0) fail(source, ": line ", ve.header_line, ": element 'vertex' lacks x, y or z");
  for (int k : {x, y, z})
    if (ve.properties[k].is_list()) fail(source, ": line ", ve.header_line, ": vertex coordinates must not be lists");
  int fl = fe.find("vertex_indices");
  if (fl < 0) fl = fe.find("vertex_index");
  if (fl < 0 || !fe.properties[fl].is_list())
    fail(source, ": line ", fe.header_line, ": element 'face' has no 'vertex_indices' list");
  // Counts were checked against the body size by parse_header; cap them for the index type.
  if (ve.count > 0xffffffffull) fail(source, ": ", ve.count, " vertices exceed 2^32");

  TriangleMesh mesh;
  mesh.source = source;
  ply::BodyReader body(data, h, source);
  std::vector<double> row;
  std::vector<std::vector<double>> lists;
  for (size_t e = 0; e < h.elements.size(); ++e) {
    const ply::Element& el = h.elements[e];
    if (static_cast<int>(e) != vi && static_cast<int>(e) != fi) {
      body.skip_rows(el, el.count);
      continue;
    }
    row.assign(el.properties.size(), 0);
    for (uint64_t i = 0; i < el.count; ++i) {
      if (static_cast<int>(e) == vi) {
        body.read_row(el, row.data());
        mesh.vertices.push_back({row[x], row[y], row[z]});
        continue;
      }
      body.read_row(el, row.data(), &lists);
      const std::vector<double>& corners = lists[fl];
      if (corners.size() < 3) fail(source, ": ", body.row_where(), ": face ", i, " has fewer than 3 vertices");
      std::vector<uint32_t> polygon;
      for (double c : corners) {
        if (!(c >= 0 && c < static_cast<double>(ve.count)) || c != std::floor(c))
          fail(source, ": ", body.row_where(), ": face ", i, " refers to vertex ", c, " but there are ", ve.count);
        polygon.push_back(static_cast<uint32_t>(c));
      }
      for (size_t k = 1; k + 1 < polygon.size(); ++k) mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
  }
  return mesh;
}

TriangleMesh load_mesh(const std::string& path)
{
  std::string ext = lower_extension(path);
  if (ext == ".obj") return parse_obj(read_file(path, "mesh file"), path);
  if (ext == ".ply") return parse_ply_mesh(read_file(path, "mesh file"), path);
  fail(path, ": unsupported mesh format '", ext, "' (expected .obj or .ply)");
}

}  // namespace bc
