/* Per-ray root finding for F(t·d) = T: the node cache, point and interval evaluation of
 * the field along the ray, Newton iteration, the certified interval search, normals and
 * shading. Compiled as OpenCL C (device) and as C++ (host reference, float and double).
 * No include guard: the C++ side includes it once per precision namespace.
 *
 * The camera is the local origin: node centres arrive relative to it, so a scene far from
 * the world origin loses no precision. Each ray is rebased to where it enters the first
 * support it meets (RaySet.origin_t): t is measured from there, so near the surface t is small
 * and its float resolution fine however far the camera is, and every evaluation along the ray
 * sees the same rounded node positions. Z = origin_t + t. Along the ray a node is a 1-D
 * quadratic: q(t) = (t - b)^2 / R^2 + h / R^2, with b the closest approach and h the squared
 * perpendicular distance. */

#ifndef BC_RAY_CAPACITY
#define BC_RAY_CAPACITY 64 /* nodes a ray keeps in private memory; past it, evaluation streams */
#endif
/* Nodes a window takes before it may end: past them the gather takes only nodes alive where the
 * window begins. With the interval search a window of 32 needed 20-30% less time than one of 64
 * on SPH frames and dense blocks (fewer nodes gathered, sorted and bounded while the root lies
 * near the front; 16 or 24 ended too many windows before the surface). Newton alone gets the
 * whole cache: each window without the root costs it several guesses, and SPH frames rendered
 * 3-5x slower with windows of 32. */
#define BC_RAY_WINDOW_OF(p) \
  (BC_METHOD_OF(p) == BC_METHOD_NEWTON || BC_RAY_CAPACITY < 32 ? BC_RAY_CAPACITY : 32)
#define BC_NEWTON_GUESSES 4    /* Blinn-style initial guesses tried per span cluster */
#define BC_INTERVAL_STACK 48
#include "lanes.h"
#define BC_CACHE_BLOCKS ((BC_RAY_CAPACITY + BC_WORK_ITEM_LANES - 1) / BC_WORK_ITEM_LANES)

typedef struct {
  real b;      /* closest approach along the ray */
  real inv_r2; /* 1 / R^2 */
  real hq;     /* h / R^2 */
  real s;      /* strength */
} RayNode;

/* The cache holds its node records as four arrays, one per field, not one array of RayNode:
 * where an implementation vectorises across work-items (Intel's CPU runtime, GPUs), it keeps a
 * private array of scalars indexed alike in every work-item as one vector per element, so that
 * reading element i of 16 rays is one vector load; an array of structs it reads lane by lane
 * (a gather per field). Inside one work-item (PoCL) the lane loops read consecutive elements of
 * each array, unit stride. ray_cached and ray_cache_put are the only accesses. */
typedef struct {
  real rec_b[BC_RAY_CAPACITY];
  real rec_inv_r2[BC_RAY_CAPACITY];
  real rec_hq[BC_RAY_CAPACITY];
  real rec_s[BC_RAY_CAPACITY];
  real hull_in[BC_RAY_CAPACITY];  /* hull span on the ray; BC_REAL_MAX: no hull */
  real hull_out[BC_RAY_CAPACITY];
  real solo_gap[BC_RAY_CAPACITY]; /* solo^2 - h: > 0 where the ray meets the node's own iso-sphere */
  int order[BC_RAY_CAPACITY];     /* cache indices by hull entry: all, or with one_span the first BC_NEWTON_GUESSES */
  int one_span;                   /* 1: the hull spans' union is one interval [span_lo, span_hi] */
  int span_count;                 /* with one_span: the entries with a hull */
  real span_lo, span_hi;
  real block_from[BC_CACHE_BLOCKS]; /* where blocks k.. of the lanes may begin to contribute */
  real perp_x[BC_RAY_CAPACITY];   /* centre - b dir (from the camera): the normal's lateral part */
  real perp_y[BC_RAY_CAPACITY];
  real perp_z[BC_RAY_CAPACITY];
  int count;                      /* entries in the cache */
  int streaming;                  /* 1: the window holds more nodes than the cache */
  vec3r dir;
  real origin_t;                  /* the rebase: t = 0 here is origin_t along the ray from the camera */
  vec3r forward;                  /* the camera's view axis: tile lists are sorted by depth along it */
  BC_GLOBAL const NodeT* nodes;
  BC_GLOBAL const uint* list;     /* the tile's node indices */
  uint list_count;
  uint evaluations;
#ifdef BC_FEATURE_PIXEL_MASKS
  __global const ulong* masks;    /* per list entry, the tile's pixels its support may cover */
  ulong pixel_bit;                /* this ray's pixel among them */
#endif
#ifdef BC_TILE_STAGING
  TileStage stage;                /* the work-group's local copy of the list (tile_stage.h) */
  int staged;                     /* 1: the gather and the entry scan read the stage */
#endif
} RaySet;

/* For each block k of BC_WORK_ITEM_LANES cache entries, the earliest t where an entry of block
 * k or a later one may contribute: the sums at t < block_from[k] skip those blocks (per-segment
 * pruning, as libfive prunes per region). Caches are filled in tile-list order, close to the
 * order of support entry, so a root near the front sums the first blocks only. The entry taken
 * is where q = 1 + 16 eps, moved out by 4 eps relative and 8 eps |b|, so that q as computed is
 * still >= 1 + 4 eps before it: a skipped entry adds what the loops would have (0, or a weight
 * of 0 in the bounds, support_may_reach), and the pixels are the same. */
BC_FN void ray_cache_mark_blocks(RaySet* rs)
{
  real from = BC_REAL_MAX;
  for (int k = BC_CACHE_BLOCKS - 1; k >= 0; --k) {
    int end = (k + 1) * BC_WORK_ITEM_LANES < rs->count ? (k + 1) * BC_WORK_ITEM_LANES : rs->count;
    for (int i = k * BC_WORK_ITEM_LANES; i < end; ++i) {
      real b = rs->rec_b[i];
      real reach2 = fmax(1 + 16 * BC_REAL_EPS - rs->rec_hq[i], (real)0) / rs->rec_inv_r2[i];
      from = fmin(from, b - sqrt(reach2) * (1 + 4 * BC_REAL_EPS) - 8 * BC_REAL_EPS * fabs(b));
    }
    rs->block_from[k] = from;
  }
}

/* Every block at every t: loops that must sum the whole cache (bench throughput's terms). */
BC_FN void ray_cache_mark_all_blocks(RaySet* rs)
{
  for (int k = 0; k < BC_CACHE_BLOCKS; ++k) rs->block_from[k] = -BC_REAL_MAX;
}

/* The entries [0, n) of the cache that may contribute at some t <= tb. */
BC_FN int ray_cache_reach(const RaySet* rs, real tb)
{
  int k = 0;
  while (k * BC_WORK_ITEM_LANES < rs->count && rs->block_from[k] <= tb) ++k;
  return k * BC_WORK_ITEM_LANES < rs->count ? k * BC_WORK_ITEM_LANES : rs->count;
}

