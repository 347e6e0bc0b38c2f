// The OpenCL C built-ins that the shared kernel headers (cl_kernels/*.h) call, for their host
// compilations, written once. No include guard: included inside each namespace that compiles
// the kernel headers as C++ (bc::cpu32 and bc::cpu64, core/ray_math_cpu_body.inc; bc::sph32 and
// bc::sph64, sim/sph_math_cpu.h; bc::native_blob_sum, bench/native_term_loops.cpp;
// bc::fit::taylor_kernels, fit/kernel_taylor.h), after it defines `real`, the scalar they are
// evaluated in, and after <algorithm> and <cmath>. So each namespace holds its own copies: the
// native bench's, compiled with -march=native, are never the ones the rest of the program links.
using std::exp;
using std::exp2;
using std::fabs;
using std::floor;
using std::fma;
using std::log2;
using std::pow;
using std::sqrt;
// fmax/fmin with C's NaN rule (the other operand), written as selects: std::fmax is a
// library call unless -ffast-math, which keeps the lane loops of ray_math.h from vectorising.
inline real fmax(real a, real b) { return b > a || a != a ? b : a; }
inline real fmin(real a, real b) { return b < a || a != a ? b : a; }
inline real clamp(real x, real lo, real hi) { return std::min(std::max(x, lo), hi); }
// OpenCL's select(a, b, c): b where c, else a (scalars; RealLanes, core/real_lanes_standin.inc, has the vectors').
inline real select(real a, real b, bool c) { return c ? b : a; }
