#include "render/frame_setup.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"

namespace bc {

double solo_radius_fraction(const RenderParams& params, double strength, double level)
{
  if (!(strength > level)) return 0;  // k <= 1, so s * k stays below the level
  // s * k(q) decreases from s at q = 0 to 0 at q = 1: bisect in double.
  double lo = 0, hi = 1;
  for (int i = 0; i < 80; ++i) {
    double mid = 0.5 * (lo + hi);
    if (strength * cpu64::kernel_value(&params, mid) > level) lo = mid;
    else hi = mid;
  }
  return std::sqrt(0.5 * (lo + hi));
}

bool sphere_pixel_bounds(const RenderParams& p, glm::dvec3 c, double radius, int& i0, int& i1, int& j0, int& j1)
{
  glm::dvec3 f(p.forward.x, p.forward.y, p.forward.z), r(p.right.x, p.right.y, p.right.z), u(p.up.x, p.up.y, p.up.z);
  double x = glm::dot(c, r), y = glm::dot(c, u), z = glm::dot(c, f);
  if (z <= radius * 1.000001) {  // reaches the camera plane: its image is unbounded
    if (z < -radius) return false;  // entirely behind the camera
    i0 = 0, i1 = p.width - 1, j0 = 0, j1 = p.height - 1;
    return true;
  }
  // Tangent lines from the camera in the xz and yz planes bound the projected ellipse.
  auto extent = [&](double a, double& lo, double& hi) {
    double theta = std::atan2(a, z), alpha = std::asin(radius / std::sqrt(a * a + z * z));
    lo = std::tan(theta - alpha);
    hi = std::tan(theta + alpha);
  };
  double ulo, uhi, vlo, vhi;
  extent(x, ulo, uhi);
  extent(y, vlo, vhi);
  double sx = p.tan_half_fov * p.aspect, sy = p.tan_half_fov;
  // pixel i's ray has u = (2(i + 0.5)/W - 1) sx; one pixel of margin absorbs rounding
  double fi0 = (ulo / sx + 1) * 0.5 * p.width - 0.5, fi1 = (uhi / sx + 1) * 0.5 * p.width - 0.5;
  double fj0 = (1 - vhi / sy) * 0.5 * p.height - 0.5, fj1 = (1 - vlo / sy) * 0.5 * p.height - 0.5;
  if (fi1 < -1 || fj1 < -1 || fi0 > p.width || fj0 > p.height) return false;
  i0 = std::max(0, static_cast<int>(std::floor(fi0)) - 1);
  i1 = std::min(p.width - 1, static_cast<int>(std::ceil(fi1)) + 1);
  j0 = std::max(0, static_cast<int>(std::floor(fj0)) - 1);
  j1 = std::min(p.height - 1, static_cast<int>(std::ceil(fj1)) + 1);
  return i0 <= i1 && j0 <= j1;
}

std::vector<uint32_t> depth_order(const RenderParams& p, const std::vector<cpu64::NodeT>& nodes)
{
  std::vector<uint32_t> order(nodes.size());
  std::vector<double> depth(nodes.size());
  glm::dvec3 f(p.forward.x, p.forward.y, p.forward.z);
  for (size_t n = 0; n < nodes.size(); ++n) {
    order[n] = static_cast<uint32_t>(n);
    depth[n] = glm::dot(glm::dvec3(nodes[n].centre_radius.x, nodes[n].centre_radius.y, nodes[n].centre_radius.z), f) -
               nodes[n].centre_radius.w;
  }
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return depth[a] < depth[b]; });
  return order;
}

TileBins bin_nodes(const RenderParams& p, const std::vector<cpu64::NodeT>& nodes)
{
  TileBins bins;
  bins.tiles_x = p.tiles_x;
  bins.tiles_y = p.tiles_y;
  size_t tiles = static_cast<size_t>(p.tiles_x) * p.tiles_y;
  std::vector<int> rect(nodes.size() * 4);
  std::vector<uint64_t> count(tiles + 1, 0);
  int ts = p.tile_size;
  // Every node is binned by its support sphere: in ratio mode nodes outside their hull
  // still dilute the field, so the tile needs them to evaluate F exactly.
  for (size_t n = 0; n < nodes.size(); ++n) {
    glm::dvec3 c(nodes[n].centre_radius.x, nodes[n].centre_radius.y, nodes[n].centre_radius.z);
    int* b = &rect[4 * n];
    if (!sphere_pixel_bounds(p, c, nodes[n].centre_radius.w, b[0], b[1], b[2], b[3])) {
      b[0] = 1, b[1] = 0;  // empty
      continue;
    }
    for (int ty = b[2] / ts; ty <= b[3] / ts; ++ty)
      for (int tx = b[0] / ts; tx <= b[1] / ts; ++tx) ++count[static_cast<size_t>(ty) * p.tiles_x + tx + 1];
  }
  for (size_t t = 0; t < tiles; ++t) count[t + 1] += count[t];
  if (count[tiles] > UINT32_MAX)
    fail("tile binning: ", count[tiles], " node-tile entries exceed 2^32; use a larger render.tile (now ", ts, ")");
  bins.offset.assign(count.begin(), count.end());
  bins.node_index.resize(count[tiles]);
  std::vector<uint32_t> cursor(bins.offset.begin(), bins.offset.end() - 1);
  // Fill front to back: the ray math stops gathering at the first node that begins beyond
  // what it needs, and the nodes arrive almost sorted for its insertion sort.
  for (uint32_t n : depth_order(p, nodes)) {
    const int* b = &rect[4 * n];
    if (b[0] > b[1]) continue;
    for (int ty = b[2] / ts; ty <= b[3] / ts; ++ty)
      for (int tx = b[0] / ts; tx <= b[1] / ts; ++tx)
        bins.node_index[cursor[static_cast<size_t>(ty) * p.tiles_x + tx]++] = static_cast<uint32_t>(n);
  }
  return bins;
}

