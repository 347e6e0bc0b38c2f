/* render.k_largest, the poster's approximation: each cell of a uniform grid over the nodes'
 * supports sums the K nodes with the largest contribution to it exactly, and takes the
 * remaining nodes' field from their values at the cell's 8 corners, trilinearly interpolated
 * (the "ambient field"). The corner values are per cell, so the ambient part is exactly the
 * rest of that cell's nodes; across a cell face the approximate field may jump, and a ray
 * that crosses a jump through T hits the face.
 *
 * The grid build (ambient_grid.cl and the host's copy in render/ambient_grid.cpp) and the
 * per-ray search (render_ambient.cl and the host reference) both use the functions below.
 * Sum mode only (the `sph` mode renders as sum; ratio is refused by the scene check).
 * Included after ray_math.h (RayNode, node_bound, accum_point, accum_gradient).
 * No include guard: the C++ side includes it once per precision namespace.
 *
 * Grid arrays (all camera-relative, like the nodes):
 *   cell_offset[c] .. cell_offset[c+1]: cell c's slice of cell_nodes, every node whose
 *     support meets the cell; after the select pass its first min(count, K) entries are the
 *     K largest (by the node's largest contribution anywhere in the cell), the rest follow
 *     in index order.
 *   cell_slot[c]: BC_AMBIENT_NO_SLOT when the cell has <= K nodes (no ambient part), else
 *     the index of its 8 corner values in `corners` (corner k = x + 2y + 4z). */

#ifndef BC_AMBIENT_CAPACITY
#define BC_AMBIENT_CAPACITY 64 /* the largest K: exact nodes a ray keeps per cell */
#endif
#define BC_AMBIENT_NO_SLOT 0xffffffffu

BC_FN int ambient_clamp_index(int v, int n) { return v < 0 ? 0 : (v >= n ? n - 1 : v); }

BC_FN real ambient_cell_side(BC_CONSTANT const AmbientGridInfo* g) { return (real)g->origin_cell.w; }

BC_FN uint ambient_cell_index(BC_CONSTANT const AmbientGridInfo* g, int x, int y, int z)
{
  return (uint)((z * g->ny + y) * g->nx + x);
}

/* The cell's lowest corner. */
BC_FN vec3r ambient_cell_low(BC_CONSTANT const AmbientGridInfo* g, int x, int y, int z)
{
  real h = ambient_cell_side(g);
  return make_vec3r((real)g->origin_cell.x + (real)x * h, (real)g->origin_cell.y + (real)y * h,
                    (real)g->origin_cell.z + (real)z * h);
}

/* The range of cells the node's support box covers (clamped to the grid). */
BC_FN void ambient_node_cell_range(BC_CONSTANT const AmbientGridInfo* g, BC_GLOBAL const NodeT* n, int* lo, int* hi)
{
  real h = ambient_cell_side(g), r = n->centre_radius.w;
  real c[3] = {n->centre_radius.x - (real)g->origin_cell.x, n->centre_radius.y - (real)g->origin_cell.y,
               n->centre_radius.z - (real)g->origin_cell.z};
  int dims[3] = {g->nx, g->ny, g->nz};
  for (int a = 0; a < 3; ++a) {
    lo[a] = ambient_clamp_index((int)floor((c[a] - r) / h), dims[a]);
    hi[a] = ambient_clamp_index((int)floor((c[a] + r) / h), dims[a]);
  }
}

/* q at the point of the cell nearest the node's centre: below 1 iff the support meets the cell. */
BC_FN real ambient_node_cell_qmin(BC_CONSTANT const AmbientGridInfo* g, BC_GLOBAL const NodeT* n, int x, int y, int z)
{
  real h = ambient_cell_side(g);
  vec3r lo = ambient_cell_low(g, x, y, z);
  real c[3] = {n->centre_radius.x, n->centre_radius.y, n->centre_radius.z};
  real l[3] = {lo.x, lo.y, lo.z};
  real d2 = 0;
  for (int a = 0; a < 3; ++a) {
    real d = c[a] < l[a] ? l[a] - c[a] : (c[a] > l[a] + h ? c[a] - l[a] - h : 0);
    d2 += d * d;
  }
  return d2 * n->strength_hull.w;
}

