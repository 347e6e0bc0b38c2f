#include "fit/fit_metrics.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "fit/fit_samples.h"
#include "fit/parallel_for.h"
#include "fit/sphere_grid.h"
#include "fit/union_find.h"

namespace bc::fit {
namespace {

double percentile(std::vector<double> v, double fraction)
{
  if (v.empty()) return 0;
  size_t k = std::min(v.size() - 1, static_cast<size_t>(fraction * v.size()));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// Union-find over the grid points with g > 0, joined to their +x, +y, +z neighbours.
template <typename Position>
void label_components(const std::vector<double>& g, const int n[3], Position position, IsoSurfacePoints& out)
{
  UnionFind sets(g.size());
  const size_t stride[3] = {1, static_cast<size_t>(n[0]), static_cast<size_t>(n[0]) * n[1]};
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        size_t v = i * stride[0] + j * stride[1] + k * stride[2];
        if (!(g[v] > 0)) continue;
        const int coord[3] = {i, j, k};
        for (int a = 0; a < 3; ++a)
          if (coord[a] + 1 < n[a] && g[v + stride[a]] > 0) sets.unite(static_cast<uint32_t>(v + stride[a]), static_cast<uint32_t>(v));
      }
  std::vector<std::pair<size_t, size_t>> parts;  // (cells, first grid point), per root
  std::vector<int64_t> part_of(g.size(), -1);
  for (size_t v = 0; v < g.size(); ++v) {
    if (!(g[v] > 0)) continue;
    uint32_t r = sets.root(static_cast<uint32_t>(v));
    if (part_of[r] < 0) {
      part_of[r] = static_cast<int64_t>(parts.size());
      parts.push_back({0, v});
    }
    ++parts[static_cast<size_t>(part_of[r])].first;
  }
  std::stable_sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [cells, first] : parts) {
    out.component_cells.push_back(cells);
    out.component_at.push_back(position(first));
  }
}

}  // namespace

IsoSurfacePoints iso_surface_points(const BlobField& field, glm::dvec3 lo, glm::dvec3 hi, double h, int threads)
{
  IsoSurfacePoints out;
  glm::dvec3 ext = hi - lo;
  const int n[3] = {static_cast<int>(std::ceil(ext.x / h)) + 1, static_cast<int>(std::ceil(ext.y / h)) + 1,
                    static_cast<int>(std::ceil(ext.z / h)) + 1};
  const double T = field.threshold();
  auto at = [&](int i, int j, int k) { return lo + glm::dvec3(i, j, k) * h; };
  auto id = [&](int i, int j, int k) { return (static_cast<size_t>(k) * n[1] + j) * n[0] + i; };
  std::vector<double> g(static_cast<size_t>(n[0]) * n[1] * n[2]);
  parallel_for(static_cast<size_t>(n[2]), threads, [&](size_t k) {
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) g[id(i, j, static_cast<int>(k))] = field.value(at(i, j, static_cast<int>(k))) - T;
  });
  // Per z-slab lists, concatenated in order: deterministic for any thread count.
  std::vector<IsoSurfacePoints> slabs(static_cast<size_t>(n[2]));
  parallel_for(static_cast<size_t>(n[2]), threads, [&](size_t kk) {
    int k = static_cast<int>(kk);
    IsoSurfacePoints& slab = slabs[kk];
    const int step[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        for (int a = 0; a < 3; ++a) {
          int i2 = i + step[a][0], j2 = j + step[a][1], k2 = k + step[a][2];
          if (i2 >= n[0] || j2 >= n[1] || k2 >= n[2]) continue;
          double ga = g[id(i, j, k)], gb = g[id(i2, j2, k2)];
          if ((ga > 0) == (gb > 0)) continue;
          // Illinois regula falsi on the edge.
          glm::dvec3 pa = at(i, j, k), pb = at(i2, j2, k2);
          double ta = 0, tb = 1, fa = ga, fb = gb;
          int side = 0;
          double t = 0.5;
          for (int it = 0; it < 40; ++it) {
            t = (ta * fb - tb * fa) / (fb - fa);
            double ft = field.value(pa + t * (pb - pa)) - T;
            if ((ft > 0) == (fa > 0)) {
              ta = t, fa = ft;
              if (side == -1) fb *= 0.5;
              side = -1;
            } else {
              tb = t, fb = ft;
              if (side == 1) fa *= 0.5;
              side = 1;
            }
            if ((tb - ta) * h < 1e-9 * h || ft == 0) break;
          }
          glm::dvec3 p = pa + t * (pb - pa), grad;
          field.value_gradient(p, grad);
          double len = glm::length(grad);
          double w = len > 0 ? len / (std::fabs(grad.x) + std::fabs(grad.y) + std::fabs(grad.z)) : 1 / std::sqrt(3.0);
          slab.points.push_back(p);
          slab.weights.push_back(w);
        }
  });
  for (const IsoSurfacePoints& s : slabs) {
    out.points.insert(out.points.end(), s.points.begin(), s.points.end());
    out.weights.insert(out.weights.end(), s.weights.begin(), s.weights.end());
  }
  label_components(g, n, [&](size_t index) {
    size_t nx = static_cast<size_t>(n[0]), ny = static_cast<size_t>(n[1]);
    return at(static_cast<int>(index % nx), static_cast<int>(index / nx % ny), static_cast<int>(index / (nx * ny)));
  }, out);
  return out;
}

