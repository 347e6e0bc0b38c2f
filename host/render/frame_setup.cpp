#include "render/frame_setup.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/parallel_rows.h"
#include "render/node_colors.h"

namespace bc {

const char* binning_name(Binning b)
{
  return b == Binning::Host ? "host" : b == Binning::Device ? "device" : "auto";
}

Binning parse_binning_name(const std::string& name, const std::string& where)
{
  if (name == "host") return Binning::Host;
  if (name == "device") return Binning::Device;
  if (name == "auto") return Binning::Auto;
  fail(where, ": unknown binning '", name, "' (expected auto, host or device)");
}

double solo_radius_fraction(const RenderParams& params, double strength, double level)
{
  return cpu64::solo_fraction(&params, strength, level);  // node_setup.h, in double
}

bool sphere_pixel_bounds(const RenderParams& p, glm::dvec3 c, double radius, int& i0, int& i1, int& j0, int& j1)
{
  int rect[4];
  bool any = cpu64::sphere_pixel_rect(&p, c.x, c.y, c.z, radius, rect);
  i0 = rect[0], i1 = rect[1], j0 = rect[2], j1 = rect[3];
  return any;
}

namespace {

// The float node the device sees (prepare_frame rounds the same way).
Node float_node(const cpu64::NodeT& n)
{
  return {{static_cast<float>(n.centre_radius.x), static_cast<float>(n.centre_radius.y),
           static_cast<float>(n.centre_radius.z), static_cast<float>(n.centre_radius.w)},
          {static_cast<float>(n.strength_hull.x), static_cast<float>(n.strength_hull.y),
           static_cast<float>(n.strength_hull.z), static_cast<float>(n.strength_hull.w)}};
}

float depth_key(const RenderParams& p, const Node& n)
{
  return cpu32::node_depth_key(&p, n.centre_radius.x, n.centre_radius.y, n.centre_radius.z, n.centre_radius.w);
}

// The columns [lo, hi] of each pixel row j0..j1 whose rays may meet the sphere (camera-relative
// centre c, radius r; lo > hi: none), in double, for the float kernel's test h < r^2
// (ray_node_along). A row of the image plane meets the sphere's cone of rays in an interval:
// with d = F + u R + v U (the camera basis as the kernel holds it, in float) the ray meets it
// where (c.d)^2 > (|c|^2 - r^2) d.d, a concave quadratic in u once the sphere lies ahead
// (c.F > r). The radius grows by 1e-5 (r + |c|), far beyond the float test's few ulps of |c|.
// Returns false where that does not hold or double cannot resolve it (the sphere nearly at
// the camera, or under 1e-6 of its distance): then every pixel of the rectangle stays in.
bool sphere_row_spans(const RenderParams& p, const float4& cr, int j0, int j1, int* spans)
{
  glm::dvec3 F(p.forward.x, p.forward.y, p.forward.z), R(p.right.x, p.right.y, p.right.z), U(p.up.x, p.up.y, p.up.z);
  glm::dvec3 c(cr.x, cr.y, cr.z);
  double dist = glm::length(c);
  double r = cr.w + 1e-5 * (cr.w + dist);
  double cf = glm::dot(c, F), cx = glm::dot(c, R), cy = glm::dot(c, U);
  if (!(cf > 1.01 * r) || !(r > 1e-6 * dist) || !std::isfinite(dist)) return false;
  double K = dist * dist - r * r;
  double FF = glm::dot(F, F), RR = glm::dot(R, R), UU = glm::dot(U, U);
  double FR = glm::dot(F, R), FU = glm::dot(F, U), RU = glm::dot(R, U);
  double A = cx * cx - K * RR;
  if (!(A < 0)) return false;
  // B and C are polynomials in the row's v, and so is the discriminant B^2 - 4 A C:
  // B = b0 + b1 v, D = d0 + d1 v + d2 v^2 (the same cancellation as D evaluated row by row).
  double b0 = 2 * cf * cx - 2 * K * FR, b1 = 2 * cy * cx - 2 * K * RU;
  double c0 = cf * cf - K * FF, c1 = 2 * cf * cy - 2 * K * FU, c2 = cy * cy - K * UU;
  double d0 = b0 * b0 - 4 * A * c0, d1 = 2 * b0 * b1 - 4 * A * c1, d2 = b1 * b1 - 4 * A * c2;
  double sx = static_cast<double>(p.tan_half_fov) * p.aspect, sy = p.tan_half_fov;
  double W = p.width, H = p.height;
  // pixel i's ray has u = (2 (i + 0.5) / W - 1) sx: i = u W / (2 sx) + (W - 1) / 2, the roots'
  // 1 / (2 A) folded in; row j's v = (1 - (2 j + 1) / H) sy. A thousandth of a pixel of slack.
  double u_scale = 0.5 * W / sx / (2 * A), i_mid = 0.5 * (W - 1);
  double dv = -2 * sy / H, v = (1 - (2.0 * j0 + 1) / H) * sy;
  for (int j = j0; j <= j1; ++j, v += dv) {
    int* s = spans + 2 * (j - j0);
    s[0] = 1, s[1] = 0;
    double D = d0 + v * (d1 + v * d2);
    if (!(D > 0)) continue;
    double q = std::sqrt(D), B = b0 + b1 * v;
    double i_lo = (q - B) * u_scale + i_mid - 1e-3, i_hi = (-B - q) * u_scale + i_mid + 1e-3;  // A < 0
    if (!(i_hi >= -1) || !(i_lo <= W)) continue;
    i_lo = std::max(i_lo, -1.0), i_hi = std::min(i_hi, W);
    int lo = static_cast<int>(i_lo), hi = static_cast<int>(i_hi);  // ceil and floor on [-1, W]
    s[0] = lo + (lo < i_lo);
    s[1] = hi - (hi > i_hi);
  }
  return true;
}

// The mask of tile (tx, ty) from the rows' spans (rows j0.. of the node's rectangle).
uint64_t tile_pixel_mask(int ts, int tx, int ty, int j0, int j1, const int* spans)
{
  uint64_t mask = 0;
  int x0 = tx * ts, y0 = ty * ts;
  uint64_t row_bits = (uint64_t{1} << ts) - 1;  // ts <= kPixelMaskMaxTile
  for (int y = std::max(y0, j0); y <= std::min(y0 + ts - 1, j1); ++y) {
    int lo = std::max(spans[2 * (y - j0)], x0), hi = std::min(spans[2 * (y - j0) + 1], x0 + ts - 1);
    if (lo > hi) continue;
    uint64_t bits = (row_bits >> (ts - 1 - (hi - lo))) << (lo - x0);
    mask |= bits << ((y - y0) * ts);
  }
  return mask;
}

}  // namespace

std::vector<uint32_t> depth_order(const RenderParams& p, const PageAlignedVector<cpu64::NodeT>& nodes)
{
  std::vector<uint32_t> order(nodes.size());
  std::vector<float> key(nodes.size());
  for (size_t n = 0; n < nodes.size(); ++n) {
    order[n] = static_cast<uint32_t>(n);
    key[n] = depth_key(p, float_node(nodes[n]));
  }
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key[a] < key[b]; });
  return order;
}