static float4 f4(glm::dvec3 v, double w = 0)
{
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z), static_cast<float>(w)};
}

FrameSetup prepare_frame(const Scene& scene)
{
  validate_scene(scene);
  if (scene.field.mode == BC_MODE_SPH)
    fail(scene.source, ": field.mode sph: the particle volumes must be resolved first (resolve_sph_volumes)");
  FrameSetup fs;
  RenderParams& p = fs.params;
  const Camera& cam = scene.camera;
  glm::dvec3 f = glm::normalize(cam.look_at - cam.position);
  glm::dvec3 r = glm::normalize(glm::cross(f, cam.up));
  glm::dvec3 u = glm::cross(r, f);
  p.forward = f4(f);
  p.right = f4(r);
  p.up = f4(u);
  p.light_count = static_cast<int>(scene.lights.size());
  for (int l = 0; l < p.light_count; ++l) {
    glm::dvec3 d = scene.lights[l].direction;
    if (scene.lights_follow_camera) d = d.x * r + d.y * u - d.z * f;
    p.light_direction[l] = f4(glm::normalize(d));
    p.light_color[l] = f4(scene.lights[l].color);
  }
  p.base_color = f4(scene.material.color, 1);
  p.ambient_color = f4(scene.material.ambient);
  p.background_top = f4(scene.background.top);
  p.background_bottom = f4(scene.background.bottom);
  p.specular = static_cast<float>(scene.material.specular);
  p.shininess = static_cast<float>(scene.material.shininess);
  p.tan_half_fov = static_cast<float>(std::tan(cam.fov_y * M_PI / 360.0));
  p.width = cam.width;
  p.height = cam.height;
  p.aspect = static_cast<float>(static_cast<double>(cam.width) / cam.height);
  p.tile_size = scene.render.tile_size;
  p.tiles_x = (cam.width + p.tile_size - 1) / p.tile_size;
  p.tiles_y = (cam.height + p.tile_size - 1) / p.tile_size;
  p.threshold = static_cast<float>(scene.field.threshold);
  p.sharpness = static_cast<float>(scene.field.sharpness);
  p.blinn_floor = static_cast<float>(std::exp(-scene.field.sharpness));
  p.kernel_family = scene.field.kernel;
  p.field_mode = scene.field.mode;
  p.method = scene.render.method;
  p.max_newton_iterations = scene.render.max_newton_iterations;
  p.interval_budget = scene.render.interval_budget;

  // Tolerances are relative to the median radius, so they scale with the scene.
  std::vector<double> radii;
  radii.reserve(scene.nodes.size());
  for (const SceneNode& n : scene.nodes) radii.push_back(n.radius);
  if (!radii.empty()) {
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    fs.median_radius = radii[radii.size() / 2];
  }
  p.newton_tolerance = static_cast<float>(scene.render.newton_tolerance * fs.median_radius);
  p.hit_tolerance = static_cast<float>(scene.render.hit_tolerance * fs.median_radius);

  fs.nodes.reserve(scene.nodes.size());
  fs.nodes64.reserve(scene.nodes.size());
  for (const SceneNode& n : scene.nodes) {
    glm::dvec3 c = n.centre - cam.position;  // in double: the camera is the local origin
    double solo = n.radius * solo_radius_fraction(p, n.strength, scene.field.threshold);
    double hull = scene.field.mode == BC_MODE_SUM ? (n.strength > 0 ? n.radius : 0) : solo;
    hull *= 1 + 1e-6;  // float rounding must not cut a surface that touches its hull
    double inv_r2 = 1.0 / (n.radius * n.radius);
    fs.nodes64.push_back({{c.x, c.y, c.z, n.radius}, {n.strength, hull, solo, inv_r2}});
    fs.nodes.push_back({f4(c, n.radius),
                        {static_cast<float>(n.strength), static_cast<float>(hull), static_cast<float>(solo),
                         static_cast<float>(inv_r2)}});
  }
  auto t0 = std::chrono::steady_clock::now();
  fs.bins = bin_nodes(p, fs.nodes64);
  fs.binning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return fs;
}

std::map<std::string, std::string> variant_defines(const FrameSetup& frame)
{
  const RenderParams& p = frame.params;
  // The ray cache needs no more room than the longest tile list: a small scene gets small
  // per-ray arrays. Rays behave the same as with the full capacity, which never overflows then.
  uint32_t longest = 0;
  for (size_t t = 0; t + 1 < frame.bins.offset.size(); ++t)
    longest = std::max(longest, frame.bins.offset[t + 1] - frame.bins.offset[t]);
  int capacity = 4;
  while (capacity < BC_RAY_CAPACITY && capacity < static_cast<int>(longest)) capacity *= 2;
  return {{"BC_KERNEL", std::to_string(p.kernel_family)},
          {"BC_MODE", std::to_string(p.field_mode)},
          {"BC_METHOD", std::to_string(p.method)},
          {"BC_RAY_CAPACITY", std::to_string(std::min(capacity, BC_RAY_CAPACITY))}};
}

}  // namespace bc
