#pragma once
// The SPH tank's device math (cl_kernels/sph_sim_kernels.h) compiled as C++, in float
// (the device's arithmetic) and in double (the reference the tests compare against).
#include <algorithm>
#include <cmath>

#include "core/ray_math_cpu.h"
#include "sim/sph_tank.h"

namespace bc::sph32 {
using real = float;
using real4 = Real4<float>;
#include "core/opencl_builtin_standins.inc"
#include "sph_sim_kernels.h"
}  // namespace bc::sph32

namespace bc::sph64 {
using real = double;
using real4 = Real4<double>;
#include "core/opencl_builtin_standins.inc"
#include "sph_sim_kernels.h"
}  // namespace bc::sph64

namespace bc {
// The constants the tank's kernels get, in double, for host references of its passes.
sph64::SphParams tank_params64(const TankConfig& config, double mass, uint32_t wall_particles, uint32_t fluid_particles);
}  // namespace bc
