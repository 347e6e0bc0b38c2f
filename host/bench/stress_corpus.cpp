#include "bench/stress_corpus.h"

#include <cmath>
#include <random>

#include "judge/reference_compare.h"
#include "render/frame_setup.h"

namespace bc {
namespace {

Scene base(int kernel, int mode, int size, const std::string& name)
{
  Scene s;
  s.source = "stress:" + name;
  s.field.kernel = kernel;
  s.field.mode = mode;
  s.field.threshold = 0.5;
  s.camera.width = s.camera.height = size;
  s.camera.fov_y = 40;
  s.camera.position = {0, 0, 6};
  s.camera.look_at = {0, 0, 0};
  s.render.interval_budget = 4096;
  return s;
}

RenderParams kernel_params(int kernel, double sharpness)
{
  RenderParams p{};
  p.kernel_family = kernel;
  p.sharpness = static_cast<float>(sharpness);
  p.blinn_floor = static_cast<float>(std::exp(-sharpness));
  return p;
}

// The q at which s*k(q) = level.
double iso_q(const Scene& s, double strength, double level)
{
  double f = solo_radius_fraction(kernel_params(s.field.kernel, s.field.sharpness), strength, level);
  return f * f;
}

}  // namespace

std::vector<std::string> stress_case_names()
{
  return {"grazing_slab",   "neck_above",         "neck_below",         "coincident_pair", "coincident_200",
          "five_decades",   "far_from_origin",    "threshold_near_zero", "threshold_near_max", "camera_inside",
          "subtractive",    "dense_overlap",      "subtractive_crowd",  "hullless_crowd",  "grazing_dense_slab",
          "far_camera",     "tiny_far"};
}

std::vector<StressCase> stress_corpus(int kernel, int mode, int size)
{
  std::vector<StressCase> out;
  auto add = [&](const std::string& name, Scene s) { out.push_back({name, std::move(s)}); };
  const double R = 1.0;

  {  // Rays that skim a bumpy slab of nodes from the height of its top.
    Scene s = base(kernel, mode, size, "grazing_slab");
    for (int i = 0; i < 7; ++i)
      for (int k = 0; k < 7; ++k) s.nodes.push_back({{(i - 3) * 0.8, 0, (k - 3) * 0.8}, R, 1.0});
    double top = R * std::sqrt(iso_q(s, 1.0, s.field.threshold));
    s.camera.position = {0.3, top, 7};
    s.camera.look_at = {0, top - 0.15, 0};
    add("grazing_slab", s);
  }
  for (double side : {+1.0, -1.0}) {  // Two nodes where the neck between them pinches off.
    const char* name = side > 0 ? "neck_above" : "neck_below";
    Scene s = base(kernel, mode, size, name);
    // Midpoint field: sum: 2 s k(d^2/R^2); ratio: s k(d^2/R^2). The neck exists while it exceeds T.
    double q = iso_q(s, 1.0, mode == BC_MODE_SUM ? s.field.threshold / 2 : s.field.threshold);
    double d = R * std::sqrt(q) * (side > 0 ? 0.99 : 1.01);
    s.nodes = {{{-d, 0, 0}, R, 1.0}, {{d, 0, 0}, R, 1.0}};
    s.camera.position = {0, 0.2, 4};
    s.camera.fov_y = 22;
    add(name, s);
  }
  {
    Scene s = base(kernel, mode, size, "coincident_pair");
    s.nodes = {{{0, 0, 0}, R, 1.0}, {{1e-6 * R, 0, 0}, R, 1.0}};
    add("coincident_pair", s);
  }
  {  // Hundreds of nodes at one point: more than a ray's node cache holds.
    Scene s = base(kernel, mode, size, "coincident_200");
    for (int i = 0; i < 200; ++i) s.nodes.push_back({{0.3, -0.2, 0}, R, mode == BC_MODE_SUM ? 0.01 : 1.0});
    s.nodes.push_back({{-0.6, 0.3, 0}, R, 1.0});
    add("coincident_200", s);
  }
  {  // Radii from 0.01 to 1000 in one view, each at four radii's distance.
    Scene s = base(kernel, mode, size, "five_decades");
    s.camera.position = {0, 0, 0};
    s.camera.look_at = {0, 0, -1};
    s.camera.fov_y = 70;
    for (int i = 0; i < 6; ++i) {
      double r = std::pow(10.0, i - 2), angle = (i - 2.5) * 0.16;
      s.nodes.push_back({{4 * r * std::sin(angle), 0.3 * r * (i % 2 ? 1 : -1), -4 * r * std::cos(angle)}, r, 1.0});
    }
    s.render.hit_tolerance = 1e-7;  // relative to the median radius: resolve the smallest too
    s.render.newton_tolerance = 1e-6;
    add("five_decades", s);
  }
  {  // A small cluster 10^4 radii from the origin.
    Scene s = base(kernel, mode, size, "far_from_origin");
    glm::dvec3 o(1e4 * R, -2e4 * R, 1.5e4 * R);
    for (glm::dvec3 c : {glm::dvec3(-0.7, 0, 0), glm::dvec3(0.6, 0.2, 0), glm::dvec3(0, 0.8, -0.3)})
      s.nodes.push_back({o + c, R, 1.0});
    s.camera.position = o + glm::dvec3(0, 0, 6);
    s.camera.look_at = o;
    add("far_from_origin", s);
  }
  // Far from the camera through a narrow lens (rebased rays, tolerances at t's float resolution):
  // the cluster above at 10^4 radii, and a cluster of tiny nodes (10^-3) 10^4 of their radii away.
  for (double r : {R, 1e-3 * R}) {
    const char* name = r == R ? "far_camera" : "tiny_far";
    Scene s = base(kernel, mode, size, name);
    for (glm::dvec3 c : {glm::dvec3(-0.7, 0, 0), glm::dvec3(0.6, 0.2, 0), glm::dvec3(0, 0.8, -0.3)})
      s.nodes.push_back({r * c, r, 1.0});
    s.camera.position = 1e4 * r * glm::normalize(glm::dvec3(0.3, 0.4, 1));
    s.camera.look_at = {0, 0.3 * r, 0};
    s.camera.fov_y = 2 * std::atan(1.6e-4) * 180 / M_PI;
    add(name, s);
  }
  {  // T near 0: the surface sits by the support boundary, where poly6's gradient vanishes.
    Scene s = base(kernel, mode, size, "threshold_near_zero");
    s.field.threshold = 1e-3;
    s.nodes = {{{-0.9, 0, 0}, R, 1.0}, {{0.9, 0.1, 0}, R, 1.0}, {{0, 1.1, 0}, R, 1.0}};
    s.camera.position = {0, 0, 9};
    add("threshold_near_zero", s);
  }
  {  // T near the field maximum: tiny spheres around the node centres.
    Scene s = base(kernel, mode, size, "threshold_near_max");
    s.field.threshold = 0.98;  // apart, so that neither dilutes the other in ratio mode
    s.nodes = {{{-0.55, 0, 0}, R, 1.0}, {{0.55, 0.05, 0}, R, 1.0}};
    s.camera.position = {0, 0, 2.2};
    add("threshold_near_max", s);
  }
  {  // The camera inside the surface sees the exit.
    Scene s = base(kernel, mode, size, "camera_inside");
    s.nodes = {{{0, 0, 0}, 3 * R, 1.0}, {{1.6, 0.4, -1.2}, R, 1.0}, {{-1.2, -0.8, -1.5}, 1.4 * R, 1.0}};
    s.camera.position = {0.2, 0.1, 0.3};
    s.camera.look_at = {0, 0, -1};
    s.camera.fov_y = 90;
    add("camera_inside", s);
  }
  if (mode == BC_MODE_SUM) {  // Negative strengths carve a dimple and an inner cavity.
    Scene s = base(kernel, mode, size, "subtractive");
    s.nodes = {{{0, 0, 0}, 1.6 * R, 1.0}, {{0.5, 0.3, 1.0}, 0.8 * R, -1.0}, {{-0.2, -0.1, 0.1}, 0.5 * R, -2.0}};
    add("subtractive", s);
  }
  {  // A jittered block with about 65 nodes covering every interior point (SPH-like).
    Scene s = base(kernel, mode, size, "dense_overlap");
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> jitter(-0.08, 0.08);
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < 8; ++j)
        for (int k = 0; k < 8; ++k)
          s.nodes.push_back({{(i - 3.5) * 0.4 + jitter(rng), (j - 3.5) * 0.4 + jitter(rng), (k - 3.5) * 0.4 + jitter(rng)},
                             R, 0.05});
    FieldProbe probe(prepare_frame(s));
    s.field.threshold = 0.5 * probe.value(-s.camera.position);  // half the interior field
    s.camera.position = {2.5, 2.0, 6.5};
    add("dense_overlap", s);
  }
  // More nodes on one ray than its cache holds (BC_RAY_CAPACITY, 64), none of whose hulls the ray
  // crosses: the gather fills up before it reaches the surface behind them.
  if (mode == BC_MODE_SUM) {  // 130 near-coincident subtractive nodes (hull 0) in front of a sphere
    Scene s = base(kernel, mode, size, "subtractive_crowd");
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-0.01, 0.01);
    s.nodes.push_back({{0, 0, 0}, 1.2 * R, 1.0});
    for (int i = 0; i < 130; ++i) s.nodes.push_back({{0.35 + u(rng), u(rng), 3.0 + u(rng)}, 0.8 * R, -1.0});
    add("subtractive_crowd", s);
  } else {  // 130 nodes too weak to reach T alone (no hull) that still dilute sum K^2 / sum K
    Scene s = base(kernel, mode, size, "hullless_crowd");
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(-1, 1);
    s.nodes.push_back({{0, 0, 0}, 1.2 * R, 1.0});
    for (int i = 0; i < 130; ++i)
      s.nodes.push_back({{0.7 * u(rng), 0.7 * u(rng), 1.6 + 0.7 * u(rng)}, R, 0.6 * s.field.threshold});
    add("hullless_crowd", s);
  }
  {  // A dense jittered slab (two layers of 16 x 16 small nodes) seen almost edge-on.
    Scene s = base(kernel, mode, size, "grazing_dense_slab");
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> jitter(-0.03, 0.03);
    for (int i = 0; i < 16; ++i)
      for (int j = 0; j < 16; ++j)
        for (int k = 0; k < 2; ++k)
          s.nodes.push_back({{(i - 7.5) * 0.2 + jitter(rng), k * 0.15 + jitter(rng), (j - 7.5) * 0.2 + jitter(rng)},
                             0.3 * R, mode == BC_MODE_SUM ? 0.6 : 1.0});
    s.camera.position = {0.1, 0.32, 5.5};
    s.camera.look_at = {0, 0.12, 0};
    s.camera.fov_y = 30;
    add("grazing_dense_slab", s);
  }
  return out;
}

}  // namespace bc
