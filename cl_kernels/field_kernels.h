/* The five kernel profiles k(q), q = |x - c|^2 / R^2, and their slopes dk/dq.
 * Written once: compiled as OpenCL C for the device and as C++ (float and double) for the host.
 * No include guard: the C++ side includes it once per precision namespace.
 *
 * Every profile is 0 for q >= 1, decreasing on [0, 1), and convex, so its slope rises
 * monotonically to 0 (blinn jumps to 0 at q = 1, which keeps it monotone). The interval
 * bounds in ray_math.h rely on exactly these two facts. */

BC_FN real kernel_value(BC_CONSTANT const RenderParams* p, real q)
{
  if (q >= 1) return 0;
  real u = 1 - q;
  switch (BC_KERNEL_OF(p)) {
    case BC_KERNEL_POLY6: return u * u * u;
    case BC_KERNEL_BLOB: return u * u;
    case BC_KERNEL_WYVILL:
      return 1 + q * (BC_REAL(-22.0 / 9.0) + q * (BC_REAL(17.0 / 9.0) - BC_REAL(4.0 / 9.0) * q));
    case BC_KERNEL_CUBIC: {
      real sigma = 2 * sqrt(q);
      if (sigma <= 1) return 1 - BC_REAL(1.5) * sigma * sigma + BC_REAL(0.75) * sigma * sigma * sigma;
      real v = 2 - sigma;
      return BC_REAL(0.25) * v * v * v;
    }
    case BC_KERNEL_BLINN:
      return (exp(-(real)p->sharpness * q) - (real)p->blinn_floor) / (1 - (real)p->blinn_floor);
  }
  return 0; /* unreachable: the switch lists every family */
}

BC_FN real kernel_slope(BC_CONSTANT const RenderParams* p, real q)
{
  if (q >= 1) return 0;
  real u = 1 - q;
  switch (BC_KERNEL_OF(p)) {
    case BC_KERNEL_POLY6: return -3 * u * u;
    case BC_KERNEL_BLOB: return -2 * u;
    case BC_KERNEL_WYVILL:
      return BC_REAL(-22.0 / 9.0) + q * (BC_REAL(34.0 / 9.0) - BC_REAL(12.0 / 9.0) * q);
    case BC_KERNEL_CUBIC: {
      real sigma = 2 * sqrt(q);
      if (sigma <= 1) return -6 + BC_REAL(4.5) * sigma;
      real v = 2 - sigma;
      return BC_REAL(-1.5) * v * v / sigma;
    }
    case BC_KERNEL_BLINN:
      return -(real)p->sharpness * exp(-(real)p->sharpness * q) / (1 - (real)p->blinn_floor);
  }
  return 0; /* unreachable: the switch lists every family */
}
