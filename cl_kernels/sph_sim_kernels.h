/* The SPH fluid of Müller, Charypar & Gross 2003 ("Particle-Based Fluid Simulation for
 * Interactive Applications", SCA): their three kernels, the equation of state, the
 * per-pair forces, the uniform-grid neighbour loops and the tank: wall particles (layers of
 * the rest lattice behind the floor and the four sides, at rest, zero pressure) and, as a safety
 * net, a clamp that reflects a particle which crosses a wall plane anyway.
 * Compiled as OpenCL C (sph_sim.cl) and as C++ (host/sim/sph_math_cpu.h), so the host test
 * checks the device against the very same arithmetic. docs/simulation.md. No include guard. */

/* Everything a pass needs, passed by value (32-bit scalars only: the host's copy is laid out
 * byte for byte as the device's; static_asserts in host/sim/sph_tank.cpp). */
typedef struct {
  real h, h2;             /* support radius h and h^2 (m) */
  real poly6_coef;        /* 315 / (64 pi h^9) */
  real spiky_coef;        /* 45 / (pi h^6): -|grad W_spiky| = spiky_coef (h - r)^2 */
  real viscosity_coef;    /* 45 / (pi h^6): lap W_viscosity = viscosity_coef (h - r) */
  real mass;              /* m (kg) */
  real rest_density;      /* rho0 (kg/m^3) */
  real stiffness;         /* k (m^2/s^2) */
  real viscosity;         /* mu (Pa s) */
  real gx, gy, gz;        /* gravity (m/s^2) */
  real tank_x, tank_y, tank_z; /* the tank [0, tank] (m) */
  real restitution;       /* normal velocity kept at a wall hit */
  real friction;          /* share of tangential velocity lost at a wall hit */
  int nx, ny, nz;         /* grid cells of size h over the tank */
  uint boundary;          /* wall particles, at indices [0, boundary) */
  uint count;             /* wall plus fluid particles; fluid at [boundary, count) */
} SphParams;

/* W_poly6(r) = 315 / (64 pi h^9) (h^2 - r^2)^3, from r^2. */
BC_FN real sph_poly6(SphParams p, real r2)
{
  if (r2 >= p.h2) return 0;
  real u = p.h2 - r2;
  return p.poly6_coef * u * u * u;
}

/* grad W_poly6(r_vec) = g r_vec with g = -6 * 315 / (64 pi h^9) (h^2 - r^2)^2 (the colour field's gradient). */
BC_FN real sph_poly6_gradient_scale(SphParams p, real r2)
{
  if (r2 >= p.h2) return 0;
  real u = p.h2 - r2;
  return -6 * p.poly6_coef * u * u;
}

/* grad W_spiky(r_vec) = g r_vec with g = -45 / (pi h^6) (h - r)^2 / r; 0 at r = 0 (no direction). */
BC_FN real sph_spiky_gradient_scale(SphParams p, real r)
{
  if (r >= p.h || r <= 0) return 0;
  real u = p.h - r;
  return -p.spiky_coef * u * u / r;
}

/* lap W_viscosity(r) = 45 / (pi h^6) (h - r). */
BC_FN real sph_viscosity_laplacian(SphParams p, real r)
{
  if (r >= p.h) return 0;
  return p.viscosity_coef * (p.h - r);
}

/* The equation of state p = k (rho - rho0), clamped at 0: no tension, so particles at the
 * free surface (rho < rho0 there because their support is cut off) do not clump. */
BC_FN real sph_pressure(SphParams p, real rho)
{
  return fmax(p.stiffness * (rho - p.rest_density), (real)0);
}

/* The grid: cells of size h over [0, tank]; positions are clamped into it, so the wall
 * particles behind the walls (less than h out) land in the border cells, where every fluid
 * particle within h of them looks. */
BC_FN int sph_cell_coord(SphParams p, real x, int n)
{
  int c = (int)floor(x / p.h);
  return c < 0 ? 0 : (c >= n ? n - 1 : c);
}

BC_FN uint sph_cell_of(SphParams p, real4 x)
{
  int cx = sph_cell_coord(p, x.x, p.nx), cy = sph_cell_coord(p, x.y, p.ny), cz = sph_cell_coord(p, x.z, p.nz);
  return (uint)((cz * p.ny + cy) * p.nx + cx);
}

/* rho_i = sum_j m W_poly6(|x_i - x_j|) over the 27 cells around x_i, j = i and the wall
 * particles included (they continue the fluid's rest lattice behind the walls, so a fluid
 * lattice at rest has rho0 up to the walls and into the corners). cell_start[c] ..
 * cell_start[c + 1] index `sorted` for cell c. */
BC_FN real sph_density_grid(SphParams p, BC_GLOBAL const real4* pos, BC_GLOBAL const uint* cell_start,
                            BC_GLOBAL const uint* sorted, uint i)
{
  real4 xi = pos[i];
  int cx = sph_cell_coord(p, xi.x, p.nx), cy = sph_cell_coord(p, xi.y, p.ny), cz = sph_cell_coord(p, xi.z, p.nz);
  real sum = 0;
  for (int z = cz - 1; z <= cz + 1; ++z)
    for (int y = cy - 1; y <= cy + 1; ++y)
      for (int x = cx - 1; x <= cx + 1; ++x) {
        if (x < 0 || y < 0 || z < 0 || x >= p.nx || y >= p.ny || z >= p.nz) continue;
        uint c = (uint)((z * p.ny + y) * p.nx + x);
        for (uint k = cell_start[c]; k < cell_start[c + 1]; ++k) {
          real4 xj = pos[sorted[k]];
          real dx = xi.x - xj.x, dy = xi.y - xj.y, dz = xi.z - xj.z;
          sum += sph_poly6(p, dx * dx + dy * dy + dz * dz);
        }
      }
  return p.mass * sum;
}

