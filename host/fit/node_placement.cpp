#include "fit/node_placement.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <unordered_map>

#include "core/error.h"
#include "fit/blob_field.h"
#include "fit/kernel_taylor.h"
#include "fit/parallel_for.h"
#include "fit/sphere_grid.h"
#include "fit/union_find.h"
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

namespace {

// The balls' centres, in a grid for neighbour queries (cells of `cell`; 0: the largest
// radius), and the largest radius.
struct BallCentres {
  std::vector<glm::dvec3> centres;
  double largest = 0;
  SphereGrid grid;
  BallCentres(const std::vector<MedialBall>& balls, double cell)
  {
    for (const MedialBall& b : balls) {
      centres.push_back(b.centre);
      largest = std::max(largest, b.radius);
    }
    grid = SphereGrid(centres, std::vector<double>(centres.size(), 0.0), cell > 0 ? cell : std::max(largest, 1e-9));
  }
};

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

std::vector<AxisLink> axis_links(const std::vector<MedialBall>& balls, double diagonal)
{
  BallCentres ball_centres(balls, diagonal / 64);
  const std::vector<glm::dvec3>& centres = ball_centres.centres;
  const double largest = ball_centres.largest;
  const SphereGrid& grid = ball_centres.grid;
  std::vector<AxisLink> links;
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
      if (open) links.push_back({static_cast<uint32_t>(a), b});
    }
  }
  return links;
}

std::vector<AxisLink> axis_tree(const MeshBvh& bvh, const std::vector<MedialBall>& balls, double diagonal)
{
  BallCentres ball_centres(balls, diagonal / 64);
  const std::vector<glm::dvec3>& centres = ball_centres.centres;
  const double largest = ball_centres.largest;
  const SphereGrid& grid = ball_centres.grid;
  struct Edge {
    double length;
    uint32_t a, b;
  };
  std::vector<Edge> edges;
  std::vector<uint32_t> near;
  for (size_t a = 0; a < balls.size(); ++a) {
    grid.within(balls[a].centre, 2 * (balls[a].radius + largest), near);
    for (uint32_t b : near) {
      double d = glm::length(centres[b] - centres[a]);
      if (b > a && d < 2 * (balls[a].radius + balls[b].radius)) edges.push_back({d, static_cast<uint32_t>(a), b});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.length < y.length; });
  // Kruskal: the shortest links that join the balls into as many trees as the axis has parts.
  UnionFind sets(balls.size());
  std::vector<AxisLink> tree;
  // A link between balls that do not overlap (the shrunk balls of a faceted leg leave gaps)
  // is taken only when the segment stays inside the target, a quarter of the smaller radius
  // from the surface.
  auto inside = [&](const Edge& e) {
    const MedialBall &ba = balls[e.a], &bb = balls[e.b];
    if (e.length < ba.radius + bb.radius) return true;
    double clearance = 0.25 * std::min(ba.radius, bb.radius);
    int n = static_cast<int>(std::ceil(e.length / clearance));
    for (int k = 1; k < n; ++k) {
      glm::dvec3 x = ba.centre + (bb.centre - ba.centre) * (static_cast<double>(k) / n);
      if (bvh.closest_point(x).distance < clearance || bvh.winding_number(x) < 0.5) return false;
    }
    return true;
  };
  for (const Edge& e : edges)
    if (sets.root(e.a) != sets.root(e.b) && inside(e)) {
      sets.unite(e.a, e.b);
      tree.push_back({e.a, e.b});
    }
  return tree;
}

