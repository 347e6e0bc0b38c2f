#include "app/antialiasing.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/shared_types_host.h"

namespace bc {

int samples_per_side(int samples, const char* where)
{
  int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(std::max(samples, 0)))));
  if (samples < 1 || samples > kMaxSamples || side * side != samples)
    fail(where, ": ", samples, " samples a pixel: expected a square number in 1..", kMaxSamples,
         " (1, 4, 9, 16 ...: s x s rays over a regular grid of the pixel)");
  return side;
}

RenderedImage resolve_samples(const RenderedImage& fine, int side)
{
  if (side == 1) return fine;
  if (side < 1 || fine.width % side || fine.height % side)
    fail("resolve_samples: a ", fine.width, "x", fine.height, " image has no ", side, "x", side, " blocks");
  RenderedImage out;
  out.width = fine.width / side;
  out.height = fine.height / side;
  out.stats = fine.stats;
  out.pixels.resize(static_cast<size_t>(out.width) * out.height);
  const float n = static_cast<float>(side * side);
  for (int j = 0; j < out.height; ++j)
    for (int i = 0; i < out.width; ++i) {
      float4 colour = {0, 0, 0, 0};
      float iterations = 0, evaluations = 0;
      uint32_t flags = 0;
      const PixelResult* nearest = nullptr;
      const PixelResult* first = nullptr;
      for (int b = 0; b < side; ++b)
        for (int a = 0; a < side; ++a) {
          const PixelResult& p = fine.pixels[static_cast<size_t>(j * side + b) * fine.width + i * side + a];
          if (!first) first = &p;
          colour.x += p.rgba.x, colour.y += p.rgba.y, colour.z += p.rgba.z, colour.w += p.rgba.w;
          iterations += static_cast<float>(p.newton_iterations);
          evaluations += static_cast<float>(p.field_evaluations);
          flags |= p.flags;
          bool hit = p.status == BC_STATUS_NEWTON || p.status == BC_STATUS_INTERVAL;
          // An unresolved ray is never hidden: it wins over hits, so the pixel reports it.
          bool unresolved = p.status == BC_STATUS_UNRESOLVED;
          if (unresolved && (!nearest || nearest->status != BC_STATUS_UNRESOLVED)) nearest = &p;
          else if (hit && (!nearest || (nearest->status != BC_STATUS_UNRESOLVED && p.normal_depth.w < nearest->normal_depth.w)))
            nearest = &p;
        }
      PixelResult& o = out.pixels[static_cast<size_t>(j) * out.width + i];
      o = nearest ? *nearest : *first;
      o.rgba = {colour.x / n, colour.y / n, colour.z / n, colour.w / n};
      o.newton_iterations = static_cast<uint32_t>(std::lround(iterations / n));
      o.field_evaluations = static_cast<uint32_t>(std::lround(evaluations / n));
      o.flags = flags;
    }
  return out;
}

}  // namespace bc
