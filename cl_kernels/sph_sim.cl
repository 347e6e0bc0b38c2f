/* The SPH tank (host/sim/sph_tank.h): the uniform-grid neighbour search (count, scan, fill,
 * per-cell sort) over wall and fluid particles, then density, forces and integration of the
 * fluid ones (indices boundary .. count - 1), and the render nodes. One work-item per particle
 * (or cell); the math is in sph_sim_kernels.h. BC_SCAN_WG: the scan's work-group. */
#include "device_compat.h"
#include "shared_types.h"
#include "sph_sim_kernels.h"

/* Cell of each particle, and its rank among the cell's particles (atomic, so in no fixed
 * order: sph_sort_cells restores the index order). */
__kernel void sph_count_cells(SphParams p, __global const float4* pos, __global uint* cell_count,
                              __global uint* cell_of, __global uint* rank)
{
  uint i = get_global_id(0);
  if (i >= p.count) return;
  uint c = sph_cell_of(p, pos[i]);
  cell_of[i] = c;
  rank[i] = atomic_inc(&cell_count[c]);
}

/* Exclusive prefix sum of the cell counts into cell_start[0 .. cells] (cell_start[cells] =
 * particles), one work-group: each work-item scans a contiguous chunk, the chunk totals are
 * scanned in local memory. */
__kernel __attribute__((reqd_work_group_size(BC_SCAN_WG, 1, 1))) void sph_scan_cells(
    __global const uint* cell_count, __global uint* cell_start, uint cells)
{
  __local uint totals[BC_SCAN_WG];
  uint l = get_local_id(0);
  uint chunk = (cells + BC_SCAN_WG - 1) / BC_SCAN_WG;
  uint begin = min(l * chunk, cells), end = min(begin + chunk, cells);
  uint sum = 0;
  for (uint c = begin; c < end; ++c) sum += cell_count[c];
  totals[l] = sum;
  barrier(CLK_LOCAL_MEM_FENCE);
  /* Hillis-Steele inclusive scan of the totals. */
  for (uint offset = 1; offset < BC_SCAN_WG; offset <<= 1) {
    uint add = l >= offset ? totals[l - offset] : 0;
    barrier(CLK_LOCAL_MEM_FENCE);
    totals[l] += add;
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  uint run = totals[l] - sum;
  for (uint c = begin; c < end; ++c) {
    cell_start[c] = run;
    run += cell_count[c];
  }
  if (l == BC_SCAN_WG - 1) cell_start[cells] = totals[l];
}

__kernel void sph_fill_cells(SphParams p, __global const uint* cell_of, __global const uint* rank,
                             __global const uint* cell_start, __global uint* sorted)
{
  uint i = get_global_id(0);
  if (i >= p.count) return;
  sorted[cell_start[cell_of[i]] + rank[i]] = i;
}

/* Insertion sort of each cell's particles by index: the neighbour sums then run in one
 * fixed order, so a run is reproducible (cells hold a handful of particles). */
__kernel void sph_sort_cells(__global const uint* cell_start, __global uint* sorted, uint cells)
{
  uint c = get_global_id(0);
  if (c >= cells) return;
  uint begin = cell_start[c], end = cell_start[c + 1];
  for (uint k = begin + 1; k < end; ++k) {
    uint v = sorted[k];
    uint m = k;
    while (m > begin && sorted[m - 1] > v) {
      sorted[m] = sorted[m - 1];
      --m;
    }
    sorted[m] = v;
  }
}

__kernel void sph_density(SphParams p, __global const float4* pos, __global const uint* cell_start,
                          __global const uint* sorted, __global float* density)
{
  uint i = p.boundary + get_global_id(0);
  if (i >= p.count) return;
  density[i] = sph_density_grid(p, pos, cell_start, sorted, i);
}

/* Accelerations (xyz) and the free-surface indicator |colour gradient| h (w), and the
 * largest |v| and |a| (as float bits: atomic_max orders non-negative floats, and NaN
 * above infinity) for the host's choice of the sub-step. */
__kernel void sph_forces(SphParams p, __global const float4* pos, __global const float4* vel,
                         __global const float* density, __global const uint* cell_start,
                         __global const uint* sorted, __global float4* accel, __global uint* max_bits)
{
  uint i = p.boundary + get_global_id(0);
  if (i >= p.count) return;
  float a[3], surface;
  sph_acceleration_grid(p, pos, vel, density, cell_start, sorted, i, a, &surface);
  accel[i] = (float4)(a[0], a[1], a[2], surface);
  float4 v = vel[i];
  float speed = sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  float amag = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  atomic_max(&max_bits[0], as_uint(fabs(speed)));
  atomic_max(&max_bits[1], as_uint(fabs(amag)));
}

__kernel void sph_integrate(SphParams p, float dt, __global float4* pos, __global float4* vel,
                            __global const float4* accel)
{
  uint i = p.boundary + get_global_id(0);
  if (i >= p.count) return;
  float4 x4 = pos[i], v4 = vel[i], a4 = accel[i];
  float x[3] = {x4.x, x4.y, x4.z}, v[3] = {v4.x, v4.y, v4.z}, a[3] = {a4.x, a4.y, a4.z};
  sph_integrate_particle(p, dt, x, v, a);
  pos[i] = (float4)(x[0], x[1], x[2], 0);
  vel[i] = (float4)(v[0], v[1], v[2], 0);
}

/* World-space render nodes: (x, y, z, R) and (s, 0, 0, 0); the renderer fills the hull
 * fields and makes them camera-relative. */
__kernel void sph_write_nodes(uint boundary, uint fluid, __global const float4* pos, float radius, float strength,
                              __global Node* nodes)
{
  uint i = get_global_id(0);
  if (i >= fluid) return;
  float4 x = pos[boundary + i];
  Node n;
  n.centre_radius = (float4)(x.x, x.y, x.z, radius);
  n.strength_hull = (float4)(strength, 0, 0, 0);
  nodes[i] = n;
}