BC_FN int ambient_node_meets_cell(BC_CONSTANT const AmbientGridInfo* g, BC_GLOBAL const NodeT* n, int x, int y, int z)
{
  return ambient_node_cell_qmin(g, n, x, y, z) < 1;
}

/* The node's largest |contribution| anywhere in the cell: the rank of the K largest. */
BC_FN real ambient_node_score(BC_CONSTANT const RenderParams* p, BC_CONSTANT const AmbientGridInfo* g,
                              BC_GLOBAL const NodeT* n, int x, int y, int z)
{
  return fabs((real)n->strength_hull.x) * kernel_value(p, ambient_node_cell_qmin(g, n, x, y, z));
}

BC_FN real ambient_node_value(BC_CONSTANT const RenderParams* p, BC_GLOBAL const NodeT* n, vec3r x)
{
  vec3r d = x - node_centre(n);
  return (real)n->strength_hull.x * kernel_value(p, dot_xyz(d, d) * n->strength_hull.w);
}

/* Orders cell (x, y, z)'s slice: the K largest first (largest first, ties by index), then
 * the rest by index, so the grid does not depend on the order the fill pass wrote it in.
 * Returns 1 when the cell has more than K nodes (it needs corner values). */
BC_FN int ambient_select_cell(BC_CONSTANT const RenderParams* p, BC_CONSTANT const AmbientGridInfo* g,
                              BC_GLOBAL const NodeT* nodes, BC_GLOBAL uint* slice, uint count, int x, int y, int z)
{
  for (uint i = 1; i < count; ++i) { /* by index: insertion sort, slices are short */
    uint v = slice[i];
    uint k = i;
    while (k > 0 && slice[k - 1] > v) {
      slice[k] = slice[k - 1];
      --k;
    }
    slice[k] = v;
  }
  uint K = (uint)g->k_largest;
  if (count <= K) return 0;
  if (K == 0) return 1; /* all ambient */
  uint best[BC_AMBIENT_CAPACITY];
  real best_score[BC_AMBIENT_CAPACITY];
  uint nb = 0;
  for (uint i = 0; i < count; ++i) { /* index order, so a strict > keeps the lower index on ties */
    real s = ambient_node_score(p, g, &nodes[slice[i]], x, y, z);
    if (nb == K && !(s > best_score[K - 1])) continue;
    uint k = nb < K ? nb++ : K - 1;
    while (k > 0 && s > best_score[k - 1]) {
      best[k] = best[k - 1];
      best_score[k] = best_score[k - 1];
      --k;
    }
    best[k] = slice[i];
    best_score[k] = s;
  }
  /* The chosen ones by index, to skip them while the rest move to the back in index order
   * (from the end: the write position never passes the read position). */
  uint chosen[BC_AMBIENT_CAPACITY];
  for (uint i = 0; i < K; ++i) {
    uint v = best[i];
    uint k = i;
    while (k > 0 && chosen[k - 1] > v) {
      chosen[k] = chosen[k - 1];
      --k;
    }
    chosen[k] = v;
  }
  int c = (int)K - 1;
  uint w = count;
  for (uint i = count; i-- > 0;) {
    uint v = slice[i];
    if (c >= 0 && chosen[c] == v) {
      --c;
      continue;
    }
    slice[--w] = v;
  }
  for (uint i = 0; i < K; ++i) slice[i] = best[i];
  return 1;
}

/* The ambient part of a selected cell at its 8 corners: the field of every node but the K largest. */
BC_FN void ambient_corner_values(BC_CONSTANT const RenderParams* p, BC_CONSTANT const AmbientGridInfo* g,
                                 BC_GLOBAL const NodeT* nodes, BC_GLOBAL const uint* slice, uint count, int x, int y,
                                 int z, BC_GLOBAL real* out)
{
  real h = ambient_cell_side(g);
  vec3r lo = ambient_cell_low(g, x, y, z);
  for (int k = 0; k < 8; ++k) {
    vec3r corner = lo + make_vec3r((real)(k & 1) * h, (real)((k >> 1) & 1) * h, (real)((k >> 2) & 1) * h);
    real sum = 0;
    for (uint i = (uint)g->k_largest; i < count; ++i) sum += ambient_node_value(p, &nodes[slice[i]], corner);
    out[k] = sum;
  }
}

/* ---- the approximate field ------------------------------------------------------------- */

