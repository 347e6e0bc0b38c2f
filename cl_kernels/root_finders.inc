/* The root finders over one field source, written once and included once per source
 * (ray_math.h: a ray's node cache; ambient_field.h: a cell of the ambient grid). ".inc"
 * files are expanded at every #include (host/cl/cl_runtime.cpp). The includer defines
 *   BC_RF_STATE     the source's type
 *   BC_RF_FIELD_AT  (p, state, t, &g, &dg): g = F(t) - T and dg/dt
 *   BC_RF_BOUND     (p, state, ta, tb): the SegmentBound of F over [ta, tb]
 *   BC_RF_COUNT     (state): the nodes the source sums
 *   BC_RF_NAME(x)   the name the source gives function x
 * and this file undefines them again. */

/* Refines a bracket [lo, hi] with sign(g(lo)) = s0 != sign(g(hi)): Newton steps that stay
 * inside the bracket, bisection otherwise. Always converges. */
BC_FN real BC_RF_NAME(refine_bracket)(BC_CONSTANT const RenderParams* p, BC_RF_STATE* rs, real lo, real hi, int s0)
{
  real tol = fmax((real)p->hit_tolerance, t_resolution(fmax(fabs(lo), fabs(hi))));
  real t = BC_REAL(0.5) * (lo + hi);
  for (int it = 0; it < 64 && hi - lo > tol; ++it) {
    real g, dg;
    BC_RF_FIELD_AT(p, rs, t, &g, &dg);
    if (field_sign(g) == s0) lo = t;
    else hi = t;
    real tn = t - g / dg;
    if (!(tn > lo && tn < hi)) tn = BC_REAL(0.5) * (lo + hi); /* also catches NaN */
    if (fabs(tn - t) <= BC_REAL(0.25) * tol) return tn;
    t = tn;
  }
  return BC_REAL(0.5) * (lo + hi);
}

/* The first t in (a0, b0] where the sign of g leaves s0 (the sign at a0), isolated by
 * subdividing front to back: a segment is skipped when F's bound excludes T, or when F is
 * monotone on it and keeps its sign at the far end. Segments below hit_tolerance (or past
 * the stack's depth) that keep their end sign are skipped too, uncertified: a feature thinner
 * than the tolerance may hide there, and *flags gets BC_FLAG_UNCERTIFIED.
 * The first subdivision is at `split` where it lies inside (a0, b0), else at the midpoint; with
 * BC_RF_COUNT(rs) >= BC_SPLIT_FIRST_NODES the search starts from the two parts, without
 * bounding [a0, b0] whole (settle_root: the bound of a segment ending at a root spans too much
 * of the field's rise to exclude it when several nodes overlap). */
#define BC_SPLIT_FIRST_NODES 4
BC_FN int BC_RF_NAME(interval_search_split)(BC_CONSTANT const RenderParams* p, BC_RF_STATE* rs, real a0, real b0,
                                             real split, int s0, int* budget, uint* flags, real* t_root)
{
  real stack[BC_INTERVAL_STACK];
  int top = 0;
  real a = a0, b = b0;
  int split_pending = split > a0 && split < b0;
  if (split_pending && BC_RF_COUNT(rs) >= BC_SPLIT_FIRST_NODES) {
    stack[top++] = b0;
    b = split;
    split_pending = 0;
  }
  real T = p->threshold;
  for (;;) {
    if (*budget <= 0) return BC_SEARCH_BUDGET;
    (*budget)--;
    SegmentBound f = BC_RF_BOUND(p, rs, a, b);
    int excluded = s0 < 0 ? (f.fhi <= T) : (f.flo > T);
    if (!excluded) {
      int monotone = f.slope_valid && (f.dlo > 0 || f.dhi < 0);
      real tol = fmax((real)p->hit_tolerance, t_resolution(b));
      if (monotone || b - a <= tol || top == BC_INTERVAL_STACK) {
        real g, dg;
        BC_RF_FIELD_AT(p, rs, b, &g, &dg);
        if (field_sign(g) != s0) {
          *t_root = BC_RF_NAME(refine_bracket)(p, rs, a, b, s0);
          return BC_SEARCH_FOUND;
        }
        if (!monotone) *flags |= BC_FLAG_UNCERTIFIED;
      } else {
        stack[top++] = b;
        b = split_pending ? split : BC_REAL(0.5) * (a + b);
        split_pending = 0;
        continue;
      }
    }
    if (top == 0) return BC_SEARCH_NONE;
    a = b;
    b = stack[--top];
  }
}

