/* The per-node fields the ray math needs beyond centre, radius and strength: the hull radius
 * (the surface lies inside the hulls), the solo-surface radius where s k(q) = T, and 1/R^2.
 * Shared by prepare_frame (host/render/frame_setup.cpp, the float nodes) and the device kernel
 * that prepares nodes already on the device (bin_tiles.cl), so both give the same bits.
 * No include guard: the C++ side includes it once per precision namespace. */

/* Radius fraction sqrt(q) at which s k(q) = level, or 0 when s k never reaches it:
 * s k(q) decreases from s at q = 0 to 0 at q = 1, so bisection always converges. */
BC_FN real solo_fraction(BC_CONSTANT const RenderParams* p, real strength, real level)
{
  if (!(strength > level)) return 0; /* k <= 1, so s k stays below the level */
  real lo = 0, hi = 1;
  for (int i = 0; i < 80; ++i) {
    real mid = BC_REAL(0.5) * (lo + hi);
    if (strength * kernel_value(p, mid) > level) lo = mid;
    else hi = mid;
  }
  return sqrt(BC_REAL(0.5) * (lo + hi));
}

/* The hull's radius over the support's, given the solo fraction at T (solo_fraction(p, s, T)).
 * overlap: in sum mode, how many positive nodes' supports meet this one's (itself included),
 * or 0 when not counted. Where F >= T, the largest term s_j k_j of the n nodes reaching x is at
 * least T / n, and all n supports meet node j's, so n <= overlap_j: x lies inside node j's
 * solo radius for the level T / overlap_j. That is the hull; uncounted, the whole support.
 * In ratio mode F is at most the largest K, so the hull is the solo sphere. */
BC_FN real hull_fraction(BC_CONSTANT const RenderParams* p, real strength, real overlap, real solo_at_threshold)
{
  if (BC_MODE_OF(p) != BC_MODE_SUM) return solo_at_threshold;
  if (!(strength > 0)) return 0;
  if (overlap >= 1) return solo_fraction(p, strength, (real)p->threshold / overlap);
  return 1;
}

/* strength_hull = (s, hull, solo, 1/R^2) of a node of support radius R and strength s. */
BC_FN void node_strength_hull(BC_CONSTANT const RenderParams* p, real radius, real strength, real overlap, real* out)
{
  real solo_at_threshold = solo_fraction(p, strength, (real)p->threshold);
  out[0] = strength;
  out[1] = radius * hull_fraction(p, strength, overlap, solo_at_threshold) *
           BC_REAL(1.000001); /* rounding must not cut a surface that touches its hull */
  out[2] = radius * solo_at_threshold;
  out[3] = 1 / (radius * radius);
}