/* Trilinear interpolation of corner values c at u in [0,1]^3, and its u-gradient. */
BC_FN real ambient_trilinear(const real* c, real ux, real uy, real uz, real* gx, real* gy, real* gz)
{
  real vx = 1 - ux, vy = 1 - uy, vz = 1 - uz;
  real c00 = vx * c[0] + ux * c[1], c10 = vx * c[2] + ux * c[3];
  real c01 = vx * c[4] + ux * c[5], c11 = vx * c[6] + ux * c[7];
  real c0 = vy * c00 + uy * c10, c1 = vy * c01 + uy * c11;
  *gz = c1 - c0;
  *gy = vz * (c10 - c00) + uz * (c11 - c01);
  *gx = vz * (vy * (c[1] - c[0]) + uy * (c[3] - c[2])) + uz * (vy * (c[5] - c[4]) + uy * (c[7] - c[6]));
  return vz * c0 + uz * c1;
}

/* F~ at a camera-relative point: the exact sum over its cell's K largest plus the ambient part;
 * 0 outside the grid (no support reaches there). */
BC_FN real ambient_field_value(BC_CONSTANT const RenderParams* p, BC_CONSTANT const AmbientGridInfo* g,
                               BC_GLOBAL const NodeT* nodes, BC_GLOBAL const uint* cell_offset,
                               BC_GLOBAL const uint* cell_nodes, BC_GLOBAL const uint* cell_slot,
                               BC_GLOBAL const real* corners, vec3r x)
{
  real h = ambient_cell_side(g);
  real u[3] = {(x.x - (real)g->origin_cell.x) / h, (x.y - (real)g->origin_cell.y) / h,
               (x.z - (real)g->origin_cell.z) / h};
  int dims[3] = {g->nx, g->ny, g->nz};
  int ci[3];
  for (int a = 0; a < 3; ++a) {
    if (!(u[a] >= 0 && u[a] <= (real)dims[a])) return 0;
    ci[a] = ambient_clamp_index((int)floor(u[a]), dims[a]);
  }
  uint c = ambient_cell_index(g, ci[0], ci[1], ci[2]);
  uint begin = cell_offset[c], end = cell_offset[c + 1];
  uint exact = end - begin < (uint)g->k_largest ? end - begin : (uint)g->k_largest;
  real f = 0;
  for (uint i = 0; i < exact; ++i) f += ambient_node_value(p, &nodes[cell_nodes[begin + i]], x);
  if (cell_slot[c] != BC_AMBIENT_NO_SLOT) {
    real cv[8];
    for (int k = 0; k < 8; ++k) cv[k] = corners[8 * cell_slot[c] + k];
    real gx, gy, gz;
    f += ambient_trilinear(cv, u[0] - (real)ci[0], u[1] - (real)ci[1], u[2] - (real)ci[2], &gx, &gy, &gz);
  }
  return f;
}

/* ---- one cell as a ray sees it --------------------------------------------------------- */

typedef struct {
  RayNode rec[BC_AMBIENT_CAPACITY]; /* the cell's exact nodes that meet the ray */
  uint node[BC_AMBIENT_CAPACITY];   /* their indices, for the normal */
  int count;
  int has_ambient;
  real corner[8];
  real lo[3];                       /* the cell's lowest corner */
  real inv_h;
  real dir[3];
  uint evaluations;
} AmbientRayCell;

BC_FN void ambient_ray_cell_load(BC_CONSTANT const AmbientGridInfo* g, BC_GLOBAL const NodeT* nodes,
                                 BC_GLOBAL const uint* cell_offset, BC_GLOBAL const uint* cell_nodes,
                                 BC_GLOBAL const uint* cell_slot, BC_GLOBAL const real* corners, vec3r dir, int x,
                                 int y, int z, AmbientRayCell* cell)
{
  uint c = ambient_cell_index(g, x, y, z);
  uint begin = cell_offset[c], end = cell_offset[c + 1];
  uint exact = end - begin < (uint)g->k_largest ? end - begin : (uint)g->k_largest;
  cell->count = 0;
  for (uint i = 0; i < exact; ++i) {
    RayNode r;
    real hh;
    uint n = cell_nodes[begin + i];
    if (!ray_node_make(&nodes[n], dir, 0, &r, &hh)) continue;
    cell->rec[cell->count] = r;
    cell->node[cell->count] = n;
    cell->count++;
  }
  uint slot = cell_slot[c];
  cell->has_ambient = slot != BC_AMBIENT_NO_SLOT;
  for (int k = 0; k < 8; ++k) cell->corner[k] = cell->has_ambient ? corners[8 * slot + k] : 0;
  vec3r lo = ambient_cell_low(g, x, y, z);
  cell->lo[0] = lo.x;
  cell->lo[1] = lo.y;
  cell->lo[2] = lo.z;
  cell->inv_h = 1 / ambient_cell_side(g);
  cell->dir[0] = dir.x;
  cell->dir[1] = dir.y;
  cell->dir[2] = dir.z;
}

