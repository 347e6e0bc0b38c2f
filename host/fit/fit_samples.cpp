#include "fit/fit_samples.h"

#include <algorithm>
#include <cmath>

#include "fit/parallel_for.h"

namespace bc::fit {

size_t FitSamples::interior_count() const
{
  return static_cast<size_t>(std::count_if(volume.begin(), volume.end(), [](const VolumeSample& v) { return v.side > 0; }));
}

std::vector<SurfaceSample> sample_surface(const TriangleMesh& mesh, size_t count, std::mt19937_64& rng)
{
  std::vector<glm::dvec3> vertex_normal(mesh.vertices.size(), glm::dvec3(0));
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    glm::dvec3 a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]], c = mesh.vertices[tri[2]];
    glm::dvec3 area_normal = 0.5 * glm::cross(b - a, c - a);
    for (uint32_t v : tri) vertex_normal[v] += area_normal;
    total += glm::length(area_normal);
    cumulative[t] = total;
  }
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<SurfaceSample> out;
  out.reserve(count);
  for (size_t s = 0; s < count; ++s) {
    double pick = unit(rng) * total;
    size_t t = std::min<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
                                cumulative.size() - 1);
    double u = unit(rng), v = unit(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const auto& tri = mesh.triangles[t];
    glm::dvec3 a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]], c = mesh.vertices[tri[2]];
    glm::dvec3 n = (1 - u - v) * vertex_normal[tri[0]] + u * vertex_normal[tri[1]] + v * vertex_normal[tri[2]];
    double len = glm::length(n);
    n = len > 0 ? n / len : glm::normalize(glm::cross(b - a, c - a));
    out.push_back({a + u * (b - a) + v * (c - a), n});
  }
  return out;
}

FitSamples sample_target(const MeshBvh& bvh, const MeshSummary& summary, const SamplingOptions& o)
{
  FitSamples fs;
  fs.lo = summary.lo;
  fs.hi = summary.hi;
  fs.diagonal = summary.diagonal();
  std::mt19937_64 rng(o.seed);
  fs.surface = sample_surface(bvh.mesh(), static_cast<size_t>(std::max(o.surface_samples, 0)), rng);

  // Candidate volume points: uniform in the box padded by 10%, and offsets along the normals.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  glm::dvec3 pad = 0.1 * (fs.hi - fs.lo);
  glm::dvec3 lo = fs.lo - pad, ext = fs.hi - fs.lo + 2.0 * pad;
  size_t volume = static_cast<size_t>(std::max(o.volume_samples, 0));
  std::vector<glm::dvec3> points;
  points.reserve(volume);
  for (size_t k = 0; k < volume / 2; ++k) points.push_back(lo + glm::dvec3(unit(rng), unit(rng), unit(rng)) * ext);
  std::vector<SurfaceSample> near = sample_surface(bvh.mesh(), volume - volume / 2, rng);
  double d_min = o.min_depth * fs.diagonal, d_max = o.near_surface_depth * fs.diagonal;
  for (const SurfaceSample& s : near) {
    double t = d_min + (d_max - d_min) * unit(rng);
    points.push_back(s.point + (unit(rng) < 0.5 ? -t : t) * s.normal);
  }

  std::vector<VolumeSample> classified(points.size());
  parallel_for(points.size(), o.threads, [&](size_t i) {
    double w = bvh.winding_number(points[i]);
    double d = bvh.closest_point(points[i]).distance;
    classified[i] = {points[i], w > 0.5 ? 1 : -1, d};
  });
  for (const VolumeSample& v : classified)
    if (v.depth >= d_min) fs.volume.push_back(v);
  return fs;
}

}  // namespace bc::fit
