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

namespace {
const double kNoiseContactCosine = std::cos(30 * M_PI / 180);
}  // namespace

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
      // A contact seen from the new centre close to p's own direction is a bump of the
      // surface next to p (tessellation noise), not the opposite side: stop shrinking
      // (Ma et al.'s separation-angle criterion).
      glm::dvec3 c_next = p + r_next * inward;
      if (glm::dot(glm::normalize(p - c_next), glm::normalize(q.point - c_next)) > kNoiseContactCosine) break;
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
  // on_tube: per candidate. Each candidate was grown from one surface sample, which takes
  // its ball's radius as the local thickness and its tube flag.
  BallCover(const std::vector<MedialBall>& candidates, const std::vector<char>& on_tube, const FitSamples& samples)
      : candidates_(candidates), covers_(candidates.size())
  {
    std::vector<glm::dvec3> points;
    for (const SurfaceSample& s : samples.surface) points.push_back(s.point);
    points_ = points.size();
    grid_ = SphereGrid(points, std::vector<double>(points.size(), 0.0), samples.diagonal / 48);
    points_at_ = points;
    sample_thickness_.assign(points_, 0);
    for (size_t c = 0; c < candidates.size(); ++c)
      if (on_tube[c] && candidates[c].surface_sample < points_) {
        sample_thickness_[candidates[c].surface_sample] = candidates[c].radius;
        thickest_tube_ = std::max(thickest_tube_, candidates[c].radius);
      }
  }

  // A ball covers a sample when the sample lies within the ball's radius plus the tolerance,
  // where the tolerance of a sample on a tube is at most `relative` x the tube's radius there:
  // that keeps a tube's balls close enough for their fields to join (a sheet's or a blob's
  // balls stay joined sideways). tubes_only: only the samples on tubes need covering.
  void set_tolerance(double tolerance, double relative, bool tubes_only = false)
  {
    double search = tubes_only ? relative * thickest_tube_ : tolerance;
    std::vector<uint32_t> near;
    for (size_t c = 0; c < candidates_.size(); ++c) {
      const MedialBall& b = candidates_[c];
      grid_.within(b.centre, b.radius + search, near);
      covers_[c].clear();
      for (uint32_t s : near) {
        double t = sample_thickness_[s];
        if (tubes_only && t == 0) continue;
        double allowed = t > 0 ? std::min(tolerance, relative * t) : tolerance;
        if (grid_distance(s, b) <= b.radius + allowed) covers_[c].push_back(s);
      }
    }
    coverable_.assign(points_, 0);
    for (const auto& list : covers_)
      for (uint32_t s : list) coverable_[s] = 1;
  }

  bool has_tubes() const { return thickest_tube_ > 0; }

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
  double grid_distance(uint32_t s, const MedialBall& b) const { return glm::length(points_at_[s] - b.centre); }

  const std::vector<MedialBall>& candidates_;
  std::vector<std::vector<uint32_t>> covers_;
  std::vector<glm::dvec3> points_at_;
  std::vector<double> sample_thickness_;  // on tubes: the local radius; elsewhere 0
  double thickest_tube_ = 0;
  std::vector<char> coverable_;
  size_t points_ = 0;
  SphereGrid grid_;
};

// The largest eigenvalue and its vector of a symmetric positive semi-definite matrix, by
// power iteration from a fixed start (deterministic).
double largest_eigen(const glm::dmat3& m, glm::dvec3& v)
{
  v = glm::normalize(glm::dvec3(1, 0.7, 0.4));
  double lambda = 0;
  for (int it = 0; it < 30; ++it) {
    glm::dvec3 w = m * v;
    lambda = glm::length(w);
    if (!(lambda > 0)) return 0;
    v = w / lambda;
  }
  return lambda;
}

}  // namespace

std::vector<MedialBall> spaced_balls(const std::vector<MedialBall>& balls, double spacing)
{
  std::vector<size_t> order(balls.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return balls[a].radius < balls[b].radius; });
  std::vector<MedialBall> kept;
  for (size_t i : order) {
    const MedialBall& b = balls[i];
    double reach2 = spacing * spacing * b.radius * b.radius;
    bool crowded = false;
    for (const MedialBall& k : kept)
      if (glm::dot(k.centre - b.centre, k.centre - b.centre) < reach2) {
        crowded = true;
        break;
      }
    if (!crowded) kept.push_back(b);
  }
  return kept;
}