/* The cell coordinates u in [0,1]^3 of the ray's point at t (clamped: t stays in the cell
 * up to rounding). */
BC_FN void ambient_ray_cell_u(const AmbientRayCell* cell, real t, real* u)
{
  for (int a = 0; a < 3; ++a) u[a] = clamp((t * cell->dir[a] - cell->lo[a]) * cell->inv_h, BC_REAL(0), BC_REAL(1));
}

/* g = F~(t) - T and dg/dt inside the cell. */
BC_FN void ambient_cell_field_at(BC_CONSTANT const RenderParams* p, AmbientRayCell* cell, real t, real* g, real* dg)
{
  FieldAccum a = {0, 0, 0, 0};
  cell->evaluations++;
  for (int i = 0; i < cell->count; ++i) accum_point(p, &a, cell->rec[i], t);
  if (cell->has_ambient) {
    real u[3], gu[3];
    ambient_ray_cell_u(cell, t, u);
    a.s1 += ambient_trilinear(cell->corner, u[0], u[1], u[2], &gu[0], &gu[1], &gu[2]);
    a.d1 += (gu[0] * cell->dir[0] + gu[1] * cell->dir[1] + gu[2] * cell->dir[2]) * cell->inv_h;
  }
  *g = a.s1 - p->threshold;
  *dg = a.d1;
}

/* Bounds of F~ and dF~/dt over [ta, tb] inside the cell: per exact node node_bound; the
 * trilinear part over the sub-box the segment spans is the trilinear of that sub-box's
 * corners, so its range is theirs, and each u-derivative (bilinear in the other two) is
 * bounded by its values at the sub-box's edges. Both shrink with the segment. */
BC_FN SegmentBound ambient_cell_bound(BC_CONSTANT const RenderParams* p, AmbientRayCell* cell, real ta, real tb)
{
  SegmentBound f;
  f.flo = 0;
  f.fhi = 0;
  f.dlo = 0;
  f.dhi = 0;
  f.slope_valid = 1;
  cell->evaluations++;
  BoundRounding br = bound_rounding(p);
  real weight = 0, dweight = 0;
  for (int i = 0; i < cell->count; ++i) {
    NodeBound nb = node_bound(p, cell->rec[i], ta, tb);
    f.flo += nb.klo;
    f.fhi += nb.khi;
    f.dlo += nb.dlo;
    f.dhi += nb.dhi;
    weight += nb.weight;
    dweight += nb.dweight;
  }
  /* the nodes' and the sums' rounding, as segment_bound widens them (ray_math.h) */
  const real u = BC_REAL(0.5) * BC_REAL_EPS;
  real rel = u * ((real)cell->count + 18);
  f.flo -= (u * br.value + rel) * weight;
  f.fhi += (u * br.value + rel) * weight;
  f.dlo -= (u * br.slope + rel * (br.lipschitz + 1)) * dweight;
  f.dhi += (u * br.slope + rel * (br.lipschitz + 1)) * dweight;
  if (!cell->has_ambient) return f;
  real ua[3], ub[3], lo[3], hi[3];
  ambient_ray_cell_u(cell, ta, ua);
  ambient_ray_cell_u(cell, tb, ub);
  for (int a = 0; a < 3; ++a) {
    lo[a] = fmin(ua[a], ub[a]);
    hi[a] = fmax(ua[a], ub[a]);
  }
  real vmin = BC_REAL_MAX, vmax = -BC_REAL_MAX;
  real gmin[3] = {BC_REAL_MAX, BC_REAL_MAX, BC_REAL_MAX}, gmax[3] = {-BC_REAL_MAX, -BC_REAL_MAX, -BC_REAL_MAX};
  for (int k = 0; k < 8; ++k) {
    real gu[3];
    real v = ambient_trilinear(cell->corner, (k & 1) ? hi[0] : lo[0], (k & 2) ? hi[1] : lo[1], (k & 4) ? hi[2] : lo[2],
                               &gu[0], &gu[1], &gu[2]);
    vmin = fmin(vmin, v);
    vmax = fmax(vmax, v);
    /* d/du_a does not depend on u_a, and is bilinear in the other two: its extremes over the
     * sub-box sit at these corners too. */
    for (int a = 0; a < 3; ++a) {
      gmin[a] = fmin(gmin[a], gu[a]);
      gmax[a] = fmax(gmax[a], gu[a]);
    }
  }
  f.flo += vmin;
  f.fhi += vmax;
  for (int a = 0; a < 3; ++a) {
    real s = cell->dir[a] * cell->inv_h;
    f.dlo += fmin(s * gmin[a], s * gmax[a]);
    f.dhi += fmax(s * gmin[a], s * gmax[a]);
  }
  return f;
}

