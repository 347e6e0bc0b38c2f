#include "fit/procedural_meshes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "core/error.h"

namespace bc::fit {
namespace {

double box_distance(glm::dvec3 p, glm::dvec3 centre, glm::dvec3 half)
{
  glm::dvec3 q = glm::abs(p - centre) - half;
  return glm::length(glm::max(q, glm::dvec3(0))) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
}

double capsule_distance(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, double radius)
{
  glm::dvec3 ab = b - a;
  double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab)) - radius;
}

// A disc across the x axis at x = centre_x: radius 0.22, half-thickness 0.08, edges rounded by 0.03.
double rounded_disc_distance(glm::dvec3 p, double centre_x)
{
  const double round = 0.03;
  glm::dvec2 q(std::sqrt(p.y * p.y + p.z * p.z) - (0.22 - round), std::fabs(p.x - centre_x) - (0.08 - round));
  return std::min(std::max(q.x, q.y), 0.0) + glm::length(glm::max(q, glm::dvec2(0))) - round;
}

// Four upright round legs of radius r at (+-x, +-z), from the floor (rounded) to height `top`.
double four_legs_distance(glm::dvec3 p, double x, double z, double top, double r)
{
  double f = HUGE_VAL;
  for (double sx : {-1.0, 1.0})
    for (double sz : {-1.0, 1.0}) f = std::min(f, capsule_distance(p, {sx * x, r, sz * z}, {sx * x, top, sz * z}, r));
  return f;
}

// A target's description, signed distance, bounding box and a point inside its thinnest part.
ProceduralTarget shape(std::string description, SignedDistance sdf, glm::dvec3 lo, glm::dvec3 hi, glm::dvec3 thinnest_at)
{
  ProceduralTarget t;
  t.description = std::move(description);
  t.sdf = std::move(sdf);
  t.lo = lo;
  t.hi = hi;
  t.thinnest_at = thinnest_at;
  return t;
}

// The shapes, each for a thin-part diameter d (world units; the shapes are about 1 across).
ProceduralTarget table(double d)
{
  double r = d / 2;
  return shape("a table: a 1.2 x 0.08 x 0.8 top on four thin round legs",
               [r](glm::dvec3 p) {
                 return std::min(box_distance(p, {0, 0.73, 0}, {0.6, 0.04, 0.4}), four_legs_distance(p, 0.55, 0.35, 0.73, r));
               },
               {-0.6, 0, -0.4}, {0.6, 0.77, 0.4}, {0.55, 0.35, 0.35});
}

ProceduralTarget chair(double d)
{
  double r = d / 2;
  return shape("a chair: a seat on four thin legs, two uprights and a thin back slat",
               [r](glm::dvec3 p) {
                 double f = std::min(box_distance(p, {0, 0.45, 0}, {0.22, 0.02, 0.22}), four_legs_distance(p, 0.2, 0.2, 0.45, r));
                 for (double sx : {-1.0, 1.0}) f = std::min(f, capsule_distance(p, {sx * 0.2, 0.45, -0.2}, {sx * 0.2, 0.95 - r, -0.2}, r));
                 return std::min(f, box_distance(p, {0, 0.85, -0.2}, {0.21, 0.08, r}));
               },
               {-0.22, 0, -0.22}, {0.22, 0.95, 0.22}, {0.2, 0.2, 0.2});
}

ProceduralTarget torus(double d)
{
  double r = d / 2;
  return shape("a torus: ring radius 0.5 with a thin tube",
               [r](glm::dvec3 p) {
                 double ring = std::sqrt(p.x * p.x + p.z * p.z) - 0.5;
                 return std::sqrt(ring * ring + p.y * p.y) - r;
               },
               {-0.5 - r, -r, -0.5 - r}, {0.5 + r, r, 0.5 + r}, {0.5, 0, 0});
}