/* Orders the cache by hull entry (stable: ties keep cache order) for solve_window's walk over
 * the span clusters. Where the gather saw the spans' union stay one interval (one_span), the
 * window has one cluster, which is every entry with a hull, and only its first
 * BC_NEWTON_GUESSES entries in that order are read (Newton's guesses): the gather selected
 * those already, which replaces the sort (a quarter of the gather on SPH frames). */
BC_FN void ray_cache_order(RaySet* rs, int one_span, int with_hull, real span_lo, real span_hi)
{
  rs->one_span = one_span;
  rs->span_count = with_hull;
  rs->span_lo = span_lo;
  rs->span_hi = span_hi;
  if (one_span) return;
  /* insertion sort by hull entry: caches are short, and mostly sorted already */
  for (int i = 0; i < rs->count; ++i) {
    int k = i;
    real key = rs->hull_in[i];
    while (k > 0 && rs->hull_in[rs->order[k - 1]] > key) {
      rs->order[k] = rs->order[k - 1];
      --k;
    }
    rs->order[k] = i;
  }
}

/* Blinn-style initial guess for cache entry c: where the ray enters the node's own
 * iso-sphere (s k = T), or its closest approach when it passes outside. */
BC_FN real ray_cache_guess(const RaySet* rs, int c)
{
  real gap = rs->solo_gap[c];
  return gap > 0 ? rs->rec_b[c] - sqrt(gap) : rs->rec_b[c];
}

BC_FN RayNode ray_cached(const RaySet* rs, int i)
{
  RayNode r;
  r.b = rs->rec_b[i];
  r.inv_r2 = rs->rec_inv_r2[i];
  r.hq = rs->rec_hq[i];
  r.s = rs->rec_s[i];
  return r;
}

BC_FN void ray_cache_put(RaySet* rs, int i, RayNode r)
{
  rs->rec_b[i] = r.b;
  rs->rec_inv_r2[i] = r.inv_r2;
  rs->rec_hq[i] = r.hq;
  rs->rec_s[i] = r.s;
}

typedef struct {
  real t;
  vec3r normal;
  int status;
  uint iterations;
  uint evaluations;
  uint flags;
} RayResult;

BC_FN vec3r node_centre(BC_GLOBAL const NodeT* n)
{
  return make_vec3r(n->centre_radius.x, n->centre_radius.y, n->centre_radius.z);
}

/* The node (centre c, support radius r, 1/R^2, strength s) as seen by the ray, t measured from
 * origin_t; 0 when the ray misses its support. *perp_out: c's part across the ray. */
BC_FN int ray_node_across(vec3r c, real r, real inv_r2, real s, vec3r dir, real origin_t, RayNode* out, real* h_out,
                          vec3r* perp_out)
{
  real b = dot_xyz(c, dir);
  vec3r perp = c - b * dir; /* direct, not |c|^2 - b^2, which cancels for far nodes */
  real h = dot_xyz(perp, perp);
  if (h >= r * r) return 0;
  out->b = b - origin_t;
  out->inv_r2 = inv_r2;
  out->hq = h * inv_r2;
  out->s = s;
  *h_out = h;
  *perp_out = perp;
  return 1;
}

BC_FN int ray_node_along(vec3r c, real r, real inv_r2, real s, vec3r dir, real origin_t, RayNode* out, real* h_out)
{
  vec3r perp;
  return ray_node_across(c, r, inv_r2, s, dir, origin_t, out, h_out, &perp);
}

BC_FN int ray_node_make(BC_GLOBAL const NodeT* n, vec3r dir, real origin_t, RayNode* out, real* h_out)
{
  return ray_node_along(node_centre(n), n->centre_radius.w, n->strength_hull.w, n->strength_hull.x, dir, origin_t,
                        out, h_out);
}

BC_FN int field_sign(real g) { return g > 0 ? 1 : -1; } /* inside iff F > T */

/* ---- point evaluation ------------------------------------------------------------------ */

typedef struct {
  real s1, s2, d1, d2; /* sum K, sum K^2, and their t-derivatives */
} FieldAccum;

BC_FN void accum_point(BC_CONSTANT const RenderParams* p, FieldAccum* a, RayNode r, real t)
{
  real dt = t - r.b;
  real q = dt * dt * r.inv_r2 + r.hq;
  if (q >= 1) return;
  real k = r.s * kernel_value(p, q);
  real dk = r.s * kernel_slope(p, q) * 2 * dt * r.inv_r2;
  a->s1 += k;
  a->d1 += dk;
  if (BC_MODE_OF(p) == BC_MODE_RATIO) {
    a->s2 += k * k;
    a->d2 += 2 * k * dk;
  }
}

/* kernel_value_slope_masked (one node) and kernel_value_slope_lanes (a lanes_t of nodes). */
#define BC_MP_T real
#define BC_MP_NAME kernel_value_slope_masked
#include "masked_profile.inc"
#define BC_MP_T lanes_t
#define BC_MP_NAME kernel_value_slope_lanes
#include "masked_profile.inc"

/* The cache's sum in BC_LANES independent partial sums, one lanes_t (lanes.h: floatN), no branch
 * per node: explicit vectors, which every compiler turns into SIMD code. Written as loops over
 * arrays of lanes instead, PoCL's LLVM vectorised them and Intel's CPU compiler did not (1 and 8
 * lanes took it the same time; with lanes_t its SPH frames ran 2.3x faster, PoCL's 1.2x). A
 * device that vectorises across work-items (GPUs) gets BC_WORK_ITEM_LANES=1, lanes_t = real, one
 * sum per work-item (host/render/kernel_layout.cpp chooses per device). Rounding differs between
 * layouts by the summation order alone, which the bounds' (n + 18) u widening covers for any
 * order; the lanes are summed in lane order. */
#define BC_LANES BC_WORK_ITEM_LANES
/* The per-ray kernels' attributes. BC_INTEL_VEC_LEN_HINT=1 asks Intel's CPU compiler not to
 * vectorise across work-items (rays diverge: Newton, windows, interval stacks), so that it
 * vectorises the lane loops inside each work-item as PoCL does. */
#if defined(__OPENCL_VERSION__) && defined(BC_INTEL_VEC_LEN_HINT)
#define BC_RAY_KERNEL_ATTRIBUTES __attribute__((intel_vec_len_hint(BC_INTEL_VEC_LEN_HINT)))
#else
#define BC_RAY_KERNEL_ATTRIBUTES
#endif
/* With BC_GATHER_OUT_OF_LINE (host/render/kernel_layout.h: Intel's CPU compiler) ray_gather
 * stays a function of its own: inlined into the kernel, its scan shared the registers with the
 * whole trace and spilled in every iteration. PoCL's compiler keeps it out of line itself. */
