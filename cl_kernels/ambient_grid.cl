/* The ambient grid of render.k_largest, built on the device (host side: render/ambient_grid.cpp):
 * count each cell's nodes, prefix-sum the counts, fill the cell lists, order each list (K
 * largest first) and flag the cells over K, prefix-sum the flags into corner slots, and
 * sample the remaining nodes' field at the flagged cells' corners. No capacity limits: every
 * list is as long as its cell needs. The math is ambient_field.h's. */
#include "device_compat.h"
#include "shared_types.h"
typedef Node NodeT;
#include "field_kernels.h"
#include "ray_math.h"
#include "ambient_field.h"

__kernel void ambient_count(__constant AmbientGridInfo* grid, __global const Node* nodes, uint node_count,
                            __global uint* cell_count)
{
  uint n = get_global_id(0);
  if (n >= node_count) return;
  int lo[3], hi[3];
  ambient_node_cell_range(grid, &nodes[n], lo, hi);
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x)
        if (ambient_node_meets_cell(grid, &nodes[n], x, y, z)) atomic_inc(&cell_count[ambient_cell_index(grid, x, y, z)]);
}

/* The largest cell count: the most nodes whose supports meet one cell. */
__kernel void ambient_max_count(__global const uint* cell_count, uint cells, __global uint* result)
{
  uint c = get_global_id(0);
  if (c < cells) atomic_max(result, cell_count[c]);
}

/* Exclusive prefix sum in three passes: each work-item scans a chunk in place and writes
 * its total, one work-item scans the totals, then each chunk adds its offset. */
__kernel void scan_chunks(__global uint* data, uint n, uint chunk, __global uint* chunk_total)
{
  uint w = get_global_id(0);
  uint begin = w * chunk;
  if (begin >= n) return;
  uint end = min(n, begin + chunk), sum = 0;
  for (uint i = begin; i < end; ++i) {
    uint v = data[i];
    data[i] = sum;
    sum += v;
  }
  chunk_total[w] = sum;
}

__kernel void scan_totals(__global uint* chunk_total, uint chunks)
{
  if (get_global_id(0) != 0) return;
  uint sum = 0;
  for (uint w = 0; w < chunks; ++w) {
    uint v = chunk_total[w];
    chunk_total[w] = sum;
    sum += v;
  }
}

__kernel void scan_add(__global uint* data, uint n, uint chunk, __global const uint* chunk_total)
{
  uint w = get_global_id(0);
  uint begin = w * chunk;
  if (begin >= n) return;
  uint end = min(n, begin + chunk), add = chunk_total[w];
  for (uint i = begin; i < end; ++i) data[i] += add;
}

/* cursor starts as a copy of the cell offsets. */
__kernel void ambient_fill(__constant AmbientGridInfo* grid, __global const Node* nodes, uint node_count,
                           __global uint* cursor, __global uint* cell_nodes)
{
  uint n = get_global_id(0);
  if (n >= node_count) return;
  int lo[3], hi[3];
  ambient_node_cell_range(grid, &nodes[n], lo, hi);
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x)
        if (ambient_node_meets_cell(grid, &nodes[n], x, y, z))
          cell_nodes[atomic_inc(&cursor[ambient_cell_index(grid, x, y, z)])] = n;
}

__kernel void ambient_select(__constant RenderParams* params, __constant AmbientGridInfo* grid,
                             __global const Node* nodes, __global const uint* cell_offset, __global uint* cell_nodes,
                             __global uint* over_k)
{
  uint c = get_global_id(0);
  uint cells = (uint)(grid->nx * grid->ny * grid->nz);
  if (c >= cells) return;
  int x = (int)(c % (uint)grid->nx), y = (int)((c / (uint)grid->nx) % (uint)grid->ny),
      z = (int)(c / ((uint)grid->nx * (uint)grid->ny));
  uint begin = cell_offset[c];
  over_k[c] = (uint)ambient_select_cell(params, grid, nodes, cell_nodes + begin, cell_offset[c + 1] - begin, x, y, z);
}

/* cell_slot holds the scanned flags on entry (and the over-K flags in over_k); on exit the
 * slot of each cell over K, BC_AMBIENT_NO_SLOT elsewhere. */
__kernel void ambient_corners(__constant RenderParams* params, __constant AmbientGridInfo* grid,
                              __global const Node* nodes, __global const uint* cell_offset,
                              __global const uint* cell_nodes, __global const uint* over_k, __global uint* cell_slot,
                              __global float* corners)
{
  uint c = get_global_id(0);
  uint cells = (uint)(grid->nx * grid->ny * grid->nz);
  if (c >= cells) return;
  if (!over_k[c]) {
    cell_slot[c] = BC_AMBIENT_NO_SLOT;
    return;
  }
  int x = (int)(c % (uint)grid->nx), y = (int)((c / (uint)grid->nx) % (uint)grid->ny),
      z = (int)(c / ((uint)grid->nx * (uint)grid->ny));
  uint slot = cell_slot[c], begin = cell_offset[c];
  ambient_corner_values(params, grid, nodes, cell_nodes + begin, cell_offset[c + 1] - begin, x, y, z,
                        corners + 8 * (size_t)slot);
}
