/* Lets the shared headers compile both as OpenCL C (the device kernels) and as C++
 * (the host reference renderer), so the two agree by construction.
 * Under C++ the including namespace defines `real`, `real4`, `vec3r` and `NodeT` first and
 * includes host/core/opencl_builtin_standins.inc, the built-ins OpenCL C has and C++ lacks
 * (see host/core/ray_math_cpu.h); under OpenCL they are float types. */
#ifndef BC_DEVICE_COMPAT_H
#define BC_DEVICE_COMPAT_H

#ifdef __OPENCL_VERSION__
/* static: a function no kernel of the variant calls is not emitted, and one called once is
 * inlined by the front end. PoCL parses the program's LLVM bitcode whenever it loads a cached
 * binary, before every render: 126 KB of bitcode took 11 ms, these 85 KB 7 ms. */
#define BC_FN static inline
#define BC_GLOBAL __global
#define BC_CONSTANT __constant
typedef float real;
typedef float4 real4;
typedef float3 vec3r;
#define make_vec3r(x, y, z) ((float3)((x), (y), (z)))
#define BC_REAL_MAX FLT_MAX
#define BC_REAL_EPS FLT_EPSILON
/* The scene's variant is fixed at build time: the switches below fold away. */
#define BC_KERNEL_OF(params) ((KernelFamily)BC_KERNEL)
#define BC_MODE_OF(params) ((FieldMode)BC_MODE)
#define BC_METHOD_OF(params) ((RootMethod)BC_METHOD)
/* dot_xyz: dot of two float3. With BC_DOT_BY_COMPONENTS (host/render/kernel_layout.h: Intel's
 * CPU compiler) as (x + y) + z of the three products, each product its own statement so that
 * none is fused into the sum: the bits of PoCL's dot, without the dpps Intel's compiler makes
 * of dot, which is microcoded on AMD's cores and held back every scan of a tile's list. */
#ifdef BC_DOT_BY_COMPONENTS
static inline float dot_xyz(float3 a, float3 b)
{
  float x = a.x * b.x;
  float y = a.y * b.y;
  float z = a.z * b.z;
  return (x + y) + z;
}
#else
#define dot_xyz(a, b) dot((a), (b))
#endif
#else
#define BC_FN inline
#define BC_GLOBAL
#define BC_CONSTANT
typedef unsigned int uint;
/* The vector of the including namespace's precision, as the device's float3 literal. */
#define make_vec3r(x, y, z) (vec3r{(real)(x), (real)(y), (real)(z)})
#define BC_REAL_MAX std::numeric_limits<real>::max()
#define BC_REAL_EPS std::numeric_limits<real>::epsilon()
/* The host reference chooses the variant at run time from the same parameters. */
#define BC_KERNEL_OF(params) ((KernelFamily)(params)->kernel_family)
#define BC_MODE_OF(params) ((FieldMode)(params)->field_mode)
#define BC_METHOD_OF(params) ((RootMethod)(params)->method)
#define dot_xyz(a, b) dot((a), (b)) /* glm::dot */
#endif

#define BC_REAL(x) ((real)(x))

#endif