#if defined(__OPENCL_VERSION__) && defined(BC_GATHER_OUT_OF_LINE)
#define BC_GATHER_FN __attribute__((noinline))
#else
#define BC_GATHER_FN BC_FN
#endif
/* The cache's block of lanes at base, at t: dt = t - b, 1/R^2, the strength s, s k(q) and
 * k'(q) (the point sums and the normal scale the slope each their own way). */
BC_FN void cache_block_terms(BC_CONSTANT const RenderParams* p, const RaySet* rs, int base, real t, lanes_t* dt,
                             lanes_t* inv_r2, lanes_t* sv, lanes_t* k, lanes_t* dk)
{
  *inv_r2 = BC_LANES_LOAD(rs->rec_inv_r2 + base);
  *sv = BC_LANES_LOAD(rs->rec_s + base);
  *dt = t - BC_LANES_LOAD(rs->rec_b + base);
  lanes_t q = *dt * *dt * *inv_r2 + BC_LANES_LOAD(rs->rec_hq + base);
  kernel_value_slope_lanes(p, q, k, dk);
  *k *= *sv;
}

BC_FN void accum_cache(BC_CONSTANT const RenderParams* p, const RaySet* rs, real t, FieldAccum* a)
{
  lanes_t s1 = 0, d1 = 0, s2 = 0, d2 = 0;
  int reach = ray_cache_reach(rs, t);
  int full = reach - reach % BC_LANES;
  for (int base = 0; base < full; base += BC_LANES) {
    lanes_t dt, inv_r2, sv, k, dk;
    cache_block_terms(p, rs, base, t, &dt, &inv_r2, &sv, &k, &dk);
    dk *= sv * 2 * dt * inv_r2;
    s1 += k;
    d1 += dk;
    if (BC_MODE_OF(p) == BC_MODE_RATIO) {
      s2 += k * k;
      d2 += 2 * k * dk;
    }
  }
  if (full > 0) { /* the lanes' sums in lane order */
    a->s1 = BC_LANES_FOLD(BC_LANES_ADD, a->s1, s1);
    a->d1 = BC_LANES_FOLD(BC_LANES_ADD, a->d1, d1);
    a->s2 = BC_LANES_FOLD(BC_LANES_ADD, a->s2, s2);
    a->d2 = BC_LANES_FOLD(BC_LANES_ADD, a->d2, d2);
  }
  for (int i = full; i < reach; ++i) accum_point(p, a, ray_cached(rs, i), t);
}

/* g = F(t) - T and dg/dt. */
BC_FN void field_at(BC_CONSTANT const RenderParams* p, RaySet* rs, real t, real* g, real* dg)
{
  FieldAccum a = {0, 0, 0, 0};
  rs->evaluations++;
  if (!rs->streaming) {
    accum_cache(p, rs, t, &a);
  } else {
    for (uint i = 0; i < rs->list_count; ++i) {
      RayNode r;
      real h;
      if (ray_node_make(&rs->nodes[rs->list[i]], rs->dir, rs->origin_t, &r, &h)) accum_point(p, &a, r, t);
    }
  }
  real T = p->threshold;
  if (BC_MODE_OF(p) == BC_MODE_SUM) {
    *g = a.s1 - T;
    *dg = a.d1;
  } else if (a.s1 <= 0) {
    *g = -T;
    *dg = 0;
  } else {
    real f = a.s2 / a.s1;
    *g = f - T;
    *dg = (a.d2 - f * a.d1) / a.s1;
  }
}

/* ---- interval bounds over a segment [ta, tb] ------------------------------------------- */
/* Exact per node in real arithmetic: q is a parabola in t, so its range over the segment comes
 * from the closest point and the farther end; k and dk/dq are monotone in q. In float each
 * bound is widened outward by a bound on its rounding error, so that an excluded segment is
 * excluded for the float scene the device holds (docs/scene-format.md, "Certified in float"):
 * per node by BoundRounding's units of u = eps/2 times |s| (for the slope, times the node's
 * largest |dq/dt| on the segment), per sum of n terms by (n + 18) u times the sum of |terms|.
 * The per-node widening is summed as u * units * (sum of |s|) after the loop, not per node. */

typedef struct {
  real lo, hi;
} Interval;

BC_FN Interval interval_mul(Interval a, Interval b)
{
  real p0 = a.lo * b.lo, p1 = a.lo * b.hi, p2 = a.hi * b.lo, p3 = a.hi * b.hi;
  Interval r;
  r.lo = fmin(fmin(p0, p1), fmin(p2, p3));
  r.hi = fmax(fmax(p0, p1), fmax(p2, p3));
  return r;
}

/* Per node, in units of u: the rounding of s*k(q) (value) and of s*dk/dq per unit |dq/dt|
 * (slope), each twice the sum of q's relative error (4 u) times the profile's Lipschitz
 * constant and the profile's own evaluation error (OpenCL's 3 ulp sqrt and exp included). */
typedef struct {
  real value, slope;
  real lipschitz; /* max |dk/dq| on [0, 1) */
} BoundRounding;

BC_FN BoundRounding bound_rounding(BC_CONSTANT const RenderParams* p)
{
  BoundRounding r = {0, 0, 0}; /* every family sets all three below */
  switch (BC_KERNEL_OF(p)) {
    case BC_KERNEL_POLY6:
      r.value = 40, r.slope = 82, r.lipschitz = 3;
      break;
    case BC_KERNEL_BLOB:
      r.value = 28, r.slope = 38, r.lipschitz = 2;
      break;
    case BC_KERNEL_WYVILL:
      r.value = 64, r.slope = 82, r.lipschitz = BC_REAL(22.0 / 9.0);
      break;
    case BC_KERNEL_CUBIC:
      r.value = 96, r.slope = 120, r.lipschitz = 6;
      break;
    case BC_KERNEL_BLINN: { /* the error of exp, amplified by 1 / (1 - e^-a) */
      real a = (real)p->sharpness, amp = 1 / (1 - (real)p->blinn_floor);
      r.value = 2 * ((6 * a + 14) * amp + 2);
      r.slope = 2 * ((6 * a * a + 16 * a) * amp + 2);
      r.lipschitz = a * amp;
      break;
    }
  }
  return r;
}

typedef struct {
  real klo, khi;  /* the node's contribution s*k over the segment (before widening) */
  real dlo, dhi;  /* its t-derivative over the segment (before widening) */
  real weight;    /* |s| when the support reaches the segment, else 0 */
  real dweight;   /* |s| times the largest |dq/dt| on the segment, likewise */
} NodeBound;

/* q's least value over the segment: at the closest approach, clamped into it. */
BC_FN real segment_qmin(RayNode r, real ta, real tb)
{
  real d_near = clamp(r.b, ta, tb) - r.b;
  return d_near * d_near * r.inv_r2 + r.hq;
}

