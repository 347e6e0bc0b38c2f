/* The screen-tiled render pass: one work-item per pixel, each ray searching only the nodes
 * binned to its tile. The variant (BC_KERNEL, BC_MODE, BC_METHOD, BC_RAY_CAPACITY) comes
 * from build-time defines chosen from the scene. */
#include "device_compat.h"
#include "shared_types.h"
typedef Node NodeT;
#include "field_kernels.h"
#include "ray_math.h"

__kernel void render_tiles(__constant RenderParams* params,
                           __global const Node* nodes,
                           __global const uint* tile_offsets,
                           __global const uint* tile_nodes,
                           __global PixelResult* out)
{
  int i = get_global_id(0), j = get_global_id(1);
  if (i >= params->width || j >= params->height) return;
  int tile = (j / params->tile_size) * params->tiles_x + (i / params->tile_size);
  uint begin = tile_offsets[tile], end = tile_offsets[tile + 1];
  vec3r dir = camera_ray(params, i, j);
  RayResult r = trace_ray(params, nodes, tile_nodes + begin, end - begin, dir);
  PixelResult px;
  px.rgba = shade(params, r, dir);
  px.normal_depth = (float4)(r.normal, r.t);
  px.status = (uint)r.status;
  px.newton_iterations = r.iterations;
  px.field_evaluations = r.evaluations;
  px.flags = r.flags;
  out[j * params->width + i] = px;
}
