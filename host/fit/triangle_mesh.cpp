#include "fit/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/error.h"
#include "fit/union_find.h"

namespace bc::fit {
namespace {

// Union-find over the vertices of the triangles.
size_t surface_components(const TriangleMesh& mesh)
{
  UnionFind sets(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    for (int k = 1; k < 3; ++k) sets.unite(t[k], t[0]);
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const auto& t : mesh.triangles)
    for (uint32_t v : t) used[v] = 1;
  size_t count = 0;
  for (size_t v = 0; v < used.size(); ++v) count += used[v] && sets.root(static_cast<uint32_t>(v)) == v;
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
