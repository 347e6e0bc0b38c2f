#pragma once
// The renderer's own kernel profiles (cl_kernels/field_kernels.h, the same source text the
// device compiles) evaluated on a second-order Taylor number, which gives k, dk/dq and
// d2k/dq2 exactly. The fit's gradient residuals need d2k/dq2; the value and slope used by
// the fit are cpu64::kernel_value and cpu64::kernel_slope themselves.
#include <algorithm>
#include <cmath>

#include "core/ray_math_cpu.h"
#include "scene/scene.h"

namespace bc::fit {

// f, f' and f'' of one variable, propagated through + - * / sqrt exp.
struct Taylor2 {
  double v = 0, d = 0, dd = 0;
  Taylor2() = default;
  Taylor2(double value) : v(value) {}  // implicit: the kernel source mixes in literals
  Taylor2(double value, double first, double second) : v(value), d(first), dd(second) {}
  static Taylor2 variable(double x) { return {x, 1, 0}; }
};

inline Taylor2 operator+(const Taylor2& a, const Taylor2& b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
inline Taylor2 operator-(const Taylor2& a, const Taylor2& b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
inline Taylor2 operator-(const Taylor2& a) { return {-a.v, -a.d, -a.dd}; }
inline Taylor2 operator*(const Taylor2& a, const Taylor2& b)
{
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2 * a.d * b.d + a.v * b.dd};
}
inline Taylor2 operator/(const Taylor2& a, const Taylor2& b)
{
  double h = a.v / b.v;
  double h1 = (a.d - h * b.d) / b.v;
  return {h, h1, (a.dd - 2 * h1 * b.d - h * b.dd) / b.v};
}
inline bool operator<(const Taylor2& a, const Taylor2& b) { return a.v < b.v; }
inline bool operator<=(const Taylor2& a, const Taylor2& b) { return a.v <= b.v; }
inline bool operator>(const Taylor2& a, const Taylor2& b) { return a.v > b.v; }
inline bool operator>=(const Taylor2& a, const Taylor2& b) { return a.v >= b.v; }
inline bool operator!=(const Taylor2& a, const Taylor2& b) { return a.v != b.v; }
inline Taylor2 sqrt(const Taylor2& a)
{
  double s = std::sqrt(a.v);
  return {s, a.d / (2 * s), a.dd / (2 * s) - a.d * a.d / (4 * s * s * s)};
}
inline Taylor2 exp(const Taylor2& a)
{
  double e = std::exp(a.v);
  return {e, e * a.d, e * (a.dd + a.d * a.d)};
}

// The kernel source's built-ins as every host compilation has them, over real = Taylor2 (its
// fmax's NaN test wants != above); sqrt and exp are Taylor2's own, which argument-dependent
// lookup picks over std's (those take no Taylor2).
namespace taylor_kernels {
using real = Taylor2;
#include "core/opencl_builtin_standins.inc"
#include "field_kernels.h"
}  // namespace taylor_kernels

struct KernelDerivatives {
  double k = 0, k1 = 0, k2 = 0;  // k(q), dk/dq, d2k/dq2
};

// k and dk/dq from the renderer's double-precision functions; d2k/dq2 from the Taylor
// evaluation of the same kernel_slope. (cubic's d2k/dq2 grows like q^-1/2 at the centre:
// q is held away from 0 there.)
inline KernelDerivatives kernel_derivatives(const RenderParams& params, double q)
{
  if (q >= 1) return {};
  KernelDerivatives r;
  r.k = cpu64::kernel_value(&params, q);
  r.k1 = cpu64::kernel_slope(&params, q);
  r.k2 = taylor_kernels::kernel_slope(&params, Taylor2::variable(std::max(q, 1e-16))).d;
  return r;
}

// The kernel parameters exactly as prepare_frame sets them (sharpness and e^-a in float),
// so the fit optimizes the field the renderer draws.
inline RenderParams kernel_params(const FieldSettings& field)
{
  RenderParams p{};
  p.kernel_family = field.kernel;
  p.field_mode = field.mode;
  p.threshold = static_cast<float>(field.threshold);
  p.sharpness = static_cast<float>(field.sharpness);
  p.blinn_floor = static_cast<float>(std::exp(-field.sharpness));
  return p;
}

}  // namespace bc::fit
