/* The SPH kernel sum at a particle, sum_j k(|x_i - x_j|^2 / R^2) over a uniform grid of
 * cell size R (the support), j = i included. Its inverse is the particle's normalised
 * volume in the `sph` field mode: F(x) = sum_i k(|x - x_i|^2/R^2) / sum_j k(|x_i - x_j|^2/R^2),
 * splashsurf's level set (the kernel's normalisation cancels).
 * Compiled as OpenCL C (sph_volumes.cl) and as C++ (host reference). No include guard. */

typedef struct {
  real ox, oy, oz;  /* grid origin */
  real cell;        /* cell size = support radius */
  int nx, ny, nz;
  real inv_r2;
} ParticleGrid;

BC_FN real particle_kernel_sum(BC_CONSTANT const RenderParams* p, ParticleGrid g, BC_GLOBAL const real4* pos,
                               BC_GLOBAL const uint* cell_start, BC_GLOBAL const uint* sorted, uint i)
{
  real4 xi = pos[i];
  int cx = (int)floor((xi.x - g.ox) / g.cell), cy = (int)floor((xi.y - g.oy) / g.cell),
      cz = (int)floor((xi.z - g.oz) / g.cell);
  real sum = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        int x = cx + dx, y = cy + dy, z = cz + dz;
        if (x < 0 || y < 0 || z < 0 || x >= g.nx || y >= g.ny || z >= g.nz) continue;
        uint c = (uint)((z * g.ny + y) * g.nx + x);
        for (uint k = cell_start[c]; k < cell_start[c + 1]; ++k) {
          real4 xj = pos[sorted[k]];
          real ddx = xj.x - xi.x, ddy = xj.y - xi.y, ddz = xj.z - xi.z;
          sum += kernel_value(p, (ddx * ddx + ddy * ddy + ddz * ddz) * g.inv_r2);
        }
      }
  return sum;
}