/* Acceleration and colour-field gradient of particle i from particle j (r_vec = x_i - x_j):
 *   pressure   -m (p_i + p_j) / (2 rho_i rho_j) grad W_spiky       (Müller eq. 10, / rho_i)
 *   viscosity   mu m (v_j - v_i) / (rho_i rho_j) lap W_viscosity    (eq. 14, / rho_i)
 *   colour      m / rho_j grad W_poly6                               (eq. 15, the surface normal)
 * accumulated into acc (xyz) and colour (xyz). */
BC_FN void sph_pair_terms(SphParams p, real4 xi, real4 vi, real rho_i, real p_i, real4 xj, real4 vj, real rho_j,
                          real p_j, real* acc, real* colour)
{
  real dx = xi.x - xj.x, dy = xi.y - xj.y, dz = xi.z - xj.z;
  real r2 = dx * dx + dy * dy + dz * dz;
  if (r2 >= p.h2) return;
  real r = sqrt(r2);
  real fp = -p.mass * (p_i + p_j) / (2 * rho_i * rho_j) * sph_spiky_gradient_scale(p, r);
  real fv = p.viscosity * p.mass / (rho_i * rho_j) * sph_viscosity_laplacian(p, r);
  real fc = p.mass / rho_j * sph_poly6_gradient_scale(p, r2);
  acc[0] += fp * dx + fv * (vj.x - vi.x);
  acc[1] += fp * dy + fv * (vj.y - vi.y);
  acc[2] += fp * dz + fv * (vj.z - vi.z);
  colour[0] += fc * dx;
  colour[1] += fc * dy;
  colour[2] += fc * dz;
}

/* Fluid particle i's acceleration (gravity included) over the 27 cells around it, and
 * |colour gradient| h (about 1 on a flat free surface, small a spacing below it and at walls,
 * whose particles count as fluid). */
BC_FN void sph_acceleration_grid(SphParams p, BC_GLOBAL const real4* pos, BC_GLOBAL const real4* vel,
                                 BC_GLOBAL const real* density, BC_GLOBAL const uint* cell_start,
                                 BC_GLOBAL const uint* sorted, uint i, real* acc, real* surface)
{
  real4 xi = pos[i], vi = vel[i];
  real rho_i = density[i], p_i = sph_pressure(p, rho_i);
  real colour[3] = {0, 0, 0};
  acc[0] = p.gx;
  acc[1] = p.gy;
  acc[2] = p.gz;
  int cx = sph_cell_coord(p, xi.x, p.nx), cy = sph_cell_coord(p, xi.y, p.ny), cz = sph_cell_coord(p, xi.z, p.nz);
  for (int z = cz - 1; z <= cz + 1; ++z)
    for (int y = cy - 1; y <= cy + 1; ++y)
      for (int x = cx - 1; x <= cx + 1; ++x) {
        if (x < 0 || y < 0 || z < 0 || x >= p.nx || y >= p.ny || z >= p.nz) continue;
        uint c = (uint)((z * p.ny + y) * p.nx + x);
        for (uint k = cell_start[c]; k < cell_start[c + 1]; ++k) {
          uint j = sorted[k];
          if (j == i) continue;
          if (j < p.boundary) /* a wall particle: fluid at rest, rho0 and zero pressure (mirroring
                                 p_i instead pumps energy into the fluid: it never settles) */
            sph_pair_terms(p, xi, vi, rho_i, p_i, pos[j], vel[j], p.rest_density, 0, acc, colour);
          else
            sph_pair_terms(p, xi, vi, rho_i, p_i, pos[j], vel[j], density[j], sph_pressure(p, density[j]), acc, colour);
        }
      }
  *surface = sqrt(colour[0] * colour[0] + colour[1] * colour[1] + colour[2] * colour[2]) * p.h;
}

/* A wall crossing along one axis (the wall particles repel first; this is the net behind
 * them, and the lid): the particle is put back on the wall plane; its normal velocity, when it
 * points outwards, is reversed and scaled by the restitution. Returns whether it hit. */
BC_FN int sph_wall_clamp(real lo, real hi, real* x, real* v, real restitution)
{
  if (*x < lo) {
    *x = lo;
    if (*v < 0) *v = -restitution * *v;
    return 1;
  }
  if (*x > hi) {
    *x = hi;
    if (*v > 0) *v = -restitution * *v;
    return 1;
  }
  return 0;
}

/* Semi-implicit Euler (v first, then x with the new v), then the wall planes; the tangential
 * velocity of a particle that crossed one loses the friction share. x, v, a: xyz. */
BC_FN void sph_integrate_particle(SphParams p, real dt, real* x, real* v, const real* a)
{
  real lim[3] = {p.tank_x, p.tank_y, p.tank_z};
  int hit[3];
  for (int k = 0; k < 3; ++k) {
    v[k] += a[k] * dt;
    x[k] += v[k] * dt;
    hit[k] = sph_wall_clamp(0, lim[k], &x[k], &v[k], p.restitution);
  }
  real keep = 1 - p.friction;
  for (int k = 0; k < 3; ++k)
    if (hit[k])
      for (int t = 0; t < 3; ++t)
        if (t != k) v[t] *= keep;
}
