/* Per-particle normalised volumes for the `sph` field mode, one work-item per particle. */
#include "device_compat.h"
#include "shared_types.h"
typedef Node NodeT;
#include "field_kernels.h"
#include "particle_density.h"

__kernel void particle_volumes(__constant RenderParams* params, __global const float4* positions,
                               __global const uint* cell_start, __global const uint* sorted, ParticleGrid grid,
                               uint count, __global float* strength)
{
  uint i = get_global_id(0);
  if (i >= count) return;
  strength[i] = 1 / particle_kernel_sum(params, grid, positions, cell_start, sorted, i);
}