/* refine_bracket, interval_search and newton_solve (root_finders.inc) over the cell's field. */
#define BC_RF_STATE AmbientRayCell
#define BC_RF_FIELD_AT ambient_cell_field_at
#define BC_RF_BOUND ambient_cell_bound
#define BC_RF_COUNT(cell) ((cell)->count)
#define BC_RF_NAME(x) ambient_##x
#include "root_finders.inc"

/* The first sign change in the cell's segment [A, B], sign s0 at A: Newton from the entry and
 * the middle, certified as in solve_cluster, else (or with the interval method) the search. */
BC_FN int ambient_solve_cell(BC_CONSTANT const RenderParams* p, AmbientRayCell* cell, real A, real B, int s0,
                             RayResult* res, real* root)
{
  int found = 0;
  if (BC_METHOD_OF(p) != BC_METHOD_INTERVAL) {
    found = ambient_newton_solve(p, cell, A, A, B, &res->iterations, root);
    if (!found) found = ambient_newton_solve(p, cell, BC_REAL(0.5) * (A + B), A, B, &res->iterations, root);
  }
  return ambient_settle_root(p, cell, A, B, s0, found, res, root);
}

/* Outward unit normal of F~ at t in the cell: the exact nodes' gradient plus the trilinear one. */
BC_FN vec3r ambient_cell_normal(BC_CONSTANT const RenderParams* p, BC_GLOBAL const NodeT* nodes,
                                const AmbientRayCell* cell, real t)
{
  vec3r dir = make_vec3r(cell->dir[0], cell->dir[1], cell->dir[2]);
  vec3r x = t * dir;
  GradientAccum a;
  a.s1 = 0;
  a.s2 = 0;
  a.g1 = make_vec3r(0, 0, 0);
  a.g2 = make_vec3r(0, 0, 0);
  for (int i = 0; i < cell->count; ++i) accum_gradient(p, &nodes[cell->node[i]], make_vec3r(0, 0, 0), x, &a);
  vec3r grad = a.g1;
  if (cell->has_ambient) {
    real u[3], gu[3];
    ambient_ray_cell_u(cell, t, u);
    ambient_trilinear(cell->corner, u[0], u[1], u[2], &gu[0], &gu[1], &gu[2]);
    grad = grad + cell->inv_h * make_vec3r(gu[0], gu[1], gu[2]);
  }
  real len = sqrt(dot_xyz(grad, grad));
  if (!(len > 0)) return -dir;
  return (-1 / len) * grad;
}

/* The first sign change of F~ - T along t·dir, t > 0: the cells the ray crosses, front to back
 * (3-D DDA). Outside the grid F~ = 0 < T. */
