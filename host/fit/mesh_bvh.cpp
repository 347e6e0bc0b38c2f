#include "fit/mesh_bvh.h"

#include <algorithm>
#include <cmath>

namespace bc::fit {
namespace {

constexpr uint32_t kLeafSize = 4;
constexpr double kFarFieldRatio = 3.0;  // dipole approximation beyond 3 node radii

double box_distance2(glm::dvec3 p, glm::dvec3 lo, glm::dvec3 hi)
{
  glm::dvec3 d = glm::max(glm::max(lo - p, p - hi), glm::dvec3(0));
  return glm::dot(d, d);
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
glm::dvec3 closest_on_triangle(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c)
{
  glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  glm::dvec3 bp = p - b;
  double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  glm::dvec3 cp = p - c;
  double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Signed solid angle of triangle abc seen from p (van Oosterom and Strackee 1983).
double solid_angle(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c)
{
  a -= p, b -= p, c -= p;
  double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
  double num = glm::dot(a, glm::cross(b, c));
  double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
  return 2 * std::atan2(num, den);
}

}  // namespace

MeshBvh::MeshBvh(const TriangleMesh& mesh) : mesh_(mesh)
{
  size_t n = mesh.triangles.size();
  order_.resize(n);
  std::vector<glm::dvec3> centres(n);
  for (size_t i = 0; i < n; ++i) {
    order_[i] = static_cast<uint32_t>(i);
    const auto& t = mesh.triangles[i];
    centres[i] = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0;
  }
  nodes_.reserve(2 * n / kLeafSize + 2);
  if (n) build(0, static_cast<uint32_t>(n), centres);
}

uint32_t MeshBvh::build(uint32_t first, uint32_t count, std::vector<glm::dvec3>& centres)
{
  uint32_t index = static_cast<uint32_t>(nodes_.size());
  nodes_.push_back({});
  Node node{};
  node.lo = glm::dvec3(INFINITY);
  node.hi = glm::dvec3(-INFINITY);
  glm::dvec3 clo(INFINITY), chi(-INFINITY);
  double area_sum = 0;
  glm::dvec3 weighted(0);
  for (uint32_t k = first; k < first + count; ++k) {
    const auto& t = mesh_.triangles[order_[k]];
    glm::dvec3 a = mesh_.vertices[t[0]], b = mesh_.vertices[t[1]], c = mesh_.vertices[t[2]];
    node.lo = glm::min(node.lo, glm::min(a, glm::min(b, c)));
    node.hi = glm::max(node.hi, glm::max(a, glm::max(b, c)));
    clo = glm::min(clo, centres[order_[k]]);
    chi = glm::max(chi, centres[order_[k]]);
    glm::dvec3 an = 0.5 * glm::cross(b - a, c - a);
    double area = glm::length(an);
    node.area_normal += an;
    area_sum += area;
    weighted += area * centres[order_[k]];
  }
  node.centroid = area_sum > 0 ? weighted / area_sum : 0.5 * (node.lo + node.hi);
  node.radius = 0;
  for (uint32_t k = first; k < first + count; ++k)
    for (uint32_t v : mesh_.triangles[order_[k]])
      node.radius = std::max(node.radius, glm::length(mesh_.vertices[v] - node.centroid));
  node.first = first;
  node.count = count;
  if (count > kLeafSize) {
    glm::dvec3 ext = chi - clo;
    int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    uint32_t mid = first + count / 2;
    std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                     [&](uint32_t a, uint32_t b) { return centres[a][axis] < centres[b][axis]; });
    node.count = 0;
    node.left = build(first, mid - first, centres);
    node.right = build(mid, first + count - mid, centres);
  }
  nodes_[index] = node;
  return index;
}

glm::dvec3 MeshBvh::face_normal(uint32_t triangle) const
{
  const auto& t = mesh_.triangles[triangle];
  glm::dvec3 a = mesh_.vertices[t[0]], b = mesh_.vertices[t[1]], c = mesh_.vertices[t[2]];
  return glm::normalize(glm::cross(b - a, c - a));
}

MeshBvh::ClosestPoint MeshBvh::closest_point(glm::dvec3 p) const
{
  ClosestPoint best;
  double best2 = INFINITY;
  if (nodes_.empty()) return best;
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top) {
    const Node& node = nodes_[stack[--top]];
    if (box_distance2(p, node.lo, node.hi) >= best2) continue;
    if (node.count) {
      for (uint32_t k = node.first; k < node.first + node.count; ++k) {
        const auto& t = mesh_.triangles[order_[k]];
        glm::dvec3 q = closest_on_triangle(p, mesh_.vertices[t[0]], mesh_.vertices[t[1]], mesh_.vertices[t[2]]);
        double d2 = glm::dot(q - p, q - p);
        if (d2 < best2) {
          best2 = d2;
          best.point = q;
          best.triangle = order_[k];
        }
      }
    } else {
      const Node& l = nodes_[node.left];
      const Node& r = nodes_[node.right];
      double dl = box_distance2(p, l.lo, l.hi), dr = box_distance2(p, r.lo, r.hi);
      // Push the farther child first so the nearer one is searched first.
      if (dl < dr) {
        stack[top++] = node.right;
        stack[top++] = node.left;
      } else {
        stack[top++] = node.left;
        stack[top++] = node.right;
      }
    }
  }
  best.distance = std::sqrt(best2);
  return best;
}

bool MeshBvh::intersect(glm::dvec3 o, glm::dvec3 d, RayHit& hit, double t_min, double t_max) const
{
  if (nodes_.empty()) return false;
  bool found = false;
  double best = t_max;
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top) {
    const Node& node = nodes_[stack[--top]];
    // Slab test, with axis-parallel rays handled without 0 * inf.
    double enter = t_min, leave = best;
    for (int a = 0; a < 3 && enter <= leave; ++a) {
      if (d[a] == 0) {
        if (o[a] < node.lo[a] || o[a] > node.hi[a]) leave = -1;
        continue;
      }
      double t0 = (node.lo[a] - o[a]) / d[a], t1 = (node.hi[a] - o[a]) / d[a];
      enter = std::max(enter, std::min(t0, t1));
      leave = std::min(leave, std::max(t0, t1));
    }
    if (!(enter <= leave)) continue;
    if (node.count) {
      for (uint32_t k = node.first; k < node.first + node.count; ++k) {
        const auto& t = mesh_.triangles[order_[k]];
        glm::dvec3 a = mesh_.vertices[t[0]], e1 = mesh_.vertices[t[1]] - a, e2 = mesh_.vertices[t[2]] - a;
        glm::dvec3 pv = glm::cross(d, e2);
        double det = glm::dot(e1, pv);
        if (std::fabs(det) < 1e-300) continue;
        double inv_det = 1 / det;
        glm::dvec3 tv = o - a;
        double u = glm::dot(tv, pv) * inv_det;
        if (u < 0 || u > 1) continue;
        glm::dvec3 qv = glm::cross(tv, e1);
        double v = glm::dot(d, qv) * inv_det;
        if (v < 0 || u + v > 1) continue;
        double t_hit = glm::dot(e2, qv) * inv_det;
        if (t_hit > t_min && t_hit < best) {
          best = t_hit;
          hit.t = t_hit;
          hit.triangle = order_[k];
          found = true;
        }
      }
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  return found;
}

double MeshBvh::winding_number(glm::dvec3 p) const
{
  if (nodes_.empty()) return 0;
  double omega = 0;
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top) {
    const Node& node = nodes_[stack[--top]];
    glm::dvec3 r = node.centroid - p;
    double dist = glm::length(r);
    if (dist > kFarFieldRatio * node.radius) {
      omega += glm::dot(node.area_normal, r) / (dist * dist * dist);
    } else if (node.count) {
      for (uint32_t k = node.first; k < node.first + node.count; ++k) {
        const auto& t = mesh_.triangles[order_[k]];
        omega += solid_angle(p, mesh_.vertices[t[0]], mesh_.vertices[t[1]], mesh_.vertices[t[2]]);
      }
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  return omega / (4 * M_PI);
}

}  // namespace bc::fit