/* A support that q's rounding puts just outside the segment may still reach it. */
BC_FN int support_may_reach(real qmin) { return qmin < 1 + 4 * BC_REAL_EPS; }

/* Without branches (the masked profiles are 0 at q >= 1): a node whose support misses the
 * segment bounds to exactly [0, 0] with weight 0 (bound_cache_values writes the same out). */
BC_FN NodeBound node_bound(BC_CONSTANT const RenderParams* p, RayNode r, real ta, real tb)
{
  real d_far = fmax(fabs(ta - r.b), fabs(tb - r.b));
  real qmin = segment_qmin(r, ta, tb);
  real qmax = d_far * d_far * r.inv_r2 + r.hq;
  real k_near, k_far, s_near, s_far;
  kernel_value_slope_masked(p, qmin, &k_near, &s_near);
  kernel_value_slope_masked(p, qmax, &k_far, &s_far);
  k_near *= r.s, k_far *= r.s, s_near *= r.s, s_far *= r.s;
  real reaches = support_may_reach(qmin) ? (real)1 : (real)0;
  Interval slope, dq;
  slope.lo = fmin(s_near, s_far);
  slope.hi = fmax(s_near, s_far);
  dq.lo = 2 * (ta - r.b) * r.inv_r2;
  dq.hi = 2 * (tb - r.b) * r.inv_r2;
  Interval d = interval_mul(slope, dq);
  NodeBound nb;
  nb.weight = reaches * fabs(r.s);
  nb.dweight = nb.weight * fmax(fabs(dq.lo), fabs(dq.hi));
  nb.klo = fmin(k_near, k_far);
  nb.khi = fmax(k_near, k_far);
  nb.dlo = d.lo;
  nb.dhi = d.hi;
  return nb;
}

/* One node's bound widened by its own rounding (ratio mode's slope pass, node by node). */
BC_FN NodeBound widened_node_bound(BC_CONSTANT const RenderParams* p, BoundRounding br, NodeBound nb)
{
  (void)p; /* unread where the mode is a build-time define */
  const real u = BC_REAL(0.5) * BC_REAL_EPS;
  real ev = u * br.value * nb.weight, ed = u * br.slope * nb.dweight;
  nb.klo -= ev;
  nb.khi += ev;
  if (BC_MODE_OF(p) == BC_MODE_RATIO) nb.klo = fmax(nb.klo, (real)0); /* s > 0 there, so k >= 0 */
  nb.dlo -= ed;
  nb.dhi += ed;
  return nb;
}

typedef struct {
  real flo, fhi;  /* F over the segment */
  real dlo, dhi;  /* dF/dt over the segment (valid when slope_valid) */
  int slope_valid;
} SegmentBound;

/* The sums of pass 0: sum klo, sum khi, sum klo^2, sum khi^2, max khi, sum dlo, sum dhi,
 * sum weight, sum dweight, sum weight * khi (the last and 2..4 in ratio mode only). */
#define BC_BOUND_SUMS 10

BC_FN void add_node_bound(BC_CONSTANT const RenderParams* p, NodeBound nb, real* acc)
{
  (void)p; /* unread where the mode is a build-time define */
  acc[0] += nb.klo;
  acc[1] += nb.khi;
  if (BC_MODE_OF(p) == BC_MODE_RATIO) {
    acc[2] += nb.klo * nb.klo;
    acc[3] += nb.khi * nb.khi;
    acc[4] = fmax(acc[4], nb.khi);
    acc[9] += nb.weight * nb.khi;
  }
  acc[5] += nb.dlo;
  acc[6] += nb.dhi;
  acc[7] += nb.weight;
  acc[8] += nb.dweight;
}

/* Accumulates one node's bound; `pass` 0 gathers values (and the sum mode's slope),
 * pass 1 the ratio mode's slope, which needs F's range from pass 0: acc[0..1] the sum of
 * the terms' ranges, acc[2] the sum of their largest magnitudes. */
BC_FN void accum_bound(BC_CONSTANT const RenderParams* p, BoundRounding br, RayNode r, real ta, real tb, int pass,
                       const SegmentBound* f, real* acc)
{
  const real u = BC_REAL(0.5) * BC_REAL_EPS;
  if (!support_may_reach(segment_qmin(r, ta, tb))) return; /* the common case when streaming */
  NodeBound nb = node_bound(p, r, ta, tb);
  if (pass == 0) {
    add_node_bound(p, nb, acc);
    return;
  }
  nb = widened_node_bound(p, br, nb);
  /* d/dt (sum K^2 / sum K) = sum K'_i (2 K_i - F) / sum K */
  Interval kd, w;
  real ew = 2 * u * (2 * nb.khi + f->fhi);
  kd.lo = nb.dlo;
  kd.hi = nb.dhi;
  w.lo = 2 * nb.klo - f->fhi - ew;
  w.hi = 2 * nb.khi - f->flo + ew;
  Interval term = interval_mul(kd, w);
  real m = fmax(fabs(term.lo), fabs(term.hi));
  acc[0] += term.lo - 2 * u * m;
  acc[1] += term.hi + 2 * u * m;
  acc[2] += m;
}

/* Pass 0 over the cache in BC_LANES independent partial sums (lanes_t), without branches:
 * node_bound's body and interval_mul written out on lanes_t. */
