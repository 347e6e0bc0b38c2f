/* BC_WORK_ITEM_LANES partial sums as one value, lanes_t: OpenCL's floatN (float where 1), and
 * for the C++ compilations its stand-in RealLanes (host/core/real_lanes_standin.inc). The
 * lane loops of ray_math.h are written in it, so that every compiler gets explicit vectors:
 * Intel's CPU compiler did not vectorise the same loops written over arrays of lanes (1 and 8
 * lanes took it the same time), PoCL's LLVM did. BC_LANES_LOAD(p) reads lanes consecutive
 * values from p, BC_LANES_STORE(v, p) writes them back, in lane order. No include guard: the C++
 * side includes it per namespace. */
#ifndef BC_WORK_ITEM_LANES
#define BC_WORK_ITEM_LANES 8
#endif

#ifdef __OPENCL_VERSION__
#if BC_WORK_ITEM_LANES == 1
typedef real lanes_t;
#define BC_LANES_LOAD(p) (*(p))
#define BC_LANES_STORE(v, p) (*(p) = (v))
#else
#define BC_LANES_CAT2(a, b) a##b
#define BC_LANES_CAT(a, b) BC_LANES_CAT2(a, b)
typedef BC_LANES_CAT(float, BC_WORK_ITEM_LANES) lanes_t;
#define BC_LANES_LOAD(p) BC_LANES_CAT(vload, BC_WORK_ITEM_LANES)(0, (p))
#define BC_LANES_STORE(v, p) BC_LANES_CAT(vstore, BC_WORK_ITEM_LANES)((v), 0, (p))
#endif
#else
typedef RealLanes<BC_WORK_ITEM_LANES> lanes_t;
#define BC_LANES_LOAD(p) lanes_t::load(p)
#define BC_LANES_STORE(v, p) (v).store(p)
#endif