TileBins bin_nodes(const RenderParams& p, const PageAlignedVector<cpu64::NodeT>& nodes, int threads)
{
  TileBins bins;
  bins.tiles_x = p.tiles_x;
  bins.tiles_y = p.tiles_y;
  size_t tiles = static_cast<size_t>(p.tiles_x) * p.tiles_y;
  std::vector<int> rect(nodes.size() * 4);
  std::vector<uint64_t> count(tiles + 1, 0);
  int ts = p.tile_size;
  // Every node is binned by its support sphere: in ratio mode nodes outside their hull
  // still dilute the field, so the tile needs them to evaluate F exactly. The rectangle is
  // the float one of tile_bounds.h, as on the device, so both give the same lists.
  for (size_t n = 0; n < nodes.size(); ++n) {
    Node f = float_node(nodes[n]);
    int* b = &rect[4 * n];
    if (!cpu32::sphere_pixel_rect(&p, f.centre_radius.x, f.centre_radius.y, f.centre_radius.z, f.centre_radius.w, b)) {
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
  const bool masks = ts <= kPixelMaskMaxTile && count[tiles] <= kPixelMaskMaxEntries;
  const uint64_t whole_tile = ts >= 8 ? ~uint64_t{0} : (uint64_t{1} << (ts * ts)) - 1;  // unused past 8
  if (masks) bins.pixel_mask.resize(count[tiles]);
  std::vector<uint32_t> cursor(bins.offset.begin(), bins.offset.end() - 1);
  const std::vector<uint32_t> order = depth_order(p, nodes);
  // Fills the lists of tile rows [ty_begin, ty_end): each node's entries there, front to back
  // (the ray math stops gathering at the first node that begins beyond what it needs, and the
  // nodes arrive almost sorted for its insertion sort), with their masks. Bands of tile rows
  // share nothing they write, so two threads can fill two bands.
  auto fill = [&](int ty_begin, int ty_end) {
    std::vector<int> spans;
    for (size_t k = 0; k < order.size(); ++k) {
      // the nodes come in depth order, scattered in memory: fetch a few ahead
      if (k + 8 < order.size()) {
        __builtin_prefetch(&rect[4 * static_cast<size_t>(order[k + 8])]);
        if (masks) __builtin_prefetch(&nodes[order[k + 8]]);
      }
      const uint32_t n = order[k];
      const int* b = &rect[4 * n];
      const int r0 = std::max(b[2], ty_begin * ts), r1 = std::min(b[3], ty_end * ts - 1);  // its rows in the band
      if (b[0] > b[1] || r0 > r1) continue;
      bool spanned = false;
      if (masks) {  // the rows' spans of this node, then each of its entries' mask from them
        spans.resize(2 * static_cast<size_t>(r1 - r0 + 1));
        spanned = sphere_row_spans(p, float_node(nodes[n]).centre_radius, r0, r1, spans.data());
      }
      for (int ty = r0 / ts; ty <= r1 / ts; ++ty) {
        // The columns every row of the tile row covers (inner) and any covers (outer): tiles
        // inside the one are whole, outside the other empty, and only the rest go row by row.
        int inner_lo = INT_MIN, inner_hi = INT_MAX, outer_lo = INT_MAX, outer_hi = INT_MIN;
        if (spanned) {
          int y0 = std::max(ty * ts, r0), y1 = std::min(ty * ts + ts - 1, r1);
          if (y0 != ty * ts || y1 != ty * ts + ts - 1) inner_lo = INT_MAX;  // rows outside the rectangle are empty
          for (int y = y0; y <= y1; ++y) {
            int lo = spans[2 * (y - r0)], hi = spans[2 * (y - r0) + 1];
            inner_lo = std::max(inner_lo, lo), inner_hi = std::min(inner_hi, hi);
            if (lo <= hi) outer_lo = std::min(outer_lo, lo), outer_hi = std::max(outer_hi, hi);
          }
        }
        for (int tx = b[0] / ts; tx <= b[1] / ts; ++tx) {
          uint32_t e = cursor[static_cast<size_t>(ty) * p.tiles_x + tx]++;
          bins.node_index[e] = static_cast<uint32_t>(n);
          if (!masks) continue;
          int x0 = tx * ts, x1 = x0 + ts - 1;
          if (!spanned || (inner_lo <= x0 && inner_hi >= x1))
            bins.pixel_mask[e] = whole_tile;
          else if (outer_hi < x0 || outer_lo > x1)
            bins.pixel_mask[e] = 0;
          else
            bins.pixel_mask[e] = tile_pixel_mask(ts, tx, ty, r0, r1, spans.data());
        }
      }
    }
  };
  if (threads < 2 || count[tiles] < kBinningThreadEntries) {
    fill(0, p.tiles_y);
  } else {  // two bands of about the same number of entries
    int mid = 1;
    while (mid < p.tiles_y - 1 && count[static_cast<size_t>(mid) * p.tiles_x] < count[tiles] / 2) ++mid;
    parallel_rows(2, 2, [&](size_t band) { band == 0 ? fill(0, mid) : fill(mid, p.tiles_y); });
  }
  return bins;
}

namespace {

float4 f4(glm::dvec3 v, double w = 0)
{
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z), static_cast<float>(w)};
}

// The kernel parameters of a scene; tolerances relative to median_radius.
RenderParams frame_params(const Scene& scene, double median_radius)
{
  RenderParams p{};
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
  p.newton_tolerance = static_cast<float>(scene.render.newton_tolerance * median_radius);
  p.hit_tolerance = static_cast<float>(scene.render.hit_tolerance * median_radius);
  return p;
}

// The scene was validated by whoever loaded and patched it (app/render_job.h), once.
void check_renderable(const Scene& scene)
{
  if (scene.field.mode == BC_MODE_SPH)
    fail(scene.source, ": field.mode sph: the particle volumes must be resolved first (resolve_sph_volumes)");
}

}  // namespace