BC_FN void bound_cache_values(BC_CONSTANT const RenderParams* p, BoundRounding br, const RaySet* rs, real ta,
                              real tb, real* acc)
{
  int reach = ray_cache_reach(rs, tb);
  int full = reach - reach % BC_LANES;
  /* Caches shorter than the lanes (a few nodes a ray) skip the lanes' setup and reduction,
   * which cost more than their nodes did. */
  if (full > 0) {
    lanes_t lane[BC_BOUND_SUMS];
    for (int a = 0; a < BC_BOUND_SUMS; ++a) lane[a] = 0;
    for (int base = 0; base < full; base += BC_LANES) {
      lanes_t b = BC_LANES_LOAD(rs->rec_b + base), inv_r2 = BC_LANES_LOAD(rs->rec_inv_r2 + base);
      lanes_t hq = BC_LANES_LOAD(rs->rec_hq + base), sv = BC_LANES_LOAD(rs->rec_s + base);
      lanes_t d_near = clamp(b, (lanes_t)ta, (lanes_t)tb) - b;
      lanes_t d_far = fmax(fabs(ta - b), fabs(tb - b));
      lanes_t qmin = d_near * d_near * inv_r2 + hq;
      lanes_t qmax = d_far * d_far * inv_r2 + hq;
      lanes_t k_near, k_far, s_near, s_far;
      kernel_value_slope_lanes(p, qmin, &k_near, &s_near);
      kernel_value_slope_lanes(p, qmax, &k_far, &s_far);
      k_near *= sv, k_far *= sv, s_near *= sv, s_far *= sv;
      lanes_t klo = fmin(k_near, k_far), khi = fmax(k_near, k_far);
      /* interval_mul of the slope's range and dq/dt's */
      lanes_t slo = fmin(s_near, s_far), shi = fmax(s_near, s_far);
      lanes_t dqlo = 2 * (ta - b) * inv_r2, dqhi = 2 * (tb - b) * inv_r2;
      lanes_t p0 = slo * dqlo, p1 = slo * dqhi, p2 = shi * dqlo, p3 = shi * dqhi;
      lanes_t weight = select((lanes_t)0, (lanes_t)1, qmin < 1 + 4 * BC_REAL_EPS) * fabs(sv);
      lane[0] += klo;
      lane[1] += khi;
      if (BC_MODE_OF(p) == BC_MODE_RATIO) {
        lane[2] += klo * klo;
        lane[3] += khi * khi;
        lane[4] = fmax(lane[4], khi);
        lane[9] += weight * khi;
      }
      lane[5] += fmin(fmin(p0, p1), fmin(p2, p3));
      lane[6] += fmax(fmax(p0, p1), fmax(p2, p3));
      lane[7] += weight;
      lane[8] += weight * fmax(fabs(dqlo), fabs(dqhi));
    }
    /* the lanes' sums in lane order, each by name: indexed in a loop, the lanes went to memory */
    acc[0] = BC_LANES_FOLD(BC_LANES_ADD, acc[0], lane[0]);
    acc[1] = BC_LANES_FOLD(BC_LANES_ADD, acc[1], lane[1]);
    if (BC_MODE_OF(p) == BC_MODE_RATIO) { /* else still 0, as their lanes */
      acc[2] = BC_LANES_FOLD(BC_LANES_ADD, acc[2], lane[2]);
      acc[3] = BC_LANES_FOLD(BC_LANES_ADD, acc[3], lane[3]);
      acc[4] = BC_LANES_FOLD(fmax, acc[4], lane[4]);
      acc[9] = BC_LANES_FOLD(BC_LANES_ADD, acc[9], lane[9]);
    }
    acc[5] = BC_LANES_FOLD(BC_LANES_ADD, acc[5], lane[5]);
    acc[6] = BC_LANES_FOLD(BC_LANES_ADD, acc[6], lane[6]);
    acc[7] = BC_LANES_FOLD(BC_LANES_ADD, acc[7], lane[7]);
    acc[8] = BC_LANES_FOLD(BC_LANES_ADD, acc[8], lane[8]);
  }
  for (int i = full; i < reach; ++i) accum_bound(p, br, ray_cached(rs, i), ta, tb, 0, 0, acc);
}

BC_FN void bound_pass(BC_CONSTANT const RenderParams* p, BoundRounding br, RaySet* rs, real ta, real tb, int pass,
                      const SegmentBound* f, real* acc)
{
  if (!rs->streaming && pass == 0) {
    bound_cache_values(p, br, rs, ta, tb, acc);
  } else if (!rs->streaming) {
    int reach = ray_cache_reach(rs, tb);
    for (int i = 0; i < reach; ++i) accum_bound(p, br, ray_cached(rs, i), ta, tb, pass, f, acc);
  } else {
    for (uint i = 0; i < rs->list_count; ++i) {
      RayNode r;
      real h;
      if (ray_node_make(&rs->nodes[rs->list[i]], rs->dir, rs->origin_t, &r, &h))
        accum_bound(p, br, r, ta, tb, pass, f, acc);
    }
  }
}

BC_FN SegmentBound segment_bound(BC_CONSTANT const RenderParams* p, RaySet* rs, real ta, real tb)
{
  const real u = BC_REAL(0.5) * BC_REAL_EPS;
  real acc[BC_BOUND_SUMS];
  for (int a = 0; a < BC_BOUND_SUMS; ++a) acc[a] = 0;
  SegmentBound f;
  rs->evaluations++;
  BoundRounding br = bound_rounding(p);
  bound_pass(p, br, rs, ta, tb, 0, &f, acc);
  /* n + 18 units: the sums' own rounding (n terms in lanes), the widening's additions, slack;
   * ev, ed: the nodes' own rounding, summed */
  real rel = u * ((real)(rs->streaming ? rs->list_count : (uint)rs->count) + 18);
  real ev = u * br.value * acc[7], ed = u * br.slope * acc[8];
  if (BC_MODE_OF(p) == BC_MODE_SUM) {
    real w = ev + rel * acc[7], wd = ed + rel * (br.lipschitz + 1) * acc[8];
    f.flo = acc[0] - w;
    f.fhi = acc[1] + w;
    f.dlo = acc[5] - wd;
    f.dhi = acc[6] + wd;
    f.slope_valid = 1;
    return f;
  }
  /* ratio: F is a weighted mean of the K_i, so it never exceeds the largest. Every term is
   * >= 0 (s > 0), so the sums' rounding is relative. With e_i the nodes' own rounding (summing
   * to ev): sum (klo - e)+^2 >= sum klo^2 - 2 sum e khi, sum (khi + e)^2 <= sum khi^2 +
   * 2 sum e khi + ev^2, and sum e khi = u value sum(weight khi). */
  real ek = 2 * u * br.value * acc[9];
  real s1lo = (acc[0] - ev) * (1 - rel), s1hi = (acc[1] + ev) * (1 + rel);
  f.slope_valid = 0;
  f.dlo = 0;
  f.dhi = 0;
  if (s1hi <= 0) {
    f.flo = 0;
    f.fhi = 0;
    return f;
  }
  f.flo = fmax(acc[2] - ek, (real)0) * (1 - rel - 2 * u) / s1hi * (1 - 6 * u);
  f.fhi = acc[4] + ev;
  if (s1lo > 0) {
    f.fhi = fmin(f.fhi, (acc[3] + ek + ev * ev) * (1 + rel + 2 * u) / s1lo * (1 + 6 * u));
    real dacc[BC_BOUND_SUMS];
    for (int a = 0; a < BC_BOUND_SUMS; ++a) dacc[a] = 0;
    bound_pass(p, br, rs, ta, tb, 1, &f, dacc);
    Interval num, inv;
    num.lo = dacc[0] - rel * dacc[2];
    num.hi = dacc[1] + rel * dacc[2];
    inv.lo = (1 - 6 * u) / s1hi;
    inv.hi = (1 + 6 * u) / s1lo;
    Interval d = interval_mul(num, inv);
    real m = fmax(fabs(d.lo), fabs(d.hi));
    f.dlo = d.lo - 2 * u * m;
    f.dhi = d.hi + 2 * u * m;
    f.slope_valid = 1;
  }
  return f;
}

/* ---- root finding ---------------------------------------------------------------------- */

/* The finest step t can take where it is: tolerances in t never go below it, or a far ray
 * could never meet them. */
BC_FN real t_resolution(real t) { return 4 * BC_REAL_EPS * fabs(t); }