std::vector<MedialBall> bridge_balls(const MeshBvh& bvh, const std::vector<MedialBall>& balls, double diagonal)
{
  std::vector<glm::dvec3> centres;
  double largest = 0;
  for (const MedialBall& b : balls) {
    centres.push_back(b.centre);
    largest = std::max(largest, b.radius);
  }
  SphereGrid grid(centres, std::vector<double>(centres.size(), 0.0), diagonal / 64);
  std::vector<MedialBall> bridges;
  std::vector<uint32_t> near, between;
  for (size_t a = 0; a < balls.size(); ++a) {
    grid.within(balls[a].centre, balls[a].radius + std::min(balls[a].radius, largest), near);
    for (uint32_t b : near) {
      if (b <= a) continue;
      double d = glm::length(centres[b] - centres[a]);
      double r_small = std::min(balls[a].radius, balls[b].radius);
      if (d >= balls[a].radius + balls[b].radius || d <= r_small) continue;
      glm::dvec3 mid = 0.5 * (centres[a] + centres[b]);
      grid.within(mid, 0.5 * d, between);
      bool open = true;
      for (uint32_t k : between)
        if (k != a && k != b && glm::length(centres[k] - mid) < 0.5 * d) open = false;
      if (open) bridges.push_back({mid, bvh.closest_point(mid).distance, balls[a].surface_sample});
    }
  }
  return bridges;
}

std::vector<char> balls_on_tubes(const std::vector<MedialBall>& candidates, double diagonal)
{
  std::vector<glm::dvec3> centres;
  for (const MedialBall& b : candidates) centres.push_back(b.centre);
  SphereGrid grid(centres, std::vector<double>(centres.size(), 0.0), diagonal / 64);
  std::vector<char> tube(candidates.size(), 0);
  std::vector<uint32_t> near;
  for (size_t c = 0; c < candidates.size(); ++c) {
    grid.within(candidates[c].centre, 2 * candidates[c].radius, near);
    if (near.size() < 5) continue;
    glm::dmat3 cov(0);
    for (uint32_t n : near) {
      glm::dvec3 d = centres[n] - candidates[c].centre;
      cov += glm::outerProduct(d, d);
    }
    glm::dvec3 axis;
    double first = largest_eigen(cov, axis);
    double second = largest_eigen(cov - first * glm::outerProduct(axis, axis), axis);
    tube[c] = second < 0.1 * first;
  }
  return tube;
}