namespace {

// Scenes up to this many nodes get their sum-mode overlap counts (node_setup.h): the count is
// a sweep over the nodes sorted by x, and beyond this size (or once the sweep has looked at
// kOverlapPairsPerNode pairs a node: a crowd, whose hulls would be about the supports anyway)
// the hulls stay the supports.
constexpr size_t kMaxOverlapCountNodes = 20000;
constexpr size_t kOverlapPairsPerNode = 64;

// Per node, how many positive nodes' supports meet its own (itself included); empty when not
// counted (another mode, too many nodes, or too crowded to be worth it).
std::vector<float> overlap_counts(const Scene& scene)
{
  const std::vector<SceneNode>& nodes = scene.nodes;
  if (scene.field.mode != BC_MODE_SUM || nodes.empty() || nodes.size() > kMaxOverlapCountNodes) return {};
  std::vector<uint32_t> order;
  double largest = 0;
  for (uint32_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].strength > 0) order.push_back(i), largest = std::max(largest, nodes[i].radius);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return nodes[a].centre.x < nodes[b].centre.x; });
  size_t budget = kOverlapPairsPerNode * nodes.size();
  // The pairs the sweep below would look at, node by node by binary search (the x distance
  // to later nodes only grows), before it looks at any: a crowd (SPH frames: 3 ms of pair tests
  // on 7.7k particles, for nothing) is known in a fraction of that.
  size_t pairs = 0;
  for (size_t a = 0; a < order.size() && pairs <= budget; ++a) {
    const SceneNode& na = nodes[order[a]];
    auto first_beyond = std::partition_point(order.begin() + a + 1, order.end(), [&](uint32_t b) {
      return !(nodes[b].centre.x - na.centre.x >= na.radius + largest);
    });
    pairs += static_cast<size_t>(first_beyond - (order.begin() + a + 1));
  }
  if (pairs > budget) return {};
  std::vector<float> count(nodes.size(), 0);
  for (uint32_t i : order) count[i] = 1;
  for (size_t a = 0; a < order.size(); ++a) {
    const SceneNode& na = nodes[order[a]];
    for (size_t b = a + 1; b < order.size(); ++b) {
      const SceneNode& nb = nodes[order[b]];
      if (nb.centre.x - na.centre.x >= na.radius + largest) break;
      if (budget-- == 0) return {};
      double reach = (na.radius + nb.radius) * (1 + 1e-6);  // the device's float radii must not meet where these do not
      glm::dvec3 d = nb.centre - na.centre;
      if (glm::dot(d, d) < reach * reach) ++count[order[a]], ++count[order[b]];
    }
  }
  return count;
}

}  // namespace