#define BC_SEARCH_NONE 0
#define BC_SEARCH_FOUND 1
#define BC_SEARCH_BUDGET 2

/* refine_bracket, interval_search and newton_solve over the ray's node cache. */
#define BC_RF_STATE RaySet
#define BC_RF_FIELD_AT field_at
#define BC_RF_BOUND segment_bound
#define BC_RF_COUNT(rs) ((rs)->count)
#define BC_RF_NAME(x) x
#include "root_finders.inc"

/* ray_gather and ray_entry over the tile list in global memory (tile_scan.inc), and where the
 * work-group staged it (tile_stage.h), over the staged copy. */
#define BC_TS_NAME(x) x
#define BC_TS_NODE(rs, i) ((rs)->nodes[(rs)->list[i]])
#define BC_TS_KEY(rs, i) (dot_xyz(node_centre(&BC_TS_NODE(rs, i)), (rs)->forward) - BC_TS_NODE(rs, i).centre_radius.w)
#include "tile_scan.inc"
#ifdef BC_TILE_STAGING
#define BC_TS_NAME(x) x##_staged
#define BC_TS_NODE(rs, i) ((rs)->stage.nodes[i])
#define BC_TS_KEY(rs, i) ((rs)->stage.key[i])
#include "tile_scan.inc"
/* The stage holds the whole list, or the tile reads the global one: a choice per tile, the same
 * for the whole work-group. */
#define BC_RAY_GATHER(rs, ...) ((rs)->staged ? ray_gather_staged(rs, __VA_ARGS__) : ray_gather(rs, __VA_ARGS__))
#define BC_RAY_ENTRY(rs) ((rs)->staged ? ray_entry_staged(rs) : ray_entry(rs))
#else
#define BC_RAY_GATHER ray_gather
#define BC_RAY_ENTRY ray_entry
#endif

/* One span cluster [A, B] with sign s0 at A. Returns the search result and the root. */
BC_FN int solve_cluster(BC_CONSTANT const RenderParams* p, RaySet* rs, int first, int last, real A,
                        real B, int s0, RayResult* res, real* root)
{
  int found = 0;
  if (BC_METHOD_OF(p) != BC_METHOD_INTERVAL) {
    if (s0 < 0) {
      for (int k = first; k < last && k < first + BC_NEWTON_GUESSES && !found; ++k)
        found = newton_solve(p, rs, clamp(ray_cache_guess(rs, rs->order[k]), A, B), A, B, &res->iterations, root);
    } else { /* inside: guess the exits of the nodes' own iso-spheres (mirror of the entry) */
      for (int k = first; k < last && k < first + BC_NEWTON_GUESSES && !found; ++k) {
        int c = rs->order[k];
        real exit_guess = 2 * rs->rec_b[c] - ray_cache_guess(rs, c);
        found = newton_solve(p, rs, clamp(exit_guess, A, B), A, B, &res->iterations, root);
      }
    }
  }
  return settle_root(p, rs, A, B, s0, found, res, root);
}

/* Searches the window [w0, w1] cluster by cluster, front to back; *sign is the sign of g at w0
 * on entry and at w1 on return. */
BC_FN int solve_window(BC_CONSTANT const RenderParams* p, RaySet* rs, real w0, real w1, int* sign,
                       RayResult* res, real* root)
{
  if (rs->streaming) {
    /* Too many nodes to cache, so no spans either: certify the whole window. */
    if (BC_METHOD_OF(p) != BC_METHOD_INTERVAL) res->flags |= BC_FLAG_FELL_BACK;
    int budget = p->interval_budget;
    int r = interval_search(p, rs, w0, w1, *sign, &budget, &res->flags, root);
    if (r == BC_SEARCH_FOUND) res->status = BC_STATUS_INTERVAL;
    if (r == BC_SEARCH_BUDGET) res->status = BC_STATUS_UNRESOLVED;
    return r;
  }
  if (rs->one_span) { /* one cluster: every entry with a hull (ray_cache_order) */
    real A = rs->span_lo, B = rs->span_hi;
    if (!(rs->span_count > 0 && A < w1)) return BC_SEARCH_NONE;
    int starts_before = A <= w0;
    A = fmax(A, w0);
    B = fmin(B, w1);
    if (!(B > A)) return BC_SEARCH_NONE;
    int s0 = starts_before ? *sign : -1;
    int r = solve_cluster(p, rs, 0, rs->span_count, A, B, s0, res, root);
    if (r == BC_SEARCH_NONE) *sign = (B >= w1) ? s0 : -1;
    return r;
  }
  int i = 0;
  while (i < rs->count && rs->hull_in[rs->order[i]] < w1) {
    real A = rs->hull_in[rs->order[i]], B = rs->hull_out[rs->order[i]];
    int j = i + 1;
    while (j < rs->count && rs->hull_in[rs->order[j]] <= B) {
      B = fmax(B, rs->hull_out[rs->order[j]]);
      ++j;
    }
    int starts_before = A <= w0;
    A = fmax(A, w0);
    B = fmin(B, w1);
    if (B > A) {
      /* Outside every hull F < T, so a cluster that starts in the window starts outside. */
      int s0 = starts_before ? *sign : -1;
      int r = solve_cluster(p, rs, i, j, A, B, s0, res, root);
      if (r != BC_SEARCH_NONE) return r;
      *sign = (B >= w1) ? s0 : -1;
    }
    i = j;
  }
  return BC_SEARCH_NONE;
}

/* Sums for the gradient of F at x: sum K, sum K^2 and their gradients. */
typedef struct {
  real s1, s2;
  vec3r g1, g2;
} GradientAccum;

/* One node's value and gradient at the point d = x - centre (1/R^2, strength s). */
BC_FN void accum_gradient_at(BC_CONSTANT const RenderParams* p, vec3r d, real inv_r2, real s, GradientAccum* a)
{
  real q = dot_xyz(d, d) * inv_r2;
  if (q >= 1) return;
  real k = s * kernel_value(p, q);
  vec3r gk = (s * kernel_slope(p, q) * 2 * inv_r2) * d;
  a->s1 += k;
  a->g1 = a->g1 + gk;
  a->s2 += k * k;
  a->g2 = a->g2 + (2 * k) * gk;
}

/* x: the point relative to `o`, the ray's rebased origin (both relative to the camera). */
BC_FN void accum_gradient(BC_CONSTANT const RenderParams* p, BC_GLOBAL const NodeT* n, vec3r o, vec3r x,
                          GradientAccum* a)
{
  accum_gradient_at(p, x - (node_centre(n) - o), n->strength_hull.w, n->strength_hull.x, a);
}

/* Outward unit normal at x = t·dir: -grad F / |grad F|, over the ray's cache when it holds
 * every node there, else over the tile list. Over the cache, from its records in lanes as
 * accum_cache sums: x - c = (t - b) dir - perp, so grad K = w ((t - b) dir - perp) with
 * w = s k'(q) 2/R^2, and the sums of w (t - b) and of w perp give the gradient. */
