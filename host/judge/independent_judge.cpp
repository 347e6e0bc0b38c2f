#include "judge/independent_judge.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include <glm/glm.hpp>

#include "core/error.h"
#include "core/parallel_rows.h"
#include "core/shared_types_host.h"

// The kernel profiles, and nothing else of the device code, in double.
namespace bc::judge_profiles {
using real = double;
using std::exp;
using std::sqrt;
#include "field_kernels.h"
}  // namespace bc::judge_profiles

namespace bc {
namespace {

struct JudgeNode {
  glm::dvec3 c;  // centre relative to the camera
  double r2, inv_r2, s;
};

// A node's support on one ray: t in [t_in, t_out], with q(t) = ((t - b)^2 + h) / R^2.
struct Support {
  double t_in, t_out, b, h_over_r2, inv_r2, s;
};

struct Interval {
  double lo, hi;
};

class RayJudge {
 public:
  RayJudge(const RenderParams& p, int mode, double threshold, double resolution, size_t budget)
      : p_(p), mode_(mode), T_(threshold), resolution_(resolution), budget_(budget)
  {
  }

  // k(q) through the shared profiles; q >= 1 gives 0.
  double k(double q) const { return judge_profiles::kernel_value(&p_, q); }

  // F - T at t over the supports in `active` (every node whose support holds t is there).
  double g_at(double t, const std::vector<const Support*>& active) const
  {
    double s1 = 0, s2 = 0;
    for (const Support* n : active) {
      double dt = t - n->b;
      double q = dt * dt * n->inv_r2 + n->h_over_r2;
      if (q >= 1) continue;
      double kv = n->s * k(q);
      s1 += kv;
      s2 += kv * kv;
    }
    if (mode_ == BC_MODE_SUM) return s1 - T_;
    return s1 > 0 ? s2 / s1 - T_ : -T_;
  }

  // An enclosure of F - T over [a, b], widened outward for double rounding.
  Interval bound(double a, double b, const std::vector<const Support*>& active)
  {
    ++bounds_;
    double s_lo = 0, s_hi = 0, sq_lo = 0, sq_hi = 0, k_max = 0, mag = 0;
    for (const Support* n : active) {
      // q is a parabola in t with its minimum at n->b.
      double near = std::clamp(n->b, a, b) - n->b, far = std::max(std::fabs(a - n->b), std::fabs(b - n->b));
      double q_min = near * near * n->inv_r2 + n->h_over_r2, q_max = far * far * n->inv_r2 + n->h_over_r2;
      double k_hi = k(q_min), k_lo = k(q_max);  // every profile decreases in q
      if (n->s > 0) {
        s_lo += n->s * k_lo;
        s_hi += n->s * k_hi;
      } else {
        s_lo += n->s * k_hi;
        s_hi += n->s * k_lo;
      }
      mag += std::fabs(n->s) * k_hi;
      if (mode_ == BC_MODE_RATIO) {  // strengths > 0: F = sum K^2 / sum K is a weighted mean of the K_i
        sq_lo += (n->s * k_lo) * (n->s * k_lo);
        sq_hi += (n->s * k_hi) * (n->s * k_hi);
        k_max = std::max(k_max, n->s * k_hi);
      }
    }
    // Each term is off by a few ulps (the profiles are polynomials or exp); the sums by the
    // number of terms: 1e-12 of the magnitude is far outside both for any count we render.
    double slack = 1e-12 * (mag + T_) + 1e-300;
    if (mode_ == BC_MODE_SUM) return {s_lo - T_ - slack, s_hi - T_ + slack};
    double f_lo = s_hi > 0 ? sq_lo / s_hi : 0;
    double f_hi = k_max;
    if (s_lo > 0) f_hi = std::min(f_hi, sq_hi / s_lo);
    double rel = 1e-12 * (k_max + T_) + 1e-300;
    return {f_lo - T_ - rel, f_hi - T_ + rel};
  }

  // The first t in [a, b] where the sign of F - T leaves `sign0`, or NaN. Front to back.
  double first_change(double a, double b, int sign0, const std::vector<const Support*>& active)
  {
    struct Piece {
      double a, b;
    };
    std::vector<Piece> stack{{a, b}};
    while (!stack.empty()) {
      Piece s = stack.back();
      stack.pop_back();
      if (bounds_ > budget_) {
        undecided_ = true;
        return std::numeric_limits<double>::quiet_NaN();
      }
      Interval g = bound(s.a, s.b, active);
      if (sign0 < 0 ? g.hi < 0 : g.lo > 0) continue;  // keeps its sign throughout
      double m = s.a + 0.5 * (s.b - s.a);
      if (s.b - s.a <= resolution_ || !(m > s.a && m < s.b)) {
        // At the resolution: everything before kept sign0, so a sign change at b is the crossing.
        double gb = g_at(s.b, active);
        if (sign0 < 0 ? gb >= 0 : gb <= 0) return m;
        touched_ = true;  // reached T without crossing: a tangent ray
        continue;
      }
      stack.push_back({m, s.b});
      stack.push_back({s.a, m});
    }
    return std::numeric_limits<double>::quiet_NaN();
  }

