#include "fit/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "core/error.h"
#include "io/ply_file.h"

namespace bc::fit {
namespace {

std::string lower_extension(const std::string& path)
{
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::string read_text(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open the mesh file (", std::filesystem::exists(path) ? "not readable" : "no such file", ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, ": read error");
  return text.str();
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
  if (ext == ".obj") return parse_obj(read_text(path), path);
  if (ext == ".ply") return parse_ply_mesh(read_text(path), path);
  fail(path, ": unsupported mesh format '", ext, "' (expected .obj or .ply)");
}

namespace {

// Union-find over the vertices of the triangles.
size_t surface_components(const TriangleMesh& mesh)
{
  std::vector<uint32_t> parent(mesh.vertices.size());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<uint32_t>(i);
  auto root = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& t : mesh.triangles)
    for (int k = 1; k < 3; ++k) parent[root(t[k])] = root(t[0]);
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const auto& t : mesh.triangles)
    for (uint32_t v : t) used[v] = 1;
  size_t count = 0;
  for (size_t v = 0; v < parent.size(); ++v) count += used[v] && root(static_cast<uint32_t>(v)) == v;
  return count;
}

}  // namespace

MeshSummary prepare_mesh(TriangleMesh& mesh)
{
  const std::string& f = mesh.source;
  MeshSummary s;
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const glm::dvec3& v = mesh.vertices[i];
    if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)))
      fail(f, ": vertex ", i + 1, " is not finite (", v.x, ", ", v.y, ", ", v.z, ")");
  }
  if (mesh.triangles.empty()) fail(f, ": the mesh is empty (no triangles)");

  // Zero-area triangles carry no surface and no normal.
  std::vector<std::array<uint32_t, 3>> kept;
  kept.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    glm::dvec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    double area2 = glm::length(glm::cross(b - a, c - a));
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || !(area2 > 0)) {
      ++s.degenerate_dropped;
      continue;
    }
    kept.push_back(t);
  }
  if (kept.empty()) fail(f, ": the mesh is empty (all ", mesh.triangles.size(), " triangles have zero area)");
  mesh.triangles.swap(kept);

  // Edge valence and direction: manifold means at most two triangles per edge, traversed
  // in opposite directions (consistent orientation).
  struct EdgeUse {
    uint32_t count = 0;
    uint32_t forward = 0;  // uses as (min, max)
    uint32_t first_triangle = 0;
  };
  std::unordered_map<uint64_t, EdgeUse> edges;
  edges.reserve(mesh.triangles.size() * 2);
  for (size_t ti = 0; ti < mesh.triangles.size(); ++ti) {
    const auto& t = mesh.triangles[ti];
    for (int k = 0; k < 3; ++k) {
      uint32_t a = t[k], b = t[(k + 1) % 3];
      uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      EdgeUse& e = edges[key];
      if (e.count == 0) e.first_triangle = static_cast<uint32_t>(ti);
      ++e.count;
      e.forward += a < b;
      if (e.count > 2)
        fail(f, ": non-manifold mesh: the edge between vertices ", a + 1, " and ", b + 1,
             " is shared by more than two triangles (triangles ", e.first_triangle + 1, ", ", ti + 1, ", ...)");
    }
  }
  for (const auto& [key, e] : edges) {
    if (e.count == 1) ++s.boundary_edges;
    else if (e.forward != 1)
      fail(f, ": inconsistently oriented mesh: the edge between vertices ", (key >> 32) + 1, " and ",
           (key & 0xffffffffu) + 1, " runs the same way in both of its triangles (", e.first_triangle + 1, " and another)");
  }

  s.lo = glm::dvec3(INFINITY);
  s.hi = glm::dvec3(-INFINITY);
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const auto& t : mesh.triangles) {
    glm::dvec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    s.area += 0.5 * glm::length(glm::cross(b - a, c - a));
    s.volume += glm::dot(a, glm::cross(b, c)) / 6;
    for (uint32_t v : t) used[v] = 1;
  }
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    if (used[i]) {
      s.lo = glm::min(s.lo, mesh.vertices[i]);
      s.hi = glm::max(s.hi, mesh.vertices[i]);
    }
  double d = s.diagonal();
  if (!(d > 0)) fail(f, ": the mesh has no extent");
  // Finite vertices can still overflow here (coordinates near 1e200; found by fuzzing).
  if (!std::isfinite(d) || !std::isfinite(s.area) || !std::isfinite(s.volume))
    fail(f, ": the mesh is too large for double precision (extent ", d, ", area ", s.area, ", volume ", s.volume, ")");
  // An open sheet encloses (almost) nothing: there is no inside to fill with nodes.
  if (std::fabs(s.volume) < 1e-6 * d * d * d)
    fail(f, ": the mesh encloses no volume (", s.volume, "); a fitting target must be a closed (or nearly closed) surface");
  if (s.volume < 0) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    s.volume = -s.volume;
    s.flipped = true;
  }
  s.vertices = mesh.vertices.size();
  s.triangles = mesh.triangles.size();
  s.components = surface_components(mesh);
  return s;
}

}  // namespace bc::fit
