/* k(q) and dk/dq without a branch on q >= 1 (both 0 there): selects only, so that the lane
 * loops of ray_math.h evaluate it on a whole lanes_t at once. Written once, included once per
 * type (ray_math.h): the includer defines
 *   BC_MP_T        real (one node) or lanes_t (BC_WORK_ITEM_LANES nodes)
 *   BC_MP_NAME     the function's name
 * and this file undefines them. */
BC_FN void BC_MP_NAME(BC_CONSTANT const RenderParams* p, BC_MP_T q, BC_MP_T* k, BC_MP_T* dk)
{
  const BC_MP_T zero = (BC_MP_T)0, one = (BC_MP_T)1;
  BC_MP_T inside = select(zero, one, q < 1);
  BC_MP_T u = fmax(1 - q, zero);
  switch (BC_KERNEL_OF(p)) {
    case BC_KERNEL_POLY6:
      *k = u * u * u;
      *dk = -3 * u * u;
      return;
    case BC_KERNEL_BLOB:
      *k = u * u;
      *dk = -2 * u;
      return;
    case BC_KERNEL_WYVILL:
      *k = inside * (1 + q * (BC_REAL(-22.0 / 9.0) + q * (BC_REAL(17.0 / 9.0) - BC_REAL(4.0 / 9.0) * q)));
      *dk = inside * (BC_REAL(-22.0 / 9.0) + q * (BC_REAL(34.0 / 9.0) - BC_REAL(12.0 / 9.0) * q));
      return;
    case BC_KERNEL_CUBIC: {
      BC_MP_T sigma = 2 * sqrt(fmin(q, one));
      BC_MP_T v = fmax(2 - sigma, zero);
      BC_MP_T near_centre = select(zero, one, sigma <= 1);
      *k = near_centre * (1 - BC_REAL(1.5) * sigma * sigma + BC_REAL(0.75) * sigma * sigma * sigma) +
           (1 - near_centre) * BC_REAL(0.25) * v * v * v;
      *dk = near_centre * (-6 + BC_REAL(4.5) * sigma) + (1 - near_centre) * (BC_REAL(-1.5) * v * v / fmax(sigma, one));
      return;
    }
    case BC_KERNEL_BLINN: {
      BC_MP_T e = exp(-(real)p->sharpness * fmin(q, one));
      *k = inside * (e - (real)p->blinn_floor) / (1 - (real)p->blinn_floor);
      *dk = inside * -(real)p->sharpness * e / (1 - (real)p->blinn_floor);
      return;
    }
  }
  *k = zero, *dk = zero; /* unreachable: the switch lists every family */
}

#undef BC_MP_T
#undef BC_MP_NAME