BallChoice choose_covering_balls(const std::vector<MedialBall>& candidates, const FitSamples& samples, size_t count,
                                 const std::string& source, double relative_tolerance)
{
  if (count == 0) fail(source, ": --nodes must be at least 1");
  if (count > candidates.size())
    fail(source, ": --nodes ", count, " exceeds the ", candidates.size(),
         " inscribed balls (candidate centres, at most one per surface sample) available; lower --nodes or raise --samples");
  const double L = samples.diagonal;
  std::vector<char> on_tube = balls_on_tubes(candidates, L);
  BallCover cover(candidates, on_tube, samples);
  BallChoice out;
  std::vector<char> chosen;
  std::vector<size_t> order;
  auto attempt = [&](double tolerance, double relative, size_t limit) {
    cover.set_tolerance(tolerance, relative);
    chosen.assign(candidates.size(), 0);
    order.clear();
    return cover.extend(chosen, order, limit);
  };

  // How many balls the thin parts need: a complete cover of the tubes' samples at their
  // relative tolerance.
  if (cover.has_tubes()) {
    cover.set_tolerance(INFINITY, relative_tolerance, true);
    chosen.assign(candidates.size(), 0);
    order.clear();
    cover.extend(chosen, order, candidates.size());
    out.nodes_for_thin_parts = order.size();
  }
  for (size_t c = 0; c < candidates.size(); ++c)
    if (on_tube[c] && (out.thinnest_radius == 0 || candidates[c].radius < out.thinnest_radius))
      out.thinnest_radius = candidates[c].radius, out.thinnest_at = candidates[c].centre;

  double coarse = 0.25 * L, fine = 1e-4 * L;
  double relative = relative_tolerance;
  if (out.nodes_for_thin_parts > count) {
    // Too few nodes for the thin parts at this tolerance: the plain absolute tolerance, as
    // if no part were thin (the thin parts get balls, spaced too far apart to join).
    relative = INFINITY;
    if (!attempt(fine, relative, count)) {
      for (int it = 0; it < 12; ++it) {
        double mid = std::sqrt(coarse * fine);
        if (attempt(mid, relative, count)) coarse = mid;
        else fine = mid;
      }
      attempt(coarse, relative, count);
    }
  } else if (!attempt(fine, relative, count)) {
    // The finest absolute tolerance (capped on tubes by the relative one) whose complete
    // cover takes at most `count` balls (bisection in log space), so every part of the shape
    // gets its balls before any part is refined.
    for (int it = 0; it < 12; ++it) {
      double mid = std::sqrt(coarse * fine);
      if (attempt(mid, relative, count)) coarse = mid;
      else fine = mid;
    }
    attempt(coarse, relative, count);
  }
  // Spend what is left refining: the greedy at a halved tolerance, keeping the balls chosen.
  double tolerance = coarse;
  while (order.size() < count && tolerance > 1e-5 * L) {
    tolerance *= 0.5;
    relative *= 0.5;
    cover.set_tolerance(tolerance, relative);
    cover.extend(chosen, order, count);
  }
  for (size_t c : order) out.balls.push_back(candidates[c]);
  // Still short (the surface is covered at every tolerance): farthest-point fill.
  if (out.balls.size() < count) {
    std::vector<double> gap(candidates.size(), INFINITY);
    for (size_t c = 0; c < candidates.size(); ++c)
      for (const MedialBall& b : out.balls) gap[c] = std::min(gap[c], glm::length(b.centre - candidates[c].centre));
    while (out.balls.size() < count) {
      size_t best = 0;
      double best_gap = -1;
      for (size_t c = 0; c < candidates.size(); ++c)
        if (!chosen[c] && gap[c] > best_gap) best_gap = gap[c], best = c;
      chosen[best] = 1;
      out.balls.push_back(candidates[best]);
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

RadiusCalibration calibrate_radii(const FieldSettings& field, std::vector<SceneNode>& nodes, const FitSamples& samples,
                                  double min_radius, double max_radius, int max_sweeps)
{
  const RenderParams params = kernel_params(field);
  const double T = field.threshold;
  const double max_request = 0.3;  // |change of log R| a sample may ask for in one sweep
  RadiusCalibration out;
  std::vector<double> request(nodes.size()), weight(nodes.size());
  std::vector<uint32_t> reach;
  std::vector<double> share;
  for (int sweep = 1; sweep <= max_sweeps; ++sweep) {
    std::vector<glm::dvec3> centres;
    std::vector<double> radii;
    for (const SceneNode& n : nodes) centres.push_back(n.centre), radii.push_back(n.radius);
    SphereGrid grid(centres, radii);
    std::fill(request.begin(), request.end(), 0.0);
    std::fill(weight.begin(), weight.end(), 0.0);
    out.unreached = 0;
    for (const SurfaceSample& s : samples.surface) {
      grid.containing(s.point, reach);
      // F and dF/du_j (u = log R) of the nodes reaching the sample.
      double s1 = 0, s2 = 0;
      share.assign(reach.size(), 0);
      for (size_t m = 0; m < reach.size(); ++m) {
        const SceneNode& n = nodes[reach[m]];
        glm::dvec3 d = s.point - n.centre;
        double q = glm::dot(d, d) / (n.radius * n.radius);
        double k = n.strength * cpu64::kernel_value(&params, q);
        s1 += k, s2 += k * k;
        share[m] = -2 * n.strength * cpu64::kernel_slope(&params, q) * q;  // dK/du
      }
      double f = field.mode == BC_MODE_RATIO ? (s1 > 0 ? s2 / s1 : 0) : s1;
      double total = 0;
      for (size_t m = 0; m < reach.size(); ++m) {
        if (field.mode == BC_MODE_RATIO && s1 > 0) {
          const SceneNode& n = nodes[reach[m]];
          glm::dvec3 d = s.point - n.centre;
          double k = n.strength * cpu64::kernel_value(&params, glm::dot(d, d) / (n.radius * n.radius));
          share[m] *= (2 * k - f) / s1;
        }
        total += share[m];
      }
      if (total > 1e-6 * T) {
        double step = std::clamp(-(f - T) / total, -max_request, max_request);
        for (size_t m = 0; m < reach.size(); ++m) {
          double w = share[m] / total;
          request[reach[m]] += w * step;
          weight[reach[m]] += w;
        }
        continue;
      }
      // Outside every support (or where the field is flat): the node whose solo surface is
      // nearest grows until the sample lies well inside its support.
      ++out.unreached;
      size_t nearest = 0;
      double best = INFINITY;
      for (size_t i = 0; i < nodes.size(); ++i) {
        double gap = glm::length(s.point - nodes[i].centre) - nodes[i].radius;
        if (gap < best) best = gap, nearest = i;
      }
      double grow = std::log(glm::length(s.point - nodes[nearest].centre) / nodes[nearest].radius) + 0.1;
      request[nearest] += std::clamp(grow, 0.0, 2 * max_request);
      weight[nearest] += 1;
    }
    double largest = 0;
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (!(weight[i] > 0)) continue;
      double step = request[i] / weight[i];
      double r = std::clamp(nodes[i].radius * std::exp(step), min_radius, max_radius);
      largest = std::max(largest, std::fabs(std::log(r / nodes[i].radius)));
      nodes[i].radius = r;
    }
    out.sweeps = sweep;
    out.last_step = largest;
    if (largest < 1e-3) break;
  }
  return out;
}

}  // namespace bc::fit