FrameSetup prepare_frame(const Scene& scene, Binning binning, NodeHulls hulls)
{
  check_renderable(scene);
  FrameSetup fs;
  if (binning == Binning::Auto) binning = scene.nodes.size() <= kHostBinningMaxNodes ? Binning::Host : Binning::Device;
  fs.binning = binning;
  fs.camera_position = scene.camera.position;
  fs.k_largest = scene.render.k_largest;
  fs.ambient_resolution = scene.render.ambient_resolution;
  // Tolerances are relative to the median radius, so they scale with the scene.
  std::vector<double> radii;
  radii.reserve(scene.nodes.size());
  for (const SceneNode& n : scene.nodes) radii.push_back(n.radius);
  if (!radii.empty()) {
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    fs.median_radius = radii[radii.size() / 2];
  }
  fs.params = frame_params(scene, fs.median_radius);
  const RenderParams& p = fs.params;

  fs.nodes.reserve(scene.nodes.size());
  fs.nodes64.reserve(scene.nodes.size());
  // Both bisect per node, on values particle sets share: the last node's answers are reused
  // (the fraction depends on the strength only, the float fields on the float radius and strength).
  double fraction_strength = std::numeric_limits<double>::quiet_NaN(), fraction = 0;
  double hull_strength64 = fraction_strength, hull_overlap64 = 0, hull_fraction = 1;
  float hull_radius = std::numeric_limits<float>::quiet_NaN(), hull_strength = hull_radius, hull_overlap = 0, sh[4] = {};
  const std::vector<float> overlap = hulls == NodeHulls::OverlapCounted ? overlap_counts(scene) : std::vector<float>();
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    const SceneNode& n = scene.nodes[i];
    glm::dvec3 c = n.centre - scene.camera.position;  // in double: the camera is the local origin
    if (!(n.strength == fraction_strength))
      fraction_strength = n.strength, fraction = solo_radius_fraction(p, n.strength, scene.field.threshold);
    double solo = n.radius * fraction;
    const float node_overlap = overlap.empty() ? 0.0f : overlap[i];
    if (!(n.strength == hull_strength64 && node_overlap == hull_overlap64))
      hull_strength64 = n.strength, hull_overlap64 = node_overlap,
      hull_fraction = cpu64::hull_fraction(&p, n.strength, node_overlap, fraction);
    double hull = n.radius * hull_fraction;
    hull *= 1 + 1e-6;  // float rounding must not cut a surface that touches its hull
    fs.nodes64.push_back({{c.x, c.y, c.z, n.radius}, {n.strength, hull, solo, 1.0 / (n.radius * n.radius)}});
    // The float node's fields from the same code as the device's (node_setup.h): a frame
    // whose nodes are on the device renders the same (with NodeHulls::Support).
    Node f{f4(c, n.radius), {}};
    if (!(f.centre_radius.w == hull_radius && static_cast<float>(n.strength) == hull_strength && node_overlap == hull_overlap)) {
      hull_radius = f.centre_radius.w, hull_strength = static_cast<float>(n.strength), hull_overlap = node_overlap;
      cpu32::node_strength_hull(&p, hull_radius, hull_strength, hull_overlap, sh);
    }
    f.strength_hull = {sh[0], sh[1], sh[2], sh[3]};
    fs.nodes.push_back(f);
  }
  fs.node_colors = node_colors(scene);
  if (binning == Binning::Host) {
    auto t0 = std::chrono::steady_clock::now();
    fs.bins = bin_nodes(p, fs.nodes64);
    fs.binning_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return fs;
}