ProceduralTarget dumbbell(double d)
{
  double r = d / 2;
  return shape("a dumbbell: two rounded discs (radius 0.22, 0.16 thick) joined by a thin bar",
               [r](glm::dvec3 p) {
                 double f = std::min(rounded_disc_distance(p, -0.45), rounded_disc_distance(p, 0.45));
                 return std::min(f, capsule_distance(p, {-0.45, 0, 0}, {0.45, 0, 0}, r));
               },
               {-0.53, -0.22, -0.22}, {0.53, 0.22, 0.22}, {0, 0, 0});
}

ProceduralTarget quadruped(double d)
{
  double r = d / 2;
  return shape("a stick quadruped of capsules: body, four legs, neck, head, two thin ears and a thin tail",
               [r](glm::dvec3 p) {
                 double f = capsule_distance(p, {-0.35, 0.55, 0}, {0.35, 0.55, 0}, 0.12);
                 for (double sx : {-1.0, 1.0})
                   for (double sz : {-1.0, 1.0})
                     f = std::min(f, capsule_distance(p, {sx * 0.28, 0.55, sz * 0.07}, {sx * 0.28, 0.022, sz * 0.07}, 0.022));
                 f = std::min(f, capsule_distance(p, {0.35, 0.55, 0}, {0.5, 0.78, 0}, 0.05));
                 f = std::min(f, capsule_distance(p, {0.5, 0.8, 0}, {0.63, 0.78, 0}, 0.07));
                 for (double sz : {-1.0, 1.0}) f = std::min(f, capsule_distance(p, {0.52, 0.84, sz * 0.03}, {0.5, 0.95 - r, sz * 0.06}, r));
                 return std::min(f, capsule_distance(p, {-0.4, 0.6, 0}, {-0.7 + r, 0.75, 0}, r));
               },
               {-0.7, 0, -0.12}, {0.7, 0.95, 0.12}, {-0.55, 0.675, 0});
}

using Builder = ProceduralTarget (*)(double);
const std::vector<std::pair<std::string, Builder>>& builders()
{
  static const std::vector<std::pair<std::string, Builder>> list = {
      {"table", table}, {"chair", chair}, {"torus", torus}, {"dumbbell", dumbbell}, {"quadruped", quadruped}};
  return list;
}

}  // namespace

