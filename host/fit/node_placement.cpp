#include "fit/node_placement.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "core/error.h"
#include "fit/blob_field.h"
#include "fit/kernel_taylor.h"
#include "fit/parallel_for.h"
#include "fit/sphere_grid.h"
#include "render/frame_setup.h"

namespace bc::fit {

std::vector<MedialBall> medial_balls(const MeshBvh& bvh, const FitSamples& samples, size_t count, int threads)
{
  count = std::min(count, samples.surface.size());
  double L = samples.diagonal;
  double r_min = 2e-3 * L;
  std::vector<MedialBall> balls(count);
  std::vector<char> keep(count, 0);
  parallel_for(count, threads, [&](size_t i) {
    glm::dvec3 p = samples.surface[i].point, inward = -samples.surface[i].normal;
    double r = 0.5 * L;
    glm::dvec3 c = p + r * inward;
    for (int it = 0; it < 40; ++it) {
      MeshBvh::ClosestPoint q = bvh.closest_point(c);
      if (q.distance >= r * (1 - 1e-3)) break;  // the ball holds no surface: inscribed
      glm::dvec3 v = q.point - p;
      double along = 2 * glm::dot(inward, v);
      if (!(along > 1e-12 * L)) break;
      double r_next = glm::dot(v, v) / along;  // the ball through p along the normal that touches q
      if (!(r_next < r)) break;
      r = r_next;
      c = p + r * inward;
    }
    balls[i] = {c, bvh.closest_point(c).distance, static_cast<uint32_t>(i)};
    keep[i] = balls[i].radius >= r_min && bvh.winding_number(c) > 0.5;
  });
  std::vector<MedialBall> out;
  for (size_t i = 0; i < count; ++i)
    if (keep[i]) out.push_back(balls[i]);
  return out;
}

namespace {

// Greedy set cover of the surface samples by balls dilated by a tolerance (after Coverage
// Axis, Dou et al. 2022): which candidate covers which samples, and the lazy greedy itself.
class BallCover {
 public:
  BallCover(const std::vector<MedialBall>& candidates, const FitSamples& samples)
      : candidates_(candidates), covers_(candidates.size())
  {
    std::vector<glm::dvec3> points;
    for (const SurfaceSample& s : samples.surface) points.push_back(s.point);
    points_ = points.size();
    grid_ = SphereGrid(points, std::vector<double>(points.size(), 0.0), samples.diagonal / 48);
  }

  void set_tolerance(double tolerance)
  {
    for (size_t c = 0; c < candidates_.size(); ++c)
      grid_.within(candidates_[c].centre, candidates_[c].radius + tolerance, covers_[c]);
    coverable_.assign(points_, 0);
    for (const auto& list : covers_)
      for (uint32_t s : list) coverable_[s] = 1;
  }

  // Adds balls to `chosen` (flags per candidate, in `order`) until every coverable sample is
  // covered or `limit` balls are chosen; true when the cover is complete.
  bool extend(std::vector<char>& chosen, std::vector<size_t>& order, size_t limit) const
  {
    std::vector<char> covered(points_, 0);
    for (size_t c : order)
      for (uint32_t s : covers_[c]) covered[s] = 1;
    size_t missing = 0;
    for (size_t s = 0; s < points_; ++s) missing += coverable_[s] && !covered[s];
    auto gain = [&](size_t c) {
      size_t g = 0;
      for (uint32_t s : covers_[c]) g += !covered[s];
      return g;
    };
    using Entry = std::pair<size_t, size_t>;  // (gain, candidate); ties go to the lower index
    auto worse = [](const Entry& a, const Entry& b) { return a.first != b.first ? a.first < b.first : a.second > b.second; };
    std::priority_queue<Entry, std::vector<Entry>, decltype(worse)> queue(worse);
    for (size_t c = 0; c < candidates_.size(); ++c)
      if (!chosen[c]) queue.push({gain(c), c});
    while (missing > 0 && order.size() < limit && !queue.empty()) {
      Entry top = queue.top();
      queue.pop();
      size_t g = gain(top.second);
      if (g == 0) continue;
      if (g < top.first) {  // gains only shrink: re-queue with the current one
        queue.push({g, top.second});
        continue;
      }
      chosen[top.second] = 1;
      order.push_back(top.second);
      for (uint32_t s : covers_[top.second])
        if (!covered[s]) covered[s] = 1, --missing;
    }
    return missing == 0;
  }