BC_FN vec3r field_normal(BC_CONSTANT const RenderParams* p, const RaySet* rs, real t)
{
  GradientAccum a;
  a.s1 = 0;
  a.s2 = 0;
  a.g1 = make_vec3r(0, 0, 0);
  a.g2 = make_vec3r(0, 0, 0);
  if (!rs->streaming) {
    int reach = ray_cache_reach(rs, t);
    int full = reach - reach % BC_LANES;
    if (full > 0) {
      /* per sum: the along-ray part and the lateral x, y, z */
      lanes_t s1 = 0, s2 = 0, al1 = 0, al2 = 0, x1 = 0, y1 = 0, z1 = 0, x2 = 0, y2 = 0, z2 = 0;
      for (int base = 0; base < full; base += BC_LANES) {
        lanes_t dt, inv_r2, sv, k, dk;
        cache_block_terms(p, rs, base, t, &dt, &inv_r2, &sv, &k, &dk);
        lanes_t w = sv * dk * 2 * inv_r2;
        lanes_t px = BC_LANES_LOAD(rs->perp_x + base), py = BC_LANES_LOAD(rs->perp_y + base);
        lanes_t pz = BC_LANES_LOAD(rs->perp_z + base);
        s1 += k;
        al1 += w * dt;
        x1 += w * px;
        y1 += w * py;
        z1 += w * pz;
        if (BC_MODE_OF(p) == BC_MODE_RATIO) {
          lanes_t w2 = 2 * k * w;
          s2 += k * k;
          al2 += w2 * dt;
          x2 += w2 * px;
          y2 += w2 * py;
          z2 += w2 * pz;
        }
      }
      /* grad = (sum w (t - b)) dir - sum w perp */
      vec3r lateral1 = make_vec3r(BC_LANES_FOLD(BC_LANES_ADD, BC_REAL(0), x1),
                                  BC_LANES_FOLD(BC_LANES_ADD, BC_REAL(0), y1),
                                  BC_LANES_FOLD(BC_LANES_ADD, BC_REAL(0), z1));
      a.s1 = BC_LANES_FOLD(BC_LANES_ADD, BC_REAL(0), s1);
      a.g1 = BC_LANES_FOLD(BC_LANES_ADD, BC_REAL(0), al1) * rs->dir - lateral1;
      if (BC_MODE_OF(p) == BC_MODE_RATIO) {
        vec3r lateral2 = make_vec3r(BC_LANES_FOLD(BC_LANES_ADD, BC_REAL(0), x2),
                                    BC_LANES_FOLD(BC_LANES_ADD, BC_REAL(0), y2),
                                    BC_LANES_FOLD(BC_LANES_ADD, BC_REAL(0), z2));
        a.s2 = BC_LANES_FOLD(BC_LANES_ADD, BC_REAL(0), s2);
        a.g2 = BC_LANES_FOLD(BC_LANES_ADD, BC_REAL(0), al2) * rs->dir - lateral2;
      }
    }
    for (int i = full; i < reach; ++i) {
      vec3r perp = make_vec3r(rs->perp_x[i], rs->perp_y[i], rs->perp_z[i]);
      accum_gradient_at(p, (t - rs->rec_b[i]) * rs->dir - perp, rs->rec_inv_r2[i], rs->rec_s[i], &a);
    }
  } else {
    vec3r x = t * rs->dir, o = rs->origin_t * rs->dir;
    for (uint i = 0; i < rs->list_count; ++i) accum_gradient(p, &rs->nodes[rs->list[i]], o, x, &a);
  }
  vec3r grad = a.g1;
  if (BC_MODE_OF(p) == BC_MODE_RATIO && a.s1 > 0) grad = (1 / a.s1) * (a.g2 - (a.s2 / a.s1) * a.g1);
  real len = sqrt(dot_xyz(grad, grad));
  if (!(len > 0)) return -rs->dir; /* a critical point: face the camera */
  return (-1 / len) * grad;
}

BC_FN vec3r camera_ray(BC_CONSTANT const RenderParams* p, int i, int j)
{
  real x = (2 * ((real)i + BC_REAL(0.5)) / (real)p->width - 1) * (real)p->tan_half_fov * (real)p->aspect;
  real y = (1 - 2 * ((real)j + BC_REAL(0.5)) / (real)p->height) * (real)p->tan_half_fov;
  vec3r f = make_vec3r(p->forward.x, p->forward.y, p->forward.z);
  vec3r r = make_vec3r(p->right.x, p->right.y, p->right.z);
  vec3r u = make_vec3r(p->up.x, p->up.y, p->up.z);
  vec3r d = f + x * r + y * u;
  return (1 / sqrt(dot_xyz(d, d))) * d;
}

/* |d| - 1 for a direction normalised in float, to about eps^2: squares split exactly by fma,
 * sums by Knuth's two-sum. The float normalisation leaves |d| off 1 by a few eps, which at
 * 10^5 radii from the camera moves a depth by several ulp; Z corrects for it (trace_ray). */
BC_FN real two_sum_error(real a, real b, real s)
{
  real bb = s - a;
  return (a - (s - bb)) + (b - bb);
}

BC_FN real ray_length_excess(vec3r d)
{
  real px = d.x * d.x, py = d.y * d.y, pz = d.z * d.z;
  real split = fma(d.x, d.x, -px) + fma(d.y, d.y, -py) + fma(d.z, d.z, -pz);
  real s = px + py, s2 = s + pz;
  real rest = two_sum_error(px, py, s) + two_sum_error(s, pz, s2) + split;
  return BC_REAL(0.5) * ((s2 - 1) + rest); /* s2 - 1 is exact: s2 is near 1 */
}

/* A ray that met nothing yet: the start of every trace. */
BC_FN RayResult ray_result_miss(void)
{
  RayResult res;
  res.t = 0;
  res.normal = make_vec3r(0, 0, 0);
  res.status = BC_STATUS_MISS;
  res.iterations = 0;
  res.evaluations = 0;
  res.flags = 0;
  return res;
}

/* The ray's state before its trace: no node cached yet. */
BC_FN void ray_set_begin(BC_CONSTANT const RenderParams* p, BC_GLOBAL const NodeT* nodes, BC_GLOBAL const uint* list,
                         uint list_count, vec3r dir, RaySet* rs)
{
  rs->dir = dir;
  rs->forward = make_vec3r(p->forward.x, p->forward.y, p->forward.z);
  rs->nodes = nodes;
  rs->list = list;
  rs->list_count = list_count;
  rs->evaluations = 0;
  rs->origin_t = 0;
#ifdef BC_TILE_STAGING
  rs->staged = 0;
#endif
}

/* The first sign change of F - T along rs->dir, t > 0, over the tile's nodes (rs from
 * ray_set_begin). */