FitDistance::FitDistance(const BlobField& field, const IsoSurfacePoints& iso, double spacing, double diagonal)
    : field_(field), grid_(iso.points, std::vector<double>(iso.points.size(), 0.0), 2 * spacing), max_step_(0.02 * diagonal)
{
}

double FitDistance::operator()(glm::dvec3 p, glm::dvec3* projected, bool* newton) const
{
  double best = INFINITY;
  glm::dvec3 x = p;
  bool converged = field_.project_to_surface(x, max_step_);
  if (converged) best = glm::length(x - p);
  if (projected) *projected = converged ? x : p;
  if (newton) *newton = converged;
  uint32_t index;
  double d;
  if (grid_.nearest(p, index, d)) best = std::min(best, d);
  return best;
}

FitError measure_fit(const BlobField& field, const MeshBvh& target, glm::dvec3 lo, glm::dvec3 hi, const MetricOptions& o,
                     MeasuredSurface* surface)
{
  FitError err;
  double L = glm::length(hi - lo);
  glm::dvec3 ext = hi - lo;
  double h = std::max(std::max(ext.x, ext.y), ext.z) / o.grid_resolution;
  err.grid_resolution = o.grid_resolution;
  // The fitted surface lies inside the union of supports; clip that box to a generous
  // neighbourhood of the target only for the cell budget's sake.
  glm::dvec3 box_lo = glm::max(field.support_lo(), lo - 0.5 * ext), box_hi = glm::min(field.support_hi(), hi + 0.5 * ext);
  IsoSurfacePoints iso;
  if (glm::all(glm::lessThan(box_lo, box_hi))) {
    box_lo -= h, box_hi += h;
    glm::dvec3 box = box_hi - box_lo;
    while ((box.x / h + 2) * (box.y / h + 2) * (box.z / h + 2) > 3e7) h *= 1.2;
    iso = iso_surface_points(field, box_lo, box_hi, h, o.threads);
  }
  err.components = iso.component_cells.size();
  err.component_at = iso.component_at;
  err.component_cells = iso.component_cells;

  // fit -> target.
  std::vector<double> d_fit(iso.points.size());
  parallel_for(iso.points.size(), o.threads, [&](size_t i) { d_fit[i] = target.closest_point(iso.points[i]).distance / L; });
  double wsum = 0, w2 = 0, w1 = 0;
  for (size_t i = 0; i < d_fit.size(); ++i) {
    wsum += iso.weights[i];
    w2 += iso.weights[i] * d_fit[i] * d_fit[i];
    w1 += iso.weights[i] * d_fit[i];
    if (d_fit[i] > err.fit_to_target.max) err.fit_to_target.max = d_fit[i], err.fit_to_target.max_at = iso.points[i];
  }
  err.fit_to_target.samples = d_fit.size();
  err.fit_to_target.p99 = percentile(d_fit, 0.99);
  if (wsum > 0) {
    err.fit_to_target.rms = std::sqrt(w2 / wsum);
    err.fit_to_target.mean = w1 / wsum;
  }

  // target -> fit.
  std::mt19937_64 rng(o.seed);
  std::vector<SurfaceSample> ts = sample_surface(target.mesh(), o.target_samples, rng);
  FitDistance distance(field, iso, h, L);
  std::vector<double> d_target(ts.size());
  std::vector<char> none(ts.size(), 0);
  std::vector<double> angle(ts.size(), -1);
  parallel_for(ts.size(), o.threads, [&](size_t i) {
    glm::dvec3 x;
    bool newton = false;
    double best = distance(ts[i].point, &x, &newton);
    if (newton) {
      glm::dvec3 g;
      field.value_gradient(x, g);
      if (glm::length(g) > 0)
        angle[i] = std::acos(std::clamp(-glm::dot(glm::normalize(g), ts[i].normal), -1.0, 1.0)) * 180 / M_PI;
    }
    if (!std::isfinite(best)) {
      none[i] = 1;
      best = L;
    }
    d_target[i] = best / L;
  });
  double s2 = 0, s1 = 0;
  for (size_t i = 0; i < ts.size(); ++i) {
    s2 += d_target[i] * d_target[i];
    s1 += d_target[i];
    if (d_target[i] > err.target_to_fit.max) err.target_to_fit.max = d_target[i], err.target_to_fit.max_at = ts[i].point;
    err.unreached += none[i];
  }
  err.target_to_fit.samples = ts.size();
  err.target_to_fit.p99 = percentile(d_target, 0.99);
  double angle_sum = 0;
  size_t angles = 0;
  for (double a : angle)
    if (a >= 0) angle_sum += a, ++angles;
  err.normal_mean_degrees = angles ? angle_sum / angles : 0;
  if (!ts.empty()) {
    err.target_to_fit.rms = std::sqrt(s2 / ts.size());
    err.target_to_fit.mean = s1 / ts.size();
  }
  err.rms = std::sqrt(0.5 * (err.target_to_fit.rms * err.target_to_fit.rms + err.fit_to_target.rms * err.fit_to_target.rms));
  err.hausdorff = std::max(err.target_to_fit.max, err.fit_to_target.max);
  if (surface) {
    surface->iso = std::move(iso);
    surface->spacing = h;
  }
  return err;
}

}  // namespace bc::fit
