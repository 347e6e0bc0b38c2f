#pragma once
// The device's field and ray math compiled as C++, once in float (bit-for-bit the device's
// arithmetic, up to the compiler's contraction) and once in double (the reference that
// decides hit/miss and depth in the tests).
#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/glm.hpp>

#include "core/shared_types_host.h"

namespace bc {
template <typename T>
struct Real4 {
  T x, y, z, w;
};
}  // namespace bc

namespace bc::cpu32 {
using real = float;
using real4 = Real4<float>;
using vec3r = glm::vec3;
using NodeT = ::Node;
#include "ray_math_cpu_body.inc"
}  // namespace bc::cpu32

namespace bc::cpu64 {
using real = double;
using real4 = Real4<double>;
using vec3r = glm::dvec3;
struct NodeT {  // Node's layout in double precision
  real4 centre_radius;
  real4 strength_hull;
};
#include "ray_math_cpu_body.inc"
}  // namespace bc::cpu64
