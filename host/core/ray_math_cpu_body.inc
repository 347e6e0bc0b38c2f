// Included inside a precision namespace that defines real, real4, vec3r and NodeT.
using std::exp;
using std::floor;
using std::fabs;
using std::fmax;
using std::fmin;
using std::pow;
using std::sqrt;
inline vec3r make_vec3r(real x, real y, real z) { return vec3r(x, y, z); }
inline real clamp(real x, real lo, real hi) { return std::min(std::max(x, lo), hi); }
#include "field_kernels.h"
#include "ray_math.h"
#include "particle_density.h"
