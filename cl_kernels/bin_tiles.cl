/* Tile binning on the device: count, exclusive prefix sum, fill, then each tile's list sorted
 * into depth order. Handles any number of nodes and any overlap depth: the lists are sized
 * from the counts, never a fixed capacity. Also the preparation of nodes that already live on
 * the device (world space, e.g. a simulation's particles). Host side:
 * host/render/device_binning.cpp. Built with BC_KERNEL and BC_MODE (node_setup.h needs k). */
#pragma OPENCL FP_CONTRACT OFF /* the same bits as the host's float build (tile_bounds.h) */
#include "device_compat.h"
#include "shared_types.h"
typedef Node NodeT;
#include "field_kernels.h"
#include "tile_bounds.h"
#include "node_setup.h"

/* World-space nodes (centre_radius.xyz world position, .w R; strength_hull.x s) to the
 * camera-relative nodes the ray math reads, with hull, solo radius and 1/R^2 filled in. */
__kernel void prepare_device_nodes(__constant RenderParams* params, __global const Node* world, uint count,
                                   float4 camera_position, __global Node* out)
{
  uint n = get_global_id(0);
  if (n >= count) return;
  float4 cr = world[n].centre_radius;
  float sh[4];
  node_strength_hull(params, cr.w, world[n].strength_hull.x, 0, sh); /* overlaps not counted on the device */
  Node o;
  o.centre_radius = (float4)(cr.x - camera_position.x, cr.y - camera_position.y, cr.z - camera_position.z, cr.w);
  o.strength_hull = (float4)(sh[0], sh[1], sh[2], sh[3]);
  out[n] = o;
}

/* One work-item per node: its tile rectangle (x0, x1, y0, y1; x0 > x1 when it lands nowhere),
 * its depth key, and one count in every tile it covers. */
__kernel void bin_count(__constant RenderParams* params, __global const Node* nodes, uint count,
                        __global int4* tile_rect, __global float* depth_key, __global uint* tile_count)
{
  uint n = get_global_id(0);
  if (n >= count) return;
  float4 cr = nodes[n].centre_radius;
  depth_key[n] = node_depth_key(params, cr.x, cr.y, cr.z, cr.w);
  int px[4];
  int4 r = (int4)(1, 0, 1, 0);
  if (sphere_pixel_rect(params, cr.x, cr.y, cr.z, cr.w, px)) {
    int ts = params->tile_size;
    r = (int4)(px[0] / ts, px[1] / ts, px[2] / ts, px[3] / ts);
  }
  tile_rect[n] = r;
  for (int ty = r.z; ty <= r.w; ++ty)
    for (int tx = r.x; tx <= r.y; ++tx) atomic_inc(&tile_count[ty * params->tiles_x + tx]);
}

/* Exclusive prefix sum within blocks of get_local_size(0) elements (a power of two), in
 * 64 bits: the total may pass 2^32 and must be seen to, not wrap. block_sum gets each
 * block's total; the host scans those the same way and adds them back (any length). */
#define BC_SCAN_BLOCKS(name, T)                                                                 \
  __kernel void name(__global const T* in, uint n, __global ulong* out, __global ulong* block_sum, \
                     __local ulong* tmp)                                                         \
  {                                                                                             \
    uint i = get_global_id(0), l = get_local_id(0), size = get_local_size(0);                   \
    ulong own = i < n ? (ulong)in[i] : 0;                                                       \
    tmp[l] = own;                                                                               \
    barrier(CLK_LOCAL_MEM_FENCE);                                                               \
    for (uint step = 1; step < size; step <<= 1) {                                              \
      ulong add = l >= step ? tmp[l - step] : 0;                                                \
      barrier(CLK_LOCAL_MEM_FENCE);                                                             \
      tmp[l] += add;                                                                            \
      barrier(CLK_LOCAL_MEM_FENCE);                                                             \
    }                                                                                           \
    if (i < n) out[i] = tmp[l] - own;                                                           \
    if (l == size - 1) block_sum[get_group_id(0)] = tmp[l];                                     \
  }
BC_SCAN_BLOCKS(scan_blocks_uint, uint)
BC_SCAN_BLOCKS(scan_blocks_ulong, ulong)

__kernel void add_block_offsets(__global ulong* data, uint n, __global const ulong* block_offset)
{
  uint i = get_global_id(0);
  if (i < n) data[i] += block_offset[get_group_id(0)];
}

/* The render kernel's 32-bit offsets (tiles + 1 of them), the fill cursors, and summary[0..2]:
 * the total (low, high 32 bits) and the longest list. summary starts zeroed. */
__kernel void finish_offsets(__global const ulong* scanned, __global const uint* tile_count, uint tiles,
                             __global uint* offsets, __global uint* cursor, __global uint* summary)
{
  uint t = get_global_id(0);
  if (t >= tiles) return;
  offsets[t] = (uint)scanned[t];
  cursor[t] = (uint)scanned[t];
  atomic_max(&summary[2], tile_count[t]);
  if (t == tiles - 1) {
    ulong total = scanned[t] + tile_count[t];
    offsets[tiles] = (uint)total;
    summary[0] = (uint)total;
    summary[1] = (uint)(total >> 32);
  }
}

/* One work-item per node: its index into every tile it covers, at an atomic cursor. */
__kernel void bin_fill(__constant RenderParams* params, uint count, __global const int4* tile_rect,
                       __global uint* cursor, __global uint* tile_nodes)
{
  uint n = get_global_id(0);
  if (n >= count) return;
  int4 r = tile_rect[n];
  for (int ty = r.z; ty <= r.w; ++ty)
    for (int tx = r.x; tx <= r.y; ++tx) tile_nodes[atomic_inc(&cursor[ty * params->tiles_x + tx])] = n;
}

static inline int node_before(__global const float* key, uint a, uint b)
{
  return key[a] < key[b] || (key[a] == key[b] && a < b);
}

/* One work-item per tile: heap sort of its list by (depth key, node index), a total order,
 * so the list no longer depends on the order the atomics ran in. O(n log n) in place: a
 * tile with any number of entries sorts without extra memory. */
__kernel void bin_sort(__global const uint* offsets, uint tiles, __global const float* key, __global uint* tile_nodes)
{
  uint t = get_global_id(0);
  if (t >= tiles) return;
  __global uint* a = tile_nodes + offsets[t];
  uint n = offsets[t + 1] - offsets[t];
  if (n < 2) return;
  /* short lists (most of them): insertion sort */
  if (n <= 16) {
    for (uint i = 1; i < n; ++i) {
      uint v = a[i], k = i;
      while (k > 0 && node_before(key, v, a[k - 1])) {
        a[k] = a[k - 1];
        --k;
      }
      a[k] = v;
    }
    return;
  }
  for (uint start = n / 2; start-- > 0;) { /* heapify: sift each parent down */
    uint root = start, v = a[root];
    for (uint child; (child = 2 * root + 1) < n; root = child) {
      if (child + 1 < n && node_before(key, a[child], a[child + 1])) ++child;
      if (!node_before(key, v, a[child])) break;
      a[root] = a[child];
    }
    a[root] = v;
  }
  for (uint end = n - 1; end > 0; --end) { /* move the largest to the end, sift the rest */
    uint v = a[end];
    a[end] = a[0];
    uint root = 0;
    for (uint child; (child = 2 * root + 1) < end; root = child) {
      if (child + 1 < end && node_before(key, a[child], a[child + 1])) ++child;
      if (!node_before(key, v, a[child])) break;
      a[root] = a[child];
    }
    a[root] = v;
  }
}
