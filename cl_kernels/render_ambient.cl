/* The render pass of render.k_largest: one work-item per pixel, each ray walking the ambient
 * grid's cells front to back (ambient_field.h). Variant defines as render_tiles.cl, plus
 * BC_AMBIENT_CAPACITY (>= K). */
#include "device_compat.h"
#include "shared_types.h"
typedef Node NodeT;
#include "field_kernels.h"
#include "ray_math.h"
#include "ambient_field.h"

__kernel void render_ambient(__constant RenderParams* params, __constant AmbientGridInfo* grid,
                             __global const Node* nodes, __global const uint* cell_offset,
                             __global const uint* cell_nodes, __global const uint* cell_slot,
                             __global const float* corners, __global PixelResult* out)
{
  int i = get_global_id(0), j = get_global_id(1);
  if (i >= params->width || j >= params->height) return;
  vec3r dir = camera_ray(params, i, j);
  RayResult r = ambient_trace_ray(params, grid, nodes, cell_offset, cell_nodes, cell_slot, corners, dir);
  out[j * params->width + i] = pixel_result(r, shade(params, r, dir));
}
