/* BC_WORK_ITEM_LANES partial sums as one value, lanes_t: OpenCL's floatN (float where 1), and
 * for the C++ compilations its stand-in RealLanes (host/core/real_lanes_standin.inc). The
 * lane loops of ray_math.h are written in it, so that every compiler gets explicit vectors:
 * Intel's CPU compiler did not vectorise the same loops written over arrays of lanes (1 and 8
 * lanes took it the same time), PoCL's LLVM did. BC_LANES_LOAD(p) reads lanes consecutive
 * values from p, in lane order; BC_LANES_FOLD (below) folds them into one. No include guard: the C++
 * side includes it per namespace. */
#ifndef BC_WORK_ITEM_LANES
#define BC_WORK_ITEM_LANES 8
#endif

#ifdef __OPENCL_VERSION__
#if BC_WORK_ITEM_LANES == 1
typedef real lanes_t;
#define BC_LANES_LOAD(p) (*(p))
#else
#define BC_LANES_CAT2(a, b) a##b
#define BC_LANES_CAT(a, b) BC_LANES_CAT2(a, b)
typedef BC_LANES_CAT(float, BC_WORK_ITEM_LANES) lanes_t;
#define BC_LANES_LOAD(p) BC_LANES_CAT(vload, BC_WORK_ITEM_LANES)(0, (p))
#endif
#else
typedef RealLanes<BC_WORK_ITEM_LANES> lanes_t;
#define BC_LANES_LOAD(p) lanes_t::load(p)
#endif

/* acc folded with the lanes of v in lane order, f(...f(f(acc, v0), v1)..., vN-1), for the sums'
 * final reduction; f is a function or function-like macro, v an lvalue. On the device the lanes
 * are read as components, so the reduction stays in registers: stored to a private array and
 * read back one by one it had been a quarter of the bounds' time on PoCL (AMD's cores do not
 * forward a vector store to scalar loads inside it), with the same sums in the same order. */
#define BC_LANES_ADD(a, b) ((a) + (b))
#ifdef __OPENCL_VERSION__
#if BC_WORK_ITEM_LANES == 1
#define BC_LANES_FOLD(f, acc, v) f(acc, v)
#elif BC_WORK_ITEM_LANES == 2
#define BC_LANES_FOLD(f, acc, v) f(f(acc, (v).s0), (v).s1)
#elif BC_WORK_ITEM_LANES == 4
#define BC_LANES_FOLD(f, acc, v) f(f(f(f(acc, (v).s0), (v).s1), (v).s2), (v).s3)
#elif BC_WORK_ITEM_LANES == 8
#define BC_LANES_FOLD(f, acc, v) \
  f(f(f(f(f(f(f(f(acc, (v).s0), (v).s1), (v).s2), (v).s3), (v).s4), (v).s5), (v).s6), (v).s7)
#elif BC_WORK_ITEM_LANES == 16
#define BC_LANES_FOLD8(f, acc, v) \
  f(f(f(f(f(f(f(f(acc, (v).s0), (v).s1), (v).s2), (v).s3), (v).s4), (v).s5), (v).s6), (v).s7)
#define BC_LANES_FOLD(f, acc, v) \
  f(f(f(f(f(f(f(f(BC_LANES_FOLD8(f, acc, v), (v).s8), (v).s9), (v).sa), (v).sb), (v).sc), (v).sd), (v).se), (v).sf)
#else
#error "BC_WORK_ITEM_LANES must be 1, 2, 4, 8 or 16"
#endif
#else
#define BC_LANES_FOLD(f, acc, v) (v).fold([](real x_, real y_) { return f(x_, y_); }, (acc))
#endif