std::vector<MedialBall> bridge_balls(const MeshBvh& bvh, const std::vector<MedialBall>& balls,
                                     const std::vector<AxisLink>& links)
{
  std::vector<MedialBall> bridges;
  for (const AxisLink& l : links) {
    glm::dvec3 mid = 0.5 * (balls[l.a].centre + balls[l.b].centre);
    bridges.push_back({mid, bvh.closest_point(mid).distance, balls[l.a].surface_sample});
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

namespace {

// Per node reaching a point: its term K and dF/du there (u = log R: how the field at the point
// moves when that node's radius grows). Kept by the caller across points, so that the hot
// loops allocate nothing.
struct LogRadiusSlopes {
  std::vector<double> term, share;
};

// F at x and the slopes of the nodes reaching x (`reach`).
double field_and_log_radius_slopes(const FieldSettings& field, const RenderParams& params,
                                   const std::vector<SceneNode>& nodes, const std::vector<uint32_t>& reach,
                                   glm::dvec3 x, LogRadiusSlopes& out)
{
  double s1 = 0, s2 = 0;
  out.term.resize(reach.size());
  out.share.resize(reach.size());
  for (size_t m = 0; m < reach.size(); ++m) {
    const SceneNode& n = nodes[reach[m]];
    glm::dvec3 d = x - n.centre;
    double q = glm::dot(d, d) / (n.radius * n.radius);
    double k = n.strength * cpu64::kernel_value(&params, q);
    out.term[m] = k;
    s1 += k, s2 += k * k;
    out.share[m] = -2 * n.strength * cpu64::kernel_slope(&params, q) * q;  // dK/du
  }
  double f = field.mode == BC_MODE_RATIO ? (s1 > 0 ? s2 / s1 : 0) : s1;
  if (field.mode == BC_MODE_RATIO && s1 > 0)
    for (size_t m = 0; m < reach.size(); ++m) out.share[m] *= (2 * out.term[m] - f) / s1;
  return f;
}

// The node whose support boundary is nearest to x (x outside every support).
size_t nearest_support(const std::vector<SceneNode>& nodes, glm::dvec3 x)
{
  size_t nearest = 0;
  double best = INFINITY;
  for (size_t i = 0; i < nodes.size(); ++i) {
    double gap = glm::length(x - nodes[i].centre) - nodes[i].radius;
    if (gap < best) best = gap, nearest = i;
  }
  return nearest;
}

std::vector<glm::dvec3> node_centres(const std::vector<SceneNode>& nodes, std::vector<double>& radii)
{
  std::vector<glm::dvec3> centres;
  radii.clear();
  for (const SceneNode& n : nodes) centres.push_back(n.centre), radii.push_back(n.radius);
  return centres;
}

}  // namespace

RadiusCalibration calibrate_radii(const FieldSettings& field, std::vector<SceneNode>& nodes, const FitSamples& samples,
                                  double min_radius, double max_radius, int max_sweeps)
{
  const RenderParams params = kernel_params(field);
  const double T = field.threshold;
  const double max_request = 0.3;  // |change of log R| a sample may ask for in one sweep
  RadiusCalibration out;
  std::vector<double> request(nodes.size()), weight(nodes.size());
  std::vector<uint32_t> reach;
  LogRadiusSlopes slopes;
  for (int sweep = 1; sweep <= max_sweeps; ++sweep) {
    std::vector<double> radii;
    std::vector<glm::dvec3> centres = node_centres(nodes, radii);
    SphereGrid grid(centres, radii);
    std::fill(request.begin(), request.end(), 0.0);
    std::fill(weight.begin(), weight.end(), 0.0);
    out.unreached = 0;
    for (const SurfaceSample& s : samples.surface) {
      grid.containing(s.point, reach);
      double f = field_and_log_radius_slopes(field, params, nodes, reach, s.point, slopes);
      double total = 0;
      const std::vector<double>& share = slopes.share;
      for (double sh : share) total += sh;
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
      size_t nearest = nearest_support(nodes, s.point);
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

JoinRepair repair_axis_joins(const FieldSettings& field, std::vector<SceneNode>& nodes, const std::vector<MedialBall>& balls,
                              const std::vector<AxisLink>& links, double margin, double max_radius, int max_sweeps)
{
  const RenderParams params = kernel_params(field);
  const double goal = field.threshold * margin;
  const double max_step = 0.1;  // |change of log R| per sweep: small steps, so the surface bulges least
  // Points along every link, at most a quarter of the smaller ball's radius apart. A link
  // with F < T somewhere on it is broken; it splits the fitted solid when good balls (F >= T
  // at the centre) lie on both of its sides in the tree, and only then is it repaired: a
  // broken link with nothing good beyond it is an end of the axis the fit rounds off (a box's
  // corner), where growing nodes would only bulge the surface. A repaired link also gets,
  // around each point, four at half the radius of the balls' union there, because F >= T on
  // the axis alone would repair a break into a thread thinner than anything a user would
  // call a leg.
  std::vector<uint32_t> reach;
  LogRadiusSlopes slopes;
  std::vector<glm::dvec3> points;
  JoinRepair out;
  {
    std::vector<double> radii;
    std::vector<glm::dvec3> centres = node_centres(nodes, radii);
    SphereGrid grid(centres, radii);
    auto field_at = [&](glm::dvec3 x) {
      grid.containing(x, reach);
      return field_and_log_radius_slopes(field, params, nodes, reach, x, slopes);
    };
    auto link_points = [&](const AxisLink& l, std::vector<glm::dvec3>* around) {
      const MedialBall &ba = balls[l.a], &bb = balls[l.b];
      glm::dvec3 ab = bb.centre - ba.centre;
      double d = glm::length(ab);
      glm::dvec3 axis = d > 0 ? ab / d : glm::dvec3(1, 0, 0);
      glm::dvec3 side = glm::normalize(glm::cross(axis, std::fabs(axis.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
      glm::dvec3 up = glm::cross(axis, side);
      int n = std::clamp(static_cast<int>(std::ceil(d / (0.25 * std::min(ba.radius, bb.radius)))), 1, 64);
      std::vector<glm::dvec3> on;
      for (int k = 0; k <= n; ++k) {
        double u = d * k / n;
        glm::dvec3 x = ba.centre + axis * u;
        on.push_back(x);
        if (!around) continue;
        double waist = std::max(std::sqrt(std::max(ba.radius * ba.radius - u * u, 0.0)),
                                std::sqrt(std::max(bb.radius * bb.radius - (d - u) * (d - u), 0.0)));
        for (glm::dvec3 dir : {side, -side, up, -up}) around->push_back(x + 0.5 * waist * dir);
      }
      return on;
    };
    std::vector<char> good(balls.size()), broken(links.size(), 0);
    for (size_t b = 0; b < balls.size(); ++b) good[b] = field_at(balls[b].centre) >= field.threshold;
    for (size_t e = 0; e < links.size(); ++e) {
      std::vector<glm::dvec3> on = link_points(links[e], nullptr);
      out.points += on.size();
      for (const glm::dvec3& x : on)
        if (field_at(x) < field.threshold) {
          broken[e] = 1;
          break;
        }
    }
    // The parts of the fitted solid the axis sees: good balls joined by unbroken links, or by
    // a straight segment with F >= T all along (a good ball at a box's edge, whose tree path
    // runs through the rounded-off edge, still touches the solid sideways).
    UnionFind parts(balls.size());
    auto root = [&](uint32_t v) { return parts.root(v); };
    for (size_t e = 0; e < links.size(); ++e)
      if (!broken[e]) parts.unite(links[e].a, links[e].b);
    {
      std::vector<MedialBall> good_balls;
      std::vector<uint32_t> good_index;
      for (size_t b = 0; b < balls.size(); ++b)
        if (good[b]) good_balls.push_back(balls[b]), good_index.push_back(static_cast<uint32_t>(b));
      const BallCentres near_good(good_balls, 0);
      std::vector<uint32_t> near;
      for (size_t g = 0; g < good_index.size(); ++g) {
        const MedialBall& a = balls[good_index[g]];
        near_good.grid.within(a.centre, 4 * a.radius, near);
        for (uint32_t h : near) {
          uint32_t b = good_index[h];
          if (root(b) == root(good_index[g])) continue;
          glm::dvec3 ab = balls[b].centre - a.centre;
          int n = std::clamp(static_cast<int>(std::ceil(glm::length(ab) / (0.25 * std::min(a.radius, balls[b].radius)))), 1, 64);
          bool solid = true;
          for (int k = 1; k < n && solid; ++k) solid = field_at(a.centre + ab * (static_cast<double>(k) / n)) >= field.threshold;
          if (solid) parts.unite(b, good_index[g]);
        }
      }
    }
    // Each tree's largest part is its main one; every other part is joined to the nearest
    // ball of the main part along the tree, repairing the broken links on the way.
    std::vector<std::vector<std::pair<uint32_t, uint32_t>>> adjacent(balls.size());  // (ball, link)
    for (size_t e = 0; e < links.size(); ++e) {
      adjacent[links[e].a].push_back({links[e].b, static_cast<uint32_t>(e)});
      adjacent[links[e].b].push_back({links[e].a, static_cast<uint32_t>(e)});
    }
    std::vector<int32_t> tree_of(balls.size(), -1);
    std::vector<std::vector<uint32_t>> trees;
    for (size_t r = 0; r < balls.size(); ++r) {
      if (tree_of[r] >= 0) continue;
      std::vector<uint32_t> members{static_cast<uint32_t>(r)};
      tree_of[r] = static_cast<int32_t>(trees.size());
      for (size_t i = 0; i < members.size(); ++i)
        for (auto [w, e] : adjacent[members[i]])
          if (tree_of[w] < 0) tree_of[w] = tree_of[r], members.push_back(w);
      trees.push_back(std::move(members));
    }
    std::vector<char> repair(links.size(), 0);
    for (const std::vector<uint32_t>& members : trees) {
      std::unordered_map<uint32_t, size_t> size_of;
      for (uint32_t v : members)
        if (good[v]) ++size_of[root(v)];
      if (size_of.size() < 2) continue;
      uint32_t main_part = 0;
      size_t main_size = 0;
      for (auto [p, n] : size_of)
        if (n > main_size || (n == main_size && p < main_part)) main_part = p, main_size = n;
      for (auto [p, n] : size_of) {
        if (p == main_part) continue;
        // Breadth-first from the part's balls to the first ball of the main part.
        std::vector<uint32_t> frontier;
        std::unordered_map<uint32_t, uint32_t> came;  // ball -> link it was reached by
        for (uint32_t v : members)
          if (good[v] && root(v) == p) frontier.push_back(v), came[v] = UINT32_MAX;
        uint32_t reached = UINT32_MAX;
        for (size_t i = 0; i < frontier.size() && reached == UINT32_MAX; ++i)
          for (auto [w, e] : adjacent[frontier[i]]) {
            if (came.count(w)) continue;
            came[w] = e;
            if (good[w] && root(w) == main_part) {
              reached = w;
              break;
            }
            frontier.push_back(w);
          }
        for (uint32_t v = reached; v != UINT32_MAX && came[v] != UINT32_MAX;) {
          uint32_t e = came[v];
          if (broken[e]) repair[e] = 1;
          v = links[e].a == v ? links[e].b : links[e].a;
        }
      }
    }
    for (size_t e = 0; e < links.size(); ++e) {
      if (!repair[e]) continue;
      ++out.broken_links;
      std::vector<glm::dvec3> around;
      std::vector<glm::dvec3> on = link_points(links[e], &around);
      points.insert(points.end(), on.begin(), on.end());
      points.insert(points.end(), around.begin(), around.end());
    }
  }
  std::vector<double> request(nodes.size());
  std::vector<char> grown(nodes.size(), 0);
  for (int sweep = 0; sweep <= max_sweeps; ++sweep) {
    std::vector<double> radii;
    std::vector<glm::dvec3> centres = node_centres(nodes, radii);
    SphereGrid grid(centres, radii);
    std::fill(request.begin(), request.end(), 0.0);
    size_t low = 0;
    for (const glm::dvec3& x : points) {
      grid.containing(x, reach);
      double f = field_and_log_radius_slopes(field, params, nodes, reach, x, slopes);
      if (f >= goal) continue;
      const std::vector<double>& share = slopes.share;
      ++low;
      // Only growth: the node that raises F here most takes the whole step; outside every
      // support, the nearest support grows to hold x.
      size_t best = 0;
      for (size_t m = 1; m < share.size(); ++m)
        if (share[m] > share[best]) best = m;
      size_t i;
      double step;
      if (!share.empty() && share[best] > 1e-6 * goal) {
        i = reach[best];
        step = (goal - f) / share[best];
      } else {
        i = nearest_support(nodes, x);
        step = std::log(glm::length(x - nodes[i].centre) / nodes[i].radius) + 0.05;
      }
      request[i] = std::max(request[i], std::clamp(step, 0.0, max_step));
    }
    if (sweep == 0) out.low_before = low;
    out.low_after = low;
    out.sweeps = sweep;
    if (low == 0 || sweep == max_sweeps) break;
    for (size_t i = 0; i < nodes.size(); ++i)
      if (request[i] > 0) {
        nodes[i].radius = std::min(nodes[i].radius * std::exp(request[i]), max_radius);
        grown[i] = 1;
      }
  }
  for (char g : grown) out.nodes_grown += g;
  return out;
}

}  // namespace bc::fit