 private:
  const std::vector<MedialBall>& candidates_;
  std::vector<std::vector<uint32_t>> covers_;
  std::vector<char> coverable_;
  size_t points_ = 0;
  SphereGrid grid_;
};

}  // namespace

std::vector<MedialBall> choose_covering_balls(const std::vector<MedialBall>& candidates, const FitSamples& samples,
                                              size_t count, const std::string& source)
{
  if (count == 0) fail(source, ": --nodes must be at least 1");
  if (count > candidates.size())
    fail(source, ": --nodes ", count, " exceeds the ", candidates.size(),
         " interior samples (inscribed balls) available; lower --nodes or raise --samples");
  const double L = samples.diagonal;
  BallCover cover(candidates, samples);

  // The finest tolerance whose complete cover takes at most `count` balls (bisection in
  // log space), so every part of the shape gets its balls before any part is refined.
  double coarse = 0.25 * L, fine = 1e-4 * L;
  std::vector<char> chosen;
  std::vector<size_t> order;
  auto attempt = [&](double tolerance) {
    cover.set_tolerance(tolerance);
    chosen.assign(candidates.size(), 0);
    order.clear();
    return cover.extend(chosen, order, count);
  };
  if (!attempt(fine)) {
    for (int it = 0; it < 12; ++it) {
      double mid = std::sqrt(coarse * fine);
      if (attempt(mid)) coarse = mid;
      else fine = mid;
    }
    attempt(coarse);
  }
  // Spend what is left refining: the greedy at a halved tolerance, keeping the balls chosen.
  double tolerance = coarse;
  while (order.size() < count && tolerance > 1e-5 * L) {
    tolerance *= 0.5;
    cover.set_tolerance(tolerance);
    cover.extend(chosen, order, count);
  }
  std::vector<MedialBall> out;
  for (size_t c : order) out.push_back(candidates[c]);
  // Still short (the surface is covered at every tolerance): farthest-point fill.
  if (out.size() < count) {
    std::vector<double> gap(candidates.size(), INFINITY);
    for (size_t c = 0; c < candidates.size(); ++c)
      for (const MedialBall& b : out) gap[c] = std::min(gap[c], glm::length(b.centre - candidates[c].centre));
    while (out.size() < count) {
      size_t best = 0;
      double best_gap = -1;
      for (size_t c = 0; c < candidates.size(); ++c)
        if (!chosen[c] && gap[c] > best_gap) best_gap = gap[c], best = c;
      chosen[best] = 1;
      out.push_back(candidates[best]);
      for (size_t c = 0; c < candidates.size(); ++c)
        gap[c] = std::min(gap[c], glm::length(candidates[best].centre - candidates[c].centre));
    }
  }
  return out;
}

double support_radius_for(const FieldSettings& field, double strength, double surface_distance)
{
  RenderParams p = kernel_params(field);
  double fraction = solo_radius_fraction(p, strength, field.threshold);
  if (!(fraction > 0)) fraction = 0.5;  // the node alone never reaches T: any radius will do
  return surface_distance / fraction;
}

std::vector<SceneNode> nodes_at_centres(const FieldSettings& field, const MeshBvh& bvh,
                                        const std::vector<glm::dvec3>& centres, double radius_scale,
                                        double min_distance)
{
  std::vector<SceneNode> nodes;
  for (const glm::dvec3& c : centres) {
    double d = std::max(bvh.closest_point(c).distance * radius_scale, min_distance);
    nodes.push_back({c, support_radius_for(field, 1.0, d), 1.0});
  }
  return nodes;
}

double balance_radii(const FieldSettings& field, std::vector<SceneNode>& nodes, const FitSamples& samples)
{
  // Median of F - T over the surface samples grows with the factor: bisect on its sign.
  auto median_excess = [&](double factor) {
    std::vector<SceneNode> scaled = nodes;
    for (SceneNode& n : scaled) n.radius *= factor;
    BlobField f(field, scaled);
    std::vector<double> e;
    e.reserve(samples.surface.size());
    for (const SurfaceSample& s : samples.surface) e.push_back(f.value(s.point) - field.threshold);
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  };
  double lo = 0.2, hi = 2.0;
  if (median_excess(lo) > 0) hi = lo;
  else if (median_excess(hi) < 0) lo = hi;
  for (int it = 0; it < 24 && hi - lo > 1e-4; ++it) {
    double mid = 0.5 * (lo + hi);
    if (median_excess(mid) > 0) hi = mid;
    else lo = mid;
  }
  double factor = 0.5 * (lo + hi);
  for (SceneNode& n : nodes) n.radius *= factor;
  return factor;
}

}  // namespace bc::fit
