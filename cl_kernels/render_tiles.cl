/* The screen-tiled render pass: one work-item per pixel, each ray searching only the nodes
 * binned to its tile. The variant (BC_KERNEL, BC_MODE, BC_METHOD, BC_RAY_CAPACITY, and
 * BC_FEATURE_NODE_COLOR when the scene colours per node) comes from build-time defines chosen
 * from the scene; BC_FEATURE_PIXEL_MASKS when the host's binning gave each list entry the
 * pixels of its tile that the node's support may cover (frame_setup.h); with
 * BC_TILE_STAGE_CAPACITY a work-group is one tile, which stages its list in local memory first
 * (tile_stage.h). Also the 8-bit sRGB packing of the shaded colour for display. */
#include "device_compat.h"
#include "shared_types.h"
typedef Node NodeT;
#include "field_kernels.h"
#include "tile_stage.h"
#include "ray_math.h"
#include "node_color.h"
#include "color_encoding.h"
#include "pixel_counts.h"

#ifdef BC_FEATURE_IMAGE_ONLY
/* Outputs that need only the 8-bit image (PNG, the viewer's pixel buffer): the render writes
 * its bytes and each ray's counted fields (status, iterations, evaluations, flags), 20 bytes a
 * pixel instead of PixelResult's 48, and no packing pass follows. */
#define BC_RENDER_OUTPUTS \
  __global uchar4 *rgba8, __global uint4 *ray_records, __global const float *srgb_boundary, \
      __global const uchar *srgb_first_code
#else
#define BC_RENDER_OUTPUTS __global PixelResult* out
#endif

__kernel BC_RAY_KERNEL_ATTRIBUTES void render_tiles(__constant RenderParams* params,
                           __global const Node* nodes,
                           __global const uint* tile_offsets,
                           __global const uint* tile_nodes,
                           __global const ulong* tile_masks, /* one per list entry; unread without BC_FEATURE_PIXEL_MASKS */
                           __global const float4* node_colors, /* one per node; unread without the feature */
                           BC_RENDER_OUTPUTS)
{
  int i = get_global_id(0), j = get_global_id(1);
#ifdef BC_TILE_STAGING
  /* The work-group is the tile: its index from the group's, which a compiler that vectorises
   * across work-items knows to be the same in every work-item (from i and j it cannot). */
  int tile = (int)(get_group_id(1) + get_global_offset(1) / params->tile_size) * params->tiles_x + (int)get_group_id(0);
#else
  /* The global size is whole tiles: a work-item past the image's edge still has a tile. */
  int tile = (j / params->tile_size) * params->tiles_x + (i / params->tile_size);
#endif
  uint begin = tile_offsets[tile], end = tile_offsets[tile + 1];
#ifdef BC_TILE_STAGING
  __local Node stage_nodes[BC_TILE_STAGE_CAPACITY];
  __local float stage_key[BC_TILE_STAGE_CAPACITY];
  TileStage stage;
  /* Before the image test: every work-item of the group reaches the barrier inside. */
  int staged = stage_tile(nodes, tile_nodes + begin, end - begin, params->forward.xyz, stage_nodes, stage_key,
                          &stage);
#endif
  if (i >= params->width || j >= params->height) return;
  vec3r dir = camera_ray(params, i, j);
  RaySet rs;
  ray_set_begin(params, nodes, tile_nodes + begin, end - begin, dir, &rs);
#ifdef BC_FEATURE_PIXEL_MASKS
  rs.masks = tile_masks + begin;
  rs.pixel_bit = (ulong)1 << ((j % params->tile_size) * params->tile_size + (i % params->tile_size));
#endif
#ifdef BC_TILE_STAGING
  rs.stage = stage;
  rs.staged = staged;
#endif
  RayResult r = trace_ray_set(params, &rs);
#ifdef BC_FEATURE_NODE_COLOR
  vec3r base = make_vec3r(params->base_color.x, params->base_color.y, params->base_color.z);
  if (r.status == BC_STATUS_NEWTON || r.status == BC_STATUS_INTERVAL)
    base = node_color_at(params, nodes, node_colors, tile_nodes + begin, end - begin, r.t * dir, base);
  real4 color = shade_surface(params, r, dir, base);
#else
  real4 color = shade(params, r, dir);
#endif
  PixelResult px = pixel_result(r, color);
#ifdef BC_FEATURE_IMAGE_ONLY
  rgba8[j * params->width + i] = srgb8_rgba(px.rgba, srgb_first_code, srgb_boundary);
  ray_records[j * params->width + i] = (uint4)(px.status, px.newton_iterations, px.field_evaluations, px.flags);
#else
  out[j * params->width + i] = px;
#endif
}

/* The shaded colour as 8-bit sRGB RGBA, opaque, in pixel order: the bytes of the PNG. */
__kernel void pack_rgba8(__global const PixelResult* pixels, __global const float* srgb_boundary,
                         __global const uchar* srgb_first_code, uint count, __global uchar4* rgba8)
{
  uint k = get_global_id(0);
  if (k >= count) return;
  rgba8[k] = srgb8_rgba(pixels[k].rgba, srgb_first_code, srgb_boundary);
}

/* RenderStats' counts, a row per work-item (pixel_counts.h): rows x BC_PIXEL_COUNTS sums that
 * the host adds up, so a render whose outputs need only the 8-bit image reads no pixels back.
 * Ray k's (status, iterations, evaluations, flags) is records[k * stride + first]: the
 * image-only render's ray records (stride 1, first 0) or the last 16 bytes of each 48-byte
 * PixelResult (stride 3, first 2; host/core/shared_types_check.cpp holds the layout). */
__kernel void count_rays(__global const uint4* records, uint stride, uint first, uint width, uint height,
                         __global ulong* row_counts)
{
  uint j = get_global_id(0);
  if (j >= height) return;
  ulong c[BC_PIXEL_COUNTS];
  for (int a = 0; a < BC_PIXEL_COUNTS; ++a) c[a] = 0;
  for (uint i = 0; i < width; ++i) {
    uint4 r = records[((size_t)j * width + i) * stride + first];
    count_ray(r.x, r.y, r.z, r.w, c);
  }
  for (int a = 0; a < BC_PIXEL_COUNTS; ++a) row_counts[(size_t)j * BC_PIXEL_COUNTS + a] = c[a];
}
