#pragma once
// Meshes built in code for the fit tests: an icosphere and a capsule, exactly on their
// analytic surfaces at the vertices, and OBJ text for the command-line tests.
#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <string>

#include "fit/triangle_mesh.h"

namespace bc::fit::test {

inline TriangleMesh icosphere(glm::dvec3 centre, double radius, int subdivisions)
{
  TriangleMesh m;
  m.source = "icosphere";
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<glm::dvec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                               {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p = glm::normalize(p);
  std::vector<std::array<uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(glm::normalize(v[a] + v[b]));
      return mid[key] = static_cast<uint32_t>(v.size() - 1);
    };
    std::vector<std::array<uint32_t, 3>> next;
    for (auto& tri : f) {
      uint32_t a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f.swap(next);
  }
  for (auto& p : v) m.vertices.push_back(centre + radius * p);
  m.triangles = f;
  return m;
}

// The capsule around the segment (-half, 0, 0)..(half, 0, 0): rings of `around` vertices.
inline TriangleMesh capsule(double half_length, double radius, int around, int cap_rings, int body_rings)
{
  TriangleMesh m;
  m.source = "capsule";
  std::vector<std::pair<double, double>> rings;  // (x, ring radius)
  for (int i = 1; i <= cap_rings; ++i) {  // left cap, from the pole
    double a = M_PI / 2 * i / cap_rings;
    rings.push_back({-half_length - radius * std::cos(a), radius * std::sin(a)});
  }
  for (int i = 1; i < body_rings; ++i) rings.push_back({-half_length + 2 * half_length * i / body_rings, radius});
  for (int i = cap_rings; i >= 1; --i) {
    double a = M_PI / 2 * i / cap_rings;
    rings.push_back({half_length + radius * std::cos(a), radius * std::sin(a)});
  }
  m.vertices.push_back({-half_length - radius, 0, 0});
  for (auto [x, r] : rings)
    for (int j = 0; j < around; ++j) {
      double ph = 2 * M_PI * j / around;
      m.vertices.push_back({x, r * std::cos(ph), r * std::sin(ph)});
    }
  m.vertices.push_back({half_length + radius, 0, 0});
  auto at = [&](size_t ring, int j) { return static_cast<uint32_t>(1 + ring * around + (j % around)); };
  for (int j = 0; j < around; ++j) m.triangles.push_back({0, at(0, j + 1), at(0, j)});
  for (size_t r = 0; r + 1 < rings.size(); ++r)
    for (int j = 0; j < around; ++j) {
      m.triangles.push_back({at(r, j), at(r, j + 1), at(r + 1, j + 1)});
      m.triangles.push_back({at(r, j), at(r + 1, j + 1), at(r + 1, j)});
    }
  uint32_t last = static_cast<uint32_t>(m.vertices.size() - 1);
  for (int j = 0; j < around; ++j) m.triangles.push_back({last, at(rings.size() - 1, j), at(rings.size() - 1, j + 1)});
  return m;
}

inline double capsule_distance(glm::dvec3 p, double half_length, double radius)
{
  double x = std::clamp(p.x, -half_length, half_length);
  return glm::length(p - glm::dvec3(x, 0, 0)) - radius;
}

inline std::string obj_text(const TriangleMesh& m)
{
  std::ostringstream out;
  out.precision(17);
  for (const auto& v : m.vertices) out << "v " << v.x << " " << v.y << " " << v.z << "\n";
  for (const auto& t : m.triangles) out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  return out.str();
}

}  // namespace bc::fit::test