FrameSetup prepare_frame(const Scene& scene, const DeviceNodes& nodes)
{
  check_renderable(scene);
  if (!scene.nodes.empty())
    fail(scene.source, ": a frame of device nodes takes a scene without nodes of its own (it has ", scene.nodes.size(),
         ")");
  if (!nodes.world_nodes && nodes.count > 0) fail("DeviceNodes: world_nodes is null but count is ", nodes.count);
  if (!(nodes.median_radius > 0 && std::isfinite(nodes.median_radius)))
    fail("DeviceNodes: median_radius ", nodes.median_radius, " must be finite and > 0 (the tolerances' scale)");
  if (!scene.material.color_by.empty() && !nodes.colors)
    fail(scene.source, ": material.color_by ", scene.material.color_by,
         ": the device nodes come without colours (DeviceNodes::colors)");
  FrameSetup fs;
  fs.binning = Binning::Device;
  fs.device_nodes = nodes;
  fs.camera_position = scene.camera.position;
  fs.k_largest = scene.render.k_largest;
  fs.ambient_resolution = scene.render.ambient_resolution;
  fs.median_radius = nodes.median_radius;
  fs.params = frame_params(scene, fs.median_radius);
  return fs;
}

namespace {

std::map<std::string, std::string> defines_of(const RenderParams& p, uint32_t longest, bool node_colors,
                                              bool pixel_masks)
{
  // The ray cache needs no more room than the longest tile list: a small scene gets small
  // per-ray arrays. Rays behave the same as with the full capacity, which never overflows then.
  int capacity = 4;
  while (capacity < BC_RAY_CAPACITY && capacity < static_cast<int>(std::min<uint32_t>(longest, 1u << 30)))
    capacity *= 2;
  std::map<std::string, std::string> d = {{"BC_KERNEL", std::to_string(p.kernel_family)},
                                          {"BC_MODE", std::to_string(p.field_mode)},
                                          {"BC_METHOD", std::to_string(p.method)},
                                          {"BC_RAY_CAPACITY", std::to_string(std::min(capacity, BC_RAY_CAPACITY))}};
  if (node_colors) d["BC_FEATURE_NODE_COLOR"] = "1";  // only scenes that ask for it pay
  if (pixel_masks) d["BC_FEATURE_PIXEL_MASKS"] = "1";
  return d;
}

}  // namespace