  bool undecided() const { return undecided_; }  // the bound budget ran out
  bool touched() const { return touched_; }

 private:
  const RenderParams& p_;
  int mode_;
  double T_, resolution_;
  size_t budget_, bounds_ = 0;
  bool undecided_ = false, touched_ = false;
};

}  // namespace

double ReferenceHits::depth_spread(size_t k) const
{
  return shift_jump.empty() || std::isinf(shift_jump[k]) ? 0.0 : 2 * shift_jump[k];
}

bool ReferenceHits::ambiguous(size_t k, double depth_jump) const
{
  if (exact.undecided[k]) return true;
  if (lower.hit[k] != upper.hit[k] || lower.hit[k] != exact.hit[k]) return true;
  if (!shift_jump.empty() && std::isinf(shift_jump[k])) return true;
  if (!exact.hit[k]) return false;
  return std::max(std::fabs(lower.depth[k] - exact.depth[k]), std::fabs(upper.depth[k] - exact.depth[k])) > depth_jump;
}

FirstHits judge_first_hits(const Scene& scene, double threshold, const JudgeSettings& settings)
{
  if (scene.field.mode != BC_MODE_SUM && scene.field.mode != BC_MODE_RATIO)
    fail(scene.source, ": the independent judge takes sum or ratio mode (resolve sph volumes first)");
  const Camera& cam = scene.camera;
  FirstHits out;
  size_t pixels = static_cast<size_t>(cam.width) * cam.height;
  out.hit.assign(pixels, 0);
  out.depth.assign(pixels, 0);
  out.undecided.assign(pixels, 0);

  // The camera's basis and the pixel grid, from the scene's own numbers.
  glm::dvec3 forward = glm::normalize(cam.look_at - cam.position);
  glm::dvec3 right = glm::normalize(glm::cross(forward, cam.up));
  glm::dvec3 up = glm::cross(right, forward);
  double tan_half = std::tan(cam.fov_y * M_PI / 360.0), aspect = double(cam.width) / cam.height;

  RenderParams p{};
  p.kernel_family = scene.field.kernel;
  p.field_mode = scene.field.mode;
  p.sharpness = static_cast<float>(scene.field.sharpness);
  p.blinn_floor = static_cast<float>(std::exp(-double(p.sharpness)));

  std::vector<JudgeNode> nodes;
  nodes.reserve(scene.nodes.size());
  for (const SceneNode& n : scene.nodes)
    nodes.push_back({n.centre - cam.position, n.radius * n.radius, 1 / (n.radius * n.radius), n.strength});
  const double resolution = settings.resolution * (scene.nodes.empty() ? 1.0 : median_node_radius(scene));

  auto judge_ray = [&](size_t pixel) {
    int i = static_cast<int>(pixel % cam.width), j = static_cast<int>(pixel / cam.width);
    double x = (2 * (i + 0.5) / cam.width - 1) * tan_half * aspect, y = (1 - 2 * (j + 0.5) / cam.height) * tan_half;
    glm::dvec3 d = glm::normalize(forward + x * right + y * up);
    std::vector<Support> sup;
    for (const JudgeNode& n : nodes) {
      double b = glm::dot(n.c, d);
      glm::dvec3 perp = n.c - b * d;
      double h = glm::dot(perp, perp);
      if (h >= n.r2) continue;
      double half = std::sqrt(n.r2 - h);
      if (b + half <= 0) continue;
      sup.push_back({std::max(0.0, b - half), b + half, b, h * n.inv_r2, n.inv_r2, n.s});
    }
    if (sup.empty()) return;
    // Pieces between consecutive support ends; on each the contributing set is fixed.
    std::vector<double> cuts{0.0};
    for (const Support& s : sup) {
      cuts.push_back(s.t_in);
      cuts.push_back(s.t_out);
    }
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    std::sort(sup.begin(), sup.end(), [](const Support& a, const Support& b) { return a.t_in < b.t_in; });

    RayJudge judge(p, scene.field.mode, threshold, resolution, settings.bound_budget);
    std::vector<const Support*> active;
    size_t next = 0;
    auto refresh = [&](double a, double b) {  // the supports that overlap (a, b)
      while (next < sup.size() && sup[next].t_in < b) active.push_back(&sup[next++]);
      active.erase(std::remove_if(active.begin(), active.end(), [&](const Support* s) { return s->t_out <= a; }),
                   active.end());
    };
    refresh(0, std::nextafter(0.0, 1.0));
    int sign0 = judge.g_at(0, active) > 0 ? 1 : -1;  // the camera inside the surface: look for the exit
    for (size_t c = 0; c + 1 < cuts.size(); ++c) {
      double a = cuts[c], b = cuts[c + 1];
      refresh(a, b);
      if (active.empty()) {
        if (sign0 > 0) {  // F = 0 < T here: leaving the last support was the crossing
          out.hit[pixel] = 1;
          out.depth[pixel] = a;
          return;
        }
        continue;
      }
      double t = judge.first_change(a, b, sign0, active);
      if (std::isfinite(t)) {
        // A crossing certified by a sign change. A touch before it is a layer that T(1 +- slack)
        // shows or hides: the slack rule (ReferenceHits::ambiguous) sees it as a depth jump.
        out.hit[pixel] = 1;
        out.depth[pixel] = t;
        return;
      }
      if (judge.undecided()) break;
    }
    // Past the last support F = 0 < T: a camera inside crosses there.
    if (sign0 > 0 && !judge.undecided()) {
      out.hit[pixel] = 1;
      out.depth[pixel] = cuts.back();
      return;
    }
    out.undecided[pixel] = judge.undecided() || judge.touched();
  };

  parallel_rows(pixels, settings.threads, judge_ray);
  for (size_t k = 0; k < pixels; ++k) {
    out.hits += out.hit[k];
    out.undecided_count += out.undecided[k];
  }
  return out;
}

double median_node_radius(const Scene& scene)
{
  std::vector<double> radii;
  for (const SceneNode& n : scene.nodes) radii.push_back(n.radius);
  if (radii.empty()) return 0;
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  return radii[radii.size() / 2];
}

double depth_resolution(float t)
{
  float a = std::fabs(t);
  return 2.0 * (double(std::nextafter(a, HUGE_VALF)) - double(a));
}

double float_position_resolution(const Scene& scene)
{
  double far = 0;
  for (const SceneNode& n : scene.nodes) far = std::max(far, glm::length(n.centre - scene.camera.position) + n.radius);
  return scene.nodes.empty() ? 0 : depth_resolution(static_cast<float>(far));
}

void add_position_shifts(ReferenceHits& ref, const Scene& scene, const std::function<FirstHits(const Scene&)>& first_hits)
{
  // Far from the camera, the float positions a renderer holds (camera-relative centres, ray
  // directions) are off by up to ~ulp of the distance: the answer for a pixel whose first hit
  // moves under such a shift is not decided by the scene. Below 1e-4 median radii the threshold
  // slack already covers it.
  ref.position_shift = 0;
  ref.shift_jump.clear();
  if (scene.nodes.empty()) return;
  double shift = float_position_resolution(scene);
  if (!(shift > 1e-4 * median_node_radius(scene))) return;
  ref.position_shift = shift;
  const Camera& cam = scene.camera;
  glm::dvec3 forward = glm::normalize(cam.look_at - cam.position);
  glm::dvec3 right = glm::normalize(glm::cross(forward, cam.up)), up = glm::cross(right, forward);
  ref.shift_jump.assign(ref.exact.hit.size(), 0.0);
  for (glm::dvec3 step : {right, -right, up, -up}) {
    Scene shifted = scene;
    shifted.camera.position += shift * step;
    shifted.camera.look_at += shift * step;
    FirstHits h = first_hits(shifted);
    for (size_t k = 0; k < h.hit.size(); ++k) {
      double jump = h.hit[k] != ref.exact.hit[k] || h.undecided[k] ? HUGE_VAL
                    : h.hit[k]                                     ? std::fabs(h.depth[k] - ref.exact.depth[k])
                                                                   : 0.0;
      ref.shift_jump[k] = std::max(ref.shift_jump[k], jump);
    }
  }
}

ReferenceHits independent_reference(const Scene& scene, double slack, const JudgeSettings& settings)
{
  ReferenceHits ref;
  ref.name = "independent judge";
  ref.threshold_slack = slack;
  double T = scene.field.threshold;
  ref.exact = judge_first_hits(scene, T, settings);
  ref.lower = judge_first_hits(scene, T * (1 - slack), settings);
  ref.upper = judge_first_hits(scene, T * (1 + slack), settings);
  add_position_shifts(ref, scene, [&](const Scene& s) { return judge_first_hits(s, T, settings); });
  return ref;
}

}  // namespace bc