TriangleMesh mesh_of_signed_distance(const SignedDistance& sdf, glm::dvec3 lo, glm::dvec3 hi, double cell,
                                     const std::string& name)
{
  if (!(cell > 0)) fail(name, ": mesh cell ", cell, " must be positive");
  // Two cells of margin, and an origin off the shapes' round coordinates so that no grid
  // point lies exactly on a flat face.
  glm::dvec3 origin = lo - (2 + 0.37) * cell;
  glm::ivec3 n = glm::ivec3(glm::ceil((hi - origin) / cell)) + 3;
  if (static_cast<double>(n.x) * n.y * n.z > 6e7) fail(name, ": mesh grid of ", n.x, " x ", n.y, " x ", n.z, " is too fine");
  auto id = [&](int i, int j, int k) { return (static_cast<size_t>(k) * n.y + j) * n.x + i; };
  std::vector<double> value(static_cast<size_t>(n.x) * n.y * n.z);
  const double nudge = 1e-7 * cell;  // no value exactly 0: every crossing lies strictly inside its edge
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        double v = sdf(origin + glm::dvec3(i, j, k) * cell);
        if (std::fabs(v) < nudge) v = v < 0 ? -nudge : nudge;
        if (i == 0 || j == 0 || k == 0 || i == n.x - 1 || j == n.y - 1 || k == n.z - 1) v = std::max(v, nudge);
        value[id(i, j, k)] = v;
      }

  TriangleMesh mesh;
  mesh.source = name;
  std::unordered_map<uint64_t, uint32_t> edge_vertex;
  auto position = [&](size_t g) {
    int i = static_cast<int>(g % n.x), j = static_cast<int>((g / n.x) % n.y), k = static_cast<int>(g / (static_cast<size_t>(n.x) * n.y));
    return origin + glm::dvec3(i, j, k) * cell;
  };
  auto crossing = [&](size_t a, size_t b) {  // the vertex where the edge a-b crosses 0, shared by its cells
    uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    double t = value[a] / (value[a] - value[b]);
    mesh.vertices.push_back(position(a) + t * (position(b) - position(a)));
    return edge_vertex[key] = static_cast<uint32_t>(mesh.vertices.size() - 1);
  };
  // The triangle (a, b, c) facing away from the inside grid point `inside`.
  auto emit = [&](uint32_t a, uint32_t b, uint32_t c, size_t inside) {
    glm::dvec3 pa = mesh.vertices[a];
    glm::dvec3 normal = glm::cross(mesh.vertices[b] - pa, mesh.vertices[c] - pa);
    if (glm::dot(normal, position(inside) - pa) > 0) std::swap(b, c);
    mesh.triangles.push_back({a, b, c});
  };
  // Kuhn split: six tetrahedra around the diagonal from corner 0 to corner 7 (bit 0 = x,
  // bit 1 = y, bit 2 = z); neighbouring cubes split their shared faces the same way.
  static const int kTets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};
  for (int k = 0; k + 1 < n.z; ++k)
    for (int j = 0; j + 1 < n.y; ++j)
      for (int i = 0; i + 1 < n.x; ++i) {
        size_t corner[8];
        bool any_in = false, any_out = false;
        for (int c = 0; c < 8; ++c) {
          corner[c] = id(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          (value[corner[c]] < 0 ? any_in : any_out) = true;
        }
        if (!any_in || !any_out) continue;
        for (const auto& tet : kTets) {
          size_t in[4], out[4];
          int ni = 0, no = 0;
          for (int c : tet) (value[corner[c]] < 0 ? in[ni++] : out[no++]) = corner[c];
          if (ni == 0 || no == 0) continue;
          if (ni == 1) emit(crossing(in[0], out[0]), crossing(in[0], out[1]), crossing(in[0], out[2]), in[0]);
          else if (ni == 3) emit(crossing(in[0], out[0]), crossing(in[1], out[0]), crossing(in[2], out[0]), in[0]);
          else {  // a quad: a0b0, a0b1, a1b1, a1b0 in cyclic order
            uint32_t q0 = crossing(in[0], out[0]), q1 = crossing(in[0], out[1]), q2 = crossing(in[1], out[1]),
                     q3 = crossing(in[1], out[0]);
            emit(q0, q1, q2, in[0]);
            emit(q0, q2, q3, in[0]);
          }
        }
      }
  if (mesh.triangles.empty()) fail(name, ": the signed distance has no surface inside the box");
  return mesh;
}

std::vector<std::string> procedural_target_names()
{
  std::vector<std::string> names;
  for (const auto& [name, build] : builders()) names.push_back(name);
  return names;
}

ProceduralTarget procedural_target(const std::string& name, double thinnest_fraction)
{
  for (const auto& [known, build] : builders()) {
    if (known != name) continue;
    // The thin parts barely change the box: size d from the box at the nominal 2%.
    double d = 0.02 * glm::length(build(0.03).hi - build(0.03).lo);
    if (thinnest_fraction > 0) d *= thinnest_fraction / 0.02;
    ProceduralTarget t = build(d);
    t.name = name;
    t.thinnest = d;
    return t;
  }
  std::string list;
  for (const std::string& n : procedural_target_names()) list += (list.empty() ? "" : ", ") + n;
  fail("procedural:", name, ": unknown procedural target (known: ", list, ")");
}

TriangleMesh procedural_mesh(const ProceduralTarget& t)
{
  return mesh_of_signed_distance(t.sdf, t.lo, t.hi, t.thinnest / 4, "procedural:" + t.name);
}

std::string procedural_name_of(const std::string& target)
{
  const std::string prefix = "procedural:";
  return target.compare(0, prefix.size(), prefix) == 0 ? target.substr(prefix.size()) : "";
}

}  // namespace bc::fit