BC_FN RayResult ambient_trace_ray(BC_CONSTANT const RenderParams* p, BC_CONSTANT const AmbientGridInfo* g,
                                  BC_GLOBAL const NodeT* nodes, BC_GLOBAL const uint* cell_offset,
                                  BC_GLOBAL const uint* cell_nodes, BC_GLOBAL const uint* cell_slot,
                                  BC_GLOBAL const real* corners, vec3r dir)
{
  RayResult res = ray_result_miss();
  real h = ambient_cell_side(g);
  real o[3] = {(real)g->origin_cell.x, (real)g->origin_cell.y, (real)g->origin_cell.z};
  real d[3] = {dir.x, dir.y, dir.z};
  int dims[3] = {g->nx, g->ny, g->nz};
  /* the ray's span inside the grid box (slabs) */
  real t_in = 0, t_out = BC_REAL_MAX;
  for (int a = 0; a < 3; ++a) {
    real lo = o[a], hi = o[a] + (real)dims[a] * h;
    if (d[a] == 0) {
      if (!(lo <= 0 && 0 <= hi)) return res;
      continue;
    }
    real t0 = lo / d[a], t1 = hi / d[a];
    t_in = fmax(t_in, fmin(t0, t1));
    t_out = fmin(t_out, fmax(t0, t1));
  }
  if (!(t_in < t_out)) return res;
  /* the first cell, and each axis' next boundary crossing */
  int ci[3], step[3];
  real t_next[3], t_delta[3];
  for (int a = 0; a < 3; ++a) {
    ci[a] = ambient_clamp_index((int)floor((t_in * d[a] - o[a]) / h), dims[a]);
    step[a] = d[a] > 0 ? 1 : -1;
    if (d[a] == 0) {
      t_next[a] = BC_REAL_MAX;
      t_delta[a] = BC_REAL_MAX;
    } else {
      real boundary = o[a] + (real)(ci[a] + (d[a] > 0 ? 1 : 0)) * h;
      t_next[a] = boundary / d[a];
      t_delta[a] = h / fabs(d[a]);
    }
  }
  AmbientRayCell cell;
  cell.evaluations = 0;
  uint evaluations = 0;
  int sign = -1;
  real ta = t_in, root = 0;
  int r = BC_SEARCH_NONE, loaded_first = 0;
  if (t_in <= 0) { /* the camera is inside the grid: is it inside the surface? */
    ambient_ray_cell_load(g, nodes, cell_offset, cell_nodes, cell_slot, corners, dir, ci[0], ci[1], ci[2], &cell);
    real g0, dg0;
    ambient_cell_field_at(p, &cell, 0, &g0, &dg0);
    sign = field_sign(g0);
    loaded_first = 1;
  }
  int max_steps = dims[0] + dims[1] + dims[2] + 3; /* a ray crosses at most this many cells */
  for (int s = 0; s < max_steps && ta < t_out; ++s) {
    int axis = t_next[0] <= t_next[1] ? (t_next[0] <= t_next[2] ? 0 : 2) : (t_next[1] <= t_next[2] ? 1 : 2);
    real tb = fmin(t_next[axis], t_out);
    uint c = ambient_cell_index(g, ci[0], ci[1], ci[2]);
    if (tb > ta) {
      if (cell_offset[c + 1] == cell_offset[c]) {
        /* no support here: F~ = 0 < T */
        if (sign > 0) {
          root = ta;
          r = BC_SEARCH_FOUND;
          res.status = BC_STATUS_INTERVAL;
          break;
        }
      } else {
        if (!loaded_first) {
          evaluations += cell.evaluations;
          cell.evaluations = 0;
          ambient_ray_cell_load(g, nodes, cell_offset, cell_nodes, cell_slot, corners, dir, ci[0], ci[1], ci[2], &cell);
        }
        loaded_first = 0;
        SegmentBound f = ambient_cell_bound(p, &cell, ta, tb);
        int below = f.fhi <= p->threshold, above = f.flo > p->threshold;
        int jump = (below && sign > 0) || (above && sign < 0);
        if (!jump && !below && !above) {
          real g0, dg0;
          ambient_cell_field_at(p, &cell, ta, &g0, &dg0);
          jump = field_sign(g0) != sign;
        }
        if (jump) { /* F~ crosses T at the face it entered by */
          root = ta;
          r = BC_SEARCH_FOUND;
          res.status = BC_STATUS_INTERVAL;
          break;
        }
        if (!below && !above) {
          r = ambient_solve_cell(p, &cell, ta, tb, sign, &res, &root);
          if (r != BC_SEARCH_NONE) break;
        }
      }
    }
    loaded_first = 0;
    ta = fmax(ta, tb);
    ci[axis] += step[axis];
    if (ci[axis] < 0 || ci[axis] >= dims[axis]) break;
    t_next[axis] += t_delta[axis];
  }
  res.evaluations = evaluations + cell.evaluations;
  if (r == BC_SEARCH_FOUND) {
    res.t = root;
    res.normal = ambient_cell_normal(p, nodes, &cell, root);
  }
  return res;
}
