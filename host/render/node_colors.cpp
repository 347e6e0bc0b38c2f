#include "render/node_colors.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace bc {
namespace {

double srgb_to_linear(double s) { return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4); }

// matplotlib's viridis (CC0, van der Walt and Smith) at t = 0, 1/8, ..., 1, in sRGB; the
// colormap interpolates these linearly in sRGB.
const double kViridis[9][3] = {
    {0.267004, 0.004874, 0.329415}, {0.278826, 0.175490, 0.483397}, {0.229739, 0.322361, 0.545706},
    {0.172719, 0.448791, 0.557885}, {0.127568, 0.566949, 0.550556}, {0.157851, 0.683765, 0.501686},
    {0.369214, 0.788888, 0.382914}, {0.678489, 0.863742, 0.189503}, {0.993248, 0.906157, 0.143936}};

}  // namespace

glm::dvec3 colormap_linear(const std::string& name, double t)
{
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  glm::dvec3 srgb(t);
  if (name == "viridis") {
    double x = t * 8;
    int k = std::min(7, static_cast<int>(x));
    double f = x - k;
    for (int c = 0; c < 3; ++c) srgb[c] = kViridis[k][c] + f * (kViridis[k + 1][c] - kViridis[k][c]);
  } else if (name != "gray") {
    fail("colormap: '", name, "' is not a colormap (expected viridis or gray)");
  }
  return {srgb_to_linear(srgb.x), srgb_to_linear(srgb.y), srgb_to_linear(srgb.z)};
}

PageAlignedVector<float4> node_colors(const Scene& scene)
{
  const Material& m = scene.material;
  if (m.color_by.empty()) return {};
  if (m.color_by != "velocity") fail(scene.source, ": material.color_by: '", m.color_by, "' is not a colouring");
  if (scene.node_velocity.size() != scene.nodes.size())
    fail(scene.velocity_source.empty() ? scene.source : scene.velocity_source,
         ": no per-particle velocity, but material.color_by velocity needs one for every node "
         "(docs/particles.md lists the velocity attributes each format reads)");
  std::vector<double> speed(scene.nodes.size());
  for (size_t n = 0; n < speed.size(); ++n) speed[n] = glm::length(scene.node_velocity[n]);
  double lo = 0, hi = 1;
  if (m.color_range) {
    lo = m.color_range->first;
    hi = m.color_range->second;
  } else if (!speed.empty()) {
    auto [mn, mx] = std::minmax_element(speed.begin(), speed.end());
    lo = *mn;
    hi = *mx > *mn ? *mx : *mn + 1;  // all one speed: the colormap's start
  }
  PageAlignedVector<float4> colors(speed.size());
  for (size_t n = 0; n < speed.size(); ++n) {
    glm::dvec3 c = colormap_linear(m.colormap, (speed[n] - lo) / (hi - lo));
    colors[n] = {static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z), 1.0f};
  }
  return colors;
}

}  // namespace bc