std::map<std::string, std::string> variant_defines(const FrameSetup& frame, uint32_t longest)
{
  return defines_of(frame.params, longest, frame.has_node_colors(), !frame.bins.pixel_mask.empty());
}

std::map<std::string, std::string> expected_variant_defines(const Scene& scene, Binning binning)
{
  RenderParams p{};
  p.kernel_family = scene.field.kernel;
  p.field_mode = scene.field.mode == BC_MODE_SPH ? BC_MODE_SUM : scene.field.mode;  // resolve_sph_volumes
  p.method = scene.render.method;
  if (binning == Binning::Auto) binning = scene.nodes.size() <= kHostBinningMaxNodes ? Binning::Host : Binning::Device;
  // No list is longer than the scene; masks as bin_nodes builds them, lists under the limit.
  uint32_t longest = static_cast<uint32_t>(std::min<size_t>(scene.nodes.size(), 1u << 30));
  return defines_of(p, longest, !scene.material.color_by.empty(),
                    binning == Binning::Host && scene.render.tile_size <= kPixelMaskMaxTile);
}

std::map<std::string, std::string> variant_defines(const FrameSetup& frame)
{
  return variant_defines(frame, longest_list(frame.bins));
}

uint32_t longest_list(const TileBins& bins)
{
  uint32_t longest = 0;
  for (size_t t = 0; t + 1 < bins.offset.size(); ++t) longest = std::max(longest, bins.offset[t + 1] - bins.offset[t]);
  return longest;
}

}  // namespace bc