BC_FN int BC_RF_NAME(interval_search)(BC_CONSTANT const RenderParams* p, BC_RF_STATE* rs, real a0, real b0, int s0,
                                       int* budget, uint* flags, real* t_root)
{
  return BC_RF_NAME(interval_search_split)(p, rs, a0, b0, a0, s0, budget, flags, t_root);
}

/* Newton from t in [A, B]; 1 with *root when |dt| drops below the tolerance, 0 when the
 * iteration budget runs out or a step leaves the bracket. */
BC_FN int BC_RF_NAME(newton_solve)(BC_CONSTANT const RenderParams* p, BC_RF_STATE* rs, real t, real A,
                                    real B, uint* iterations, real* root)
{
  for (int it = 0; it < p->max_newton_iterations; ++it) {
    real g, dg;
    BC_RF_FIELD_AT(p, rs, t, &g, &dg);
    (*iterations)++;
    real tn = t - g / dg;
    if (!(tn >= A && tn <= B)) return 0; /* left the bracket, or dg = 0 */
    if (fabs(tn - t) <= fmax((real)p->newton_tolerance, t_resolution(tn))) {
      *root = tn;
      return 1;
    }
    t = tn;
  }
  return 0;
}

/* After Newton (found: it returned *root in [A, B]). Method newton: its answer. Method
 * newton+interval: the root stands only when the bounds prove no sign change between A and
 * root - hit_tolerance and g has changed sign at root + hit_tolerance (at most B); otherwise,
 * and for method interval, the interval search over [A, B] decides. Sets res->status and
 * BC_FLAG_FELL_BACK. */
BC_FN int BC_RF_NAME(settle_root)(BC_CONSTANT const RenderParams* p, BC_RF_STATE* rs, real A, real B, int s0,
                                  int found, RayResult* res, real* root)
{
  int method = BC_METHOD_OF(p);
  if (method == BC_METHOD_NEWTON) {
    if (found) res->status = BC_STATUS_NEWTON;
    return found ? BC_SEARCH_FOUND : BC_SEARCH_NONE;
  }
  if (method != BC_METHOD_INTERVAL) {
    if (found) {
      int budget = p->interval_budget;
      real tol = fmax((real)p->hit_tolerance, t_resolution(*root));
      real before = *root - tol, first;
      /* Split near the root: the field rises to T over the last part, where the bounds need
       * short segments, and stays below it over the rest, which one bound excludes. 1/8 of the
       * span took the fewest evaluations on the SPH frames and dense blocks (1/2 to 1/16). */
      real split = before - BC_REAL(0.125) * (before - A);
      int earlier = before > A ? BC_RF_NAME(interval_search_split)(p, rs, A, before, split, s0, &budget, &res->flags, &first)
                               : BC_SEARCH_NONE;
      if (earlier == BC_SEARCH_FOUND) {
        /* A crossing before Newton's root: the search isolated the first one front to back,
         * as the search over [A, B] below would. */
        res->flags |= BC_FLAG_FELL_BACK;
        res->status = BC_STATUS_INTERVAL;
        *root = first;
        return BC_SEARCH_FOUND;
      }
      if (earlier == BC_SEARCH_NONE) {
        real g, dg;
        BC_RF_FIELD_AT(p, rs, fmin(*root + tol, B), &g, &dg);
        if (field_sign(g) != s0) {
          res->status = BC_STATUS_NEWTON;
          return BC_SEARCH_FOUND;
        }
      }
    }
    res->flags |= BC_FLAG_FELL_BACK;
  }
  int budget = p->interval_budget;
  int r = BC_RF_NAME(interval_search)(p, rs, A, B, s0, &budget, &res->flags, root);
  if (r == BC_SEARCH_FOUND) res->status = BC_STATUS_INTERVAL;
  if (r == BC_SEARCH_BUDGET) res->status = BC_STATUS_UNRESOLVED;
  return r;
}

#undef BC_RF_STATE
#undef BC_RF_FIELD_AT
#undef BC_RF_BOUND
#undef BC_RF_COUNT
#undef BC_SPLIT_FIRST_NODES
#undef BC_RF_NAME
