/* ray_gather and ray_entry over one copy of the tile's node list; ray_math.h includes this once
 * per copy: the list in global memory (the host's too), and on the device, where the work-group
 * staged the list in local memory (tile_stage.h), the staged copy. The including file defines
 *   BC_TS_NAME(x)       the functions' names
 *   BC_TS_NODE(rs, i)   list entry i's node (an lvalue with centre_radius and strength_hull)
 *   BC_TS_KEY(rs, i)    the depth along the view axis where its support begins (tile_bounds.h)
 * and this file undefines them. */

/* An entry whose pixel mask leaves this ray's pixel out: its support misses the ray, so the
 * scans skip it without loading its node (more than half the entries the gathers looked at
 * on SPH frames; same pixels, since the node would have failed ray_node_along and, where it
 * could have ended a scan, a later entry ends it: the lists run by depth). */
#ifdef BC_FEATURE_PIXEL_MASKS
#define BC_TS_MASKED_OUT(rs, i) (!((rs)->masks[i] & (rs)->pixel_bit))
#else
#define BC_TS_MASKED_OUT(rs, i) 0
#endif

/* Gathers the nodes whose support meets [w0, w1] into the cache; returns how many it saw,
 * more than rs->count when some were left out (past `window` nodes, BC_RAY_WINDOW_OF, or
 * the capacity).
 * *overflow_begin is the earliest support entry among those: the cache holds every node that
 * meets [w0, *overflow_begin]. *hull_begin and *hull_end span the hulls of the cached nodes
 * and of those alive at w0 (the only ones left out that reach the window: a full cache). */
BC_GATHER_FN int BC_TS_NAME(ray_gather)(RaySet* rs, int window, real w0, real w1, real* hull_begin,
                                        real* hull_end, real* overflow_begin)
{
  int n = 0, stored = 0;
  real hb = BC_REAL_MAX, he = -BC_REAL_MAX, ob = BC_REAL_MAX;
  /* The union of the stored entries' hull spans while each new one meets it: then it is one
   * interval, the window's only cluster (ray_cache_order). */
  real span_lo = BC_REAL_MAX, span_hi = -BC_REAL_MAX;
  int one_span = 1, with_hull = 0, kept = 0;
  real kept_key[BC_NEWTON_GUESSES]; /* hull entries of order[0, kept): the least so far, ascending */
  for (uint i = 0; i < rs->list_count; ++i) {
    if (BC_TS_MASKED_OUT(rs, i)) continue;
    real radius = BC_TS_NODE(rs, i).centre_radius.w;
    if (stored >= window) {
      /* Tile lists run front to back by the depth where each support begins, and a point
       * at depth z along the view axis lies at t >= z on the ray: once the window's share is
       * taken, a node that begins beyond the overflow point, and every node after it, is not
       * needed. */
      real key = BC_TS_KEY(rs, i); /* from the camera */
      if (key > 0 && key - rs->origin_t > ob + BC_REAL(1e-5) * (fabs(ob) + rs->origin_t + radius)) break;
    }
    RayNode r;
    real h;
    vec3r perp;
    vec3r c = make_vec3r(BC_TS_NODE(rs, i).centre_radius.x, BC_TS_NODE(rs, i).centre_radius.y,
                         BC_TS_NODE(rs, i).centre_radius.z);
    if (!ray_node_across(c, radius, BC_TS_NODE(rs, i).strength_hull.w, BC_TS_NODE(rs, i).strength_hull.x, rs->dir,
                         rs->origin_t, &r, &h, &perp))
      continue;
    real r2 = radius * radius; /* its own statement: not contracted into an fma with - h */
    real reach = sqrt(r2 - h);
    if (r.b + reach < w0 || r.b - reach > w1) continue;
    ++n;
    /* Past the window's share of the cache, only nodes already alive at w0 go in (they must:
     * the window begins there); any other ends the window where it begins, and its hull is
     * not needed: the window ends before it (more than a third of an SPH frame's gather
     * was such nodes). */
    int alive = r.b - reach <= w0;
    int take = stored < window || (stored < BC_RAY_CAPACITY && alive);
    if (!take) ob = fmin(ob, r.b - reach);
    if (!take && !alive) continue;
    real hull = BC_TS_NODE(rs, i).strength_hull.y, solo = BC_TS_NODE(rs, i).strength_hull.z;
    real hin = BC_REAL_MAX, hout = BC_REAL_MAX;
    if (h < hull * hull) {
      real hh = sqrt(hull * hull - h);
      hin = r.b - hh;
      hout = r.b + hh;
      hb = fmin(hb, hin);
      he = fmax(he, hout);
    }
    if (take) {
      ray_cache_put(rs, stored, r);
      rs->hull_in[stored] = hin;
      rs->hull_out[stored] = hout;
      rs->solo_gap[stored] = solo * solo - h; /* the guess's square root waits for solve_cluster */
      rs->perp_x[stored] = perp.x;
      rs->perp_y[stored] = perp.y;
      rs->perp_z[stored] = perp.z;
      ++stored;
      if (hin != BC_REAL_MAX) {
        one_span = one_span && (span_lo == BC_REAL_MAX || (hin <= span_hi && hout >= span_lo));
        span_lo = fmin(span_lo, hin);
        span_hi = fmax(span_hi, hout);
        /* the BC_NEWTON_GUESSES least hull entries, stable (ties keep cache order) */
        if (kept < BC_NEWTON_GUESSES || kept_key[kept - 1] > hin) {
          int k = kept < BC_NEWTON_GUESSES ? kept++ : kept - 1;
          while (k > 0 && kept_key[k - 1] > hin) {
            kept_key[k] = kept_key[k - 1];
            rs->order[k] = rs->order[k - 1];
            --k;
          }
          kept_key[k] = hin;
          rs->order[k] = stored - 1;
        }
        ++with_hull;
      }
    }
  }
  *overflow_begin = ob;
  rs->count = stored;
  *hull_begin = hb;
  *hull_end = he;
  ray_cache_order(rs, one_span, with_hull, span_lo, span_hi);
  ray_cache_mark_blocks(rs);
  return n;
}

/* Where the ray enters the first support it meets (t from the camera), BC_REAL_MAX when it
 * meets none. Tile lists run front to back by the depth where each support begins, and a
 * point at depth z > 0 lies at t >= z on the ray, so the scan stops at the first node that
 * begins beyond the best entry so far. */
BC_FN real BC_TS_NAME(ray_entry)(const RaySet* rs)
{
  real best = BC_REAL_MAX;
  for (uint i = 0; i < rs->list_count; ++i) {
    if (BC_TS_MASKED_OUT(rs, i)) continue;
    real key = BC_TS_KEY(rs, i);
    if (key > 0 && key > best) break;
    RayNode r;
    real h;
    real radius = BC_TS_NODE(rs, i).centre_radius.w;
    vec3r c = make_vec3r(BC_TS_NODE(rs, i).centre_radius.x, BC_TS_NODE(rs, i).centre_radius.y,
                         BC_TS_NODE(rs, i).centre_radius.z);
    if (!ray_node_along(c, radius, BC_TS_NODE(rs, i).strength_hull.w, BC_TS_NODE(rs, i).strength_hull.x, rs->dir, 0,
                        &r, &h))
      continue;
    best = fmin(best, r.b - sqrt(radius * radius - h));
  }
  return best;
}

#undef BC_TS_MASKED_OUT
#undef BC_TS_NAME
#undef BC_TS_NODE
#undef BC_TS_KEY
