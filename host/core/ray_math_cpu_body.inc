// Included inside a precision namespace that defines real, real4, vec3r and NodeT.
#include "core/opencl_builtin_standins.inc"
#include "core/real_lanes_standin.inc"
#include "field_kernels.h"
#include "ray_math.h"
#include "tile_bounds.h"
#include "node_setup.h"
#include "node_color.h"
#include "color_encoding.h"
#include "particle_density.h"
#include "ambient_field.h"

// One pixel of the host reference, as render_tiles.cl computes it: the ray through pixel
// (i, j) on the tile's node list, shaded in the material's colour or, with node colours, the
// nodes' blend at the hit (node_color.h). Its depth is t in this namespace's precision.
struct ReferencePixel {
  PixelResult pixel;
  real depth;
};
inline ReferencePixel reference_pixel(const RenderParams* p, const NodeT* nodes, const float4* node_colors,
                                      const uint* list, uint count, int i, int j)
{
  vec3r dir = camera_ray(p, i, j);
  RayResult r = trace_ray(p, nodes, list, count, dir);
  vec3r base = make_vec3r(p->base_color.x, p->base_color.y, p->base_color.z);
  if (node_colors && (r.status == BC_STATUS_NEWTON || r.status == BC_STATUS_INTERVAL))
    base = node_color_at(p, nodes, node_colors, list, count, r.t * dir, base);
  return {pixel_result(r, shade_surface(p, r, dir, base)), r.t};
}
