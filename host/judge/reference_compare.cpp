#include "judge/reference_compare.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace bc {
namespace {

bool hit(const PixelResult& p) { return p.status == BC_STATUS_NEWTON || p.status == BC_STATUS_INTERVAL; }

double percentile(std::vector<double>& v, double p)
{
  if (v.empty()) return 0;
  size_t k = std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

void FieldProbe::evaluate(glm::dvec3 x, double& g, glm::dvec3& grad, double& local_radius) const
{
  const RenderParams& p = frame_.params;
  double s1 = 0, s2 = 0, kmax = 0;
  glm::dvec3 g1(0), g2(0);
  local_radius = frame_.median_radius;
  for (const cpu64::NodeT& n : frame_.nodes64) {
    glm::dvec3 d = x - glm::dvec3(n.centre_radius.x, n.centre_radius.y, n.centre_radius.z);
    double q = glm::dot(d, d) * n.strength_hull.w;
    if (q >= 1) continue;
    double k = n.strength_hull.x * cpu64::kernel_value(&p, q);
    glm::dvec3 gk = (n.strength_hull.x * cpu64::kernel_slope(&p, q) * 2 * n.strength_hull.w) * d;
    s1 += k;
    s2 += k * k;
    g1 += gk;
    g2 += (2 * k) * gk;
    if (std::fabs(k) > kmax) {
      kmax = std::fabs(k);
      local_radius = n.centre_radius.w;
    }
  }
  if (p.field_mode == BC_MODE_SUM) {
    g = s1 - p.threshold;
    grad = g1;
  } else if (s1 > 0) {
    double f = s2 / s1;
    g = f - p.threshold;
    grad = (g2 - f * g1) / s1;
  } else {
    g = -p.threshold;
    grad = glm::dvec3(0);
  }
}

double FieldProbe::value(glm::dvec3 x) const
{
  double g, r;
  glm::dvec3 grad;
  evaluate(x, g, grad, r);
  return g + frame_.params.threshold;
}

namespace {

FirstHits first_hits_of(const ReferenceImage& r)
{
  FirstHits h;
  size_t n = r.image.pixels.size();
  h.hit.resize(n);
  h.undecided.resize(n);
  h.depth = r.depth;
  for (size_t k = 0; k < n; ++k) {
    h.hit[k] = hit(r.image.pixels[k]);
    h.undecided[k] = r.image.pixels[k].status == BC_STATUS_UNRESOLVED;
    h.hits += h.hit[k];
    h.undecided_count += h.undecided[k];
  }
  return h;
}

}  // namespace

ReferenceHits double_render_reference(const Scene& scene, double slack, bool brute_force)
{
  ReferenceHits ref;
  ref.name = "double render";
  ref.threshold_slack = slack;
  Scene s = scene;
  s.render.method = BC_METHOD_INTERVAL;
  s.render.interval_budget = 1000000;
  ref.exact = first_hits_of(render_reference(prepare_frame(s), Precision::Double, brute_force));
  s.field.threshold = scene.field.threshold * (1 - slack);
  ref.lower = first_hits_of(render_reference(prepare_frame(s), Precision::Double, brute_force));
  s.field.threshold = scene.field.threshold * (1 + slack);
  ref.upper = first_hits_of(render_reference(prepare_frame(s), Precision::Double, brute_force));
  add_position_shifts(ref, s, [&](const Scene& shifted) {
    Scene at_T = shifted;
    at_T.field.threshold = scene.field.threshold;
    return first_hits_of(render_reference(prepare_frame(at_T), Precision::Double, brute_force));
  });
  return ref;
}

ErrorReport compare_to_reference(const Scene& scene, const RenderedImage& img, const ReferenceHits& ref,
                                 double surface_tolerance, double depth_tolerance)
{
  FrameSetup frame = prepare_frame(scene);
  FieldProbe probe(frame);
  ErrorReport r;
  std::vector<double> geometric, normal;
  const double median = frame.median_radius;
  auto note_wrong = [&](size_t k, const char* kind, double distance) {
    if (r.first_wrong >= 0) return;
    r.first_wrong = static_cast<long>(k);
    r.first_wrong_kind = kind;
    r.first_wrong_t = hit(img.pixels[k]) ? img.pixels[k].normal_depth.w : 0;
    r.first_wrong_reference_t = ref.exact.hit[k] ? ref.exact.depth[k] : 0;
    r.first_wrong_distance = distance;
  };
  for (size_t k = 0; k < img.pixels.size(); ++k) {
    const PixelResult& px = img.pixels[k];
    r.unresolved += px.status == BC_STATUS_UNRESOLVED;
    double jump = std::max(depth_tolerance * median, ref.exact.hit[k] ? depth_resolution(float(ref.exact.depth[k])) : 0.0);
    bool ambiguous = ref.ambiguous(k, jump);
    if (hit(px)) {
      glm::dvec3 d = glm::normalize(glm::dvec3(cpu64::camera_ray(&frame.params, int(k % img.width), int(k / img.width))));
      glm::dvec3 x = double(px.normal_depth.w) * d;
      double g, local;
      glm::dvec3 grad;
      probe.evaluate(x, g, grad, local);
      double len = glm::length(grad);
      double dist = len > 0 ? std::fabs(g) / len : (g == 0 ? 0 : HUGE_VAL);
      // Z is a float: within 2 ulp of t is as exact as the image can say.
      double allowed = std::max(surface_tolerance * local, depth_resolution(px.normal_depth.w));
      r.surface_excess_max = std::max(r.surface_excess_max, dist / allowed);
      if (!ambiguous && dist > allowed) {
        ++r.off_surface;
        note_wrong(k, "off surface", dist / local);
      }
      geometric.push_back(dist / median);
      if (len > 0) {
        glm::dvec3 n_ref = -grad / len, n(px.normal_depth.x, px.normal_depth.y, px.normal_depth.z);
        normal.push_back(std::acos(std::clamp(glm::dot(n_ref, n) / std::max(glm::length(n), 1e-30), -1.0, 1.0)) * 180 / M_PI);
      }
    }
    if (ambiguous) {
      ++r.ambiguous;
      continue;
    }
    bool ref_hit = ref.exact.hit[k] != 0;
    if (hit(px) != ref_hit) {
      ++r.wrong_hit_miss;
      note_wrong(k, hit(px) ? "hit where the reference misses" : "miss where the reference hits", 0);
    } else if (hit(px) && px.normal_depth.w > ref.exact.depth[k] + std::max({depth_tolerance * median,
                                                                               depth_resolution(px.normal_depth.w),
                                                                               ref.depth_spread(k)})) {
      ++r.later_layer;
      note_wrong(k, "later layer", 0);
    }
  }
  r.wrong = r.wrong_hit_miss + r.later_layer + r.off_surface;
  r.geometric_max = geometric.empty() ? 0 : *std::max_element(geometric.begin(), geometric.end());
  r.geometric_p99 = percentile(geometric, 0.99);
  r.geometric_p50 = percentile(geometric, 0.5);
  r.normal_max_deg = normal.empty() ? 0 : *std::max_element(normal.begin(), normal.end());
  r.normal_p99_deg = percentile(normal, 0.99);
  r.normal_p50_deg = percentile(normal, 0.5);
  return r;
}

}  // namespace bc

namespace bc {

RenderedImage render_judge_image(const Scene& scene, const FrameSetup& frame)
{
  auto t0 = std::chrono::steady_clock::now();
  FirstHits h = judge_first_hits(scene, scene.field.threshold);
  const RenderParams& p = frame.params;
  FieldProbe probe(frame);
  std::vector<uint32_t> every(frame.nodes64.size());
  for (size_t i = 0; i < every.size(); ++i) every[i] = static_cast<uint32_t>(i);
  RenderedImage img;
  img.width = p.width;
  img.height = p.height;
  img.pixels.resize(h.hit.size());
  for (size_t k = 0; k < h.hit.size(); ++k) {
    int i = static_cast<int>(k % p.width), j = static_cast<int>(k / p.width);
    cpu64::vec3r dir = glm::normalize(cpu64::camera_ray(&p, i, j));
    cpu64::RayResult r = cpu64::ray_result_miss();
    cpu64::vec3r base(p.base_color.x, p.base_color.y, p.base_color.z);
    if (h.undecided[k]) r.status = BC_STATUS_UNRESOLVED;
    if (h.hit[k]) {
      r.status = BC_STATUS_INTERVAL;  // isolated by the judge's interval enclosures
      r.t = h.depth[k];
      double g, local;
      glm::dvec3 grad;
      probe.evaluate(r.t * dir, g, grad, local);
      double len = glm::length(grad);
      r.normal = len > 0 ? -grad / len : -dir;
      if (!frame.node_colors.empty())
        base = cpu64::node_color_at(&p, frame.nodes64.data(), frame.node_colors.data(), every.data(),
                                    static_cast<uint32_t>(every.size()), r.t * dir, base);
    }
    img.pixels[k] = pixel_result(r, cpu64::shade_surface(&p, r, dir, base));
  }
  img.stats = summarize(img.pixels);
  img.stats.kernel_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return img;
}

}  // namespace bc
