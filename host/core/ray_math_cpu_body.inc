// Included inside a precision namespace that defines real, real4, vec3r and NodeT.
using std::exp;
using std::floor;
using std::fabs;
using std::fma;
using std::pow;
using std::sqrt;
inline vec3r make_vec3r(real x, real y, real z) { return vec3r(x, y, z); }
// fmax/fmin with C's NaN rule (the other operand), written as selects: std::fmax is a
// library call unless -ffast-math, which keeps the lane loops of ray_math.h from vectorising.
inline real fmax(real a, real b) { return b > a || a != a ? b : a; }
inline real fmin(real a, real b) { return b < a || a != a ? b : a; }
inline real clamp(real x, real lo, real hi) { return std::min(std::max(x, lo), hi); }
#include "field_kernels.h"
#include "ray_math.h"
#include "tile_bounds.h"
#include "node_setup.h"
#include "node_color.h"
#include "color_encoding.h"
#include "particle_density.h"
#include "ambient_field.h"