BC_FN RayResult trace_ray_set(BC_CONSTANT const RenderParams* p, RaySet* rs)
{
  RayResult res = ray_result_miss();
  vec3r dir = rs->dir;
  BC_GLOBAL const NodeT* nodes = rs->nodes;
  BC_GLOBAL const uint* list = rs->list;
  uint list_count = rs->list_count;
  real entry = BC_RAY_ENTRY(rs);
  if (entry == BC_REAL_MAX) return res; /* no support on this ray */
  /* A hair before the entry, so that rounding in the rebased positions cannot cut it off. */
  if (entry > 0) rs->origin_t = entry - 4 * BC_REAL_EPS * entry;

  /* Windows front to back. Each gather caches the nodes that meet the ray from w0 on, up to
   * the capacity; the window ends where the first node that did not fit begins, so the
   * cache is complete on it. Where even that node begins at w0 (many nodes at one point),
   * the rest of the ray streams from the tile list. */
  real w0 = 0, root = 0;
  int sign = -1, r = BC_SEARCH_NONE;
  for (int window = 0;; ++window) {
    real hb, he, overflow;
    int n = BC_RAY_GATHER(rs, BC_RAY_WINDOW_OF(p), w0, BC_REAL_MAX, &hb, &he, &overflow);
    int more = n > rs->count;
    rs->streaming = 0;
    real w1 = more ? overflow : he;
    if (more && !(w1 > w0)) {
      rs->streaming = 1;
      res.flags |= BC_FLAG_STREAMED;
      w1 = -BC_REAL_MAX; /* clusters are unknown: search to the last hull exit */
      for (uint i = 0; i < list_count; ++i) {
        BC_GLOBAL const NodeT* nd = &nodes[list[i]];
        real b = dot_xyz(node_centre(nd), dir), hull = nd->strength_hull.y;
        vec3r perp = node_centre(nd) - b * dir;
        real h = dot_xyz(perp, perp);
        if (h < hull * hull) w1 = fmax(w1, (b - rs->origin_t) + sqrt(hull * hull - h));
      }
      more = 0;
    }
    if (window == 0) {
      /* No hull ahead on this ray. Only a complete gather can say so: a full cache (more)
       * stopped before the nodes behind it, whose hulls it never saw. */
      if (!more && (n == 0 || !(he > 0))) break;
      if (hb <= 0) { /* the camera sits in a hull: is it inside the surface? */
        real g, dg;
        field_at(p, rs, 0, &g, &dg);
        sign = field_sign(g);
      }
    }
    if (w1 > w0) {
      r = solve_window(p, rs, w0, w1, &sign, &res, &root);
      if (r != BC_SEARCH_NONE) break;
    }
    if (!more) break;
    w0 = w1;
  }
  res.evaluations = rs->evaluations;
  if (r == BC_SEARCH_FOUND) {
    /* The node records take dir as unit: b = c.dir puts a node (1 + excess) times as far
     * along the ray as it is, and every t with it. */
    real t = rs->origin_t + root;
    res.t = t - t * ray_length_excess(dir);
    res.normal = field_normal(p, rs, root);
  }
  return res;
}

/* The first sign change of F - T along t·dir, t > 0, over the tile's nodes. */
BC_FN RayResult trace_ray(BC_CONSTANT const RenderParams* p, BC_GLOBAL const NodeT* nodes,
                          BC_GLOBAL const uint* list, uint list_count, vec3r dir)
{
  RaySet rs;
  ray_set_begin(p, nodes, list, list_count, dir, &rs);
  return trace_ray_set(p, &rs);
}

/* Lambert plus Blinn-Phong under directional lights, two-sided so that a camera inside the
 * surface sees its exit lit; the background is a vertical gradient. */
BC_FN real4 shade_surface(BC_CONSTANT const RenderParams* p, RayResult res, vec3r dir, vec3r base)
{
  real4 c;
  vec3r up = make_vec3r(p->up.x, p->up.y, p->up.z);
  if (res.status != BC_STATUS_NEWTON && res.status != BC_STATUS_INTERVAL) {
    real v = BC_REAL(0.5) * (dot_xyz(dir, up) + 1);
    c.x = p->background_bottom.x + v * (p->background_top.x - p->background_bottom.x);
    c.y = p->background_bottom.y + v * (p->background_top.y - p->background_bottom.y);
    c.z = p->background_bottom.z + v * (p->background_top.z - p->background_bottom.z);
    c.w = 0;
    return c;
  }
  vec3r n = dot_xyz(res.normal, dir) > 0 ? -res.normal : res.normal;
  vec3r col = make_vec3r(p->ambient_color.x * base.x, p->ambient_color.y * base.y, p->ambient_color.z * base.z);
  for (int l = 0; l < p->light_count; ++l) {
    vec3r L = make_vec3r(p->light_direction[l].x, p->light_direction[l].y, p->light_direction[l].z);
    vec3r lc = make_vec3r(p->light_color[l].x, p->light_color[l].y, p->light_color[l].z);
    real ndl = dot_xyz(n, L);
    if (ndl <= 0) continue;
    vec3r hv = L - dir;
    hv = (1 / sqrt(dot_xyz(hv, hv))) * hv;
    /* exp2(s log2 x), not pow: PoCL's pow works in extended precision and was a third of
     * a small scene's kernel; the few ulp it gives up are far below an 8-bit colour step. */
    real nh = dot_xyz(n, hv);
    real spec = nh > 0 ? (real)p->specular * exp2((real)p->shininess * log2(nh)) : 0;
    col = col + make_vec3r(lc.x * (base.x * ndl + spec), lc.y * (base.y * ndl + spec), lc.z * (base.z * ndl + spec));
  }
  c.x = col.x;
  c.y = col.y;
  c.z = col.z;
  c.w = 1;
  return c;
}

/* With the material's colour (per-node colour: node_color.h, then shade_surface). */
BC_FN real4 shade(BC_CONSTANT const RenderParams* p, RayResult res, vec3r dir)
{
  return shade_surface(p, res, dir, make_vec3r(p->base_color.x, p->base_color.y, p->base_color.z));
}

/* What a pixel stores of its ray and colour (the kernels' output, the host reference's too). */
BC_FN PixelResult pixel_result(RayResult r, real4 color)
{
  PixelResult px;
  px.rgba.x = (float)color.x;
  px.rgba.y = (float)color.y;
  px.rgba.z = (float)color.z;
  px.rgba.w = (float)color.w;
  px.normal_depth.x = (float)r.normal.x;
  px.normal_depth.y = (float)r.normal.y;
  px.normal_depth.z = (float)r.normal.z;
  px.normal_depth.w = (float)r.t;
  px.status = (uint)r.status;
  px.newton_iterations = r.iterations;
  px.field_evaluations = r.evaluations;
  px.flags = r.flags;
  return px;
}
