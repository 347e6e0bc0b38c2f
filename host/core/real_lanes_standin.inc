// floatN / doubleN for the lane loops of cl_kernels/ray_math.h (cl_kernels/lanes.h), in the C++
// compilations of that header: N values with the element-wise arithmetic, comparisons and
// built-ins those loops use, in lane order. No include guard: included inside each namespace that
// compiles ray_math.h as C++ (core/ray_math_cpu_body.inc, bench/native_term_loops.cpp), after
// core/opencl_builtin_standins.inc.
template <int N>
struct RealLanesMask {
  bool m[N];
};
template <int N>
struct RealLanes {
  real v[N];
  RealLanes() = default;
  RealLanes(real x) { for (int l = 0; l < N; ++l) v[l] = x; }  // NOLINT: broadcast, as OpenCL's (floatN)x
  static RealLanes load(const real* p)
  {
    RealLanes r;
    for (int l = 0; l < N; ++l) r.v[l] = p[l];
    return r;
  }
  // f(...f(f(acc, v[0]), v[1])..., v[N-1]): BC_LANES_FOLD (cl_kernels/lanes.h)
  template <typename F>
  real fold(F f, real acc) const
  {
    for (int l = 0; l < N; ++l) acc = f(acc, v[l]);
    return acc;
  }
  template <typename F>
  static RealLanes map(F f, const RealLanes& a)
  {
    RealLanes r;
    for (int l = 0; l < N; ++l) r.v[l] = f(a.v[l]);
    return r;
  }
  template <typename F>
  static RealLanes zip(F f, const RealLanes& a, const RealLanes& b)
  {
    RealLanes r;
    for (int l = 0; l < N; ++l) r.v[l] = f(a.v[l], b.v[l]);
    return r;
  }
  friend RealLanes operator+(const RealLanes& a, const RealLanes& b) { return zip([](real x, real y) { return x + y; }, a, b); }
  friend RealLanes operator-(const RealLanes& a, const RealLanes& b) { return zip([](real x, real y) { return x - y; }, a, b); }
  friend RealLanes operator*(const RealLanes& a, const RealLanes& b) { return zip([](real x, real y) { return x * y; }, a, b); }
  friend RealLanes operator/(const RealLanes& a, const RealLanes& b) { return zip([](real x, real y) { return x / y; }, a, b); }
  friend RealLanes operator-(const RealLanes& a) { return map([](real x) { return -x; }, a); }
  RealLanes& operator+=(const RealLanes& b) { return *this = *this + b; }
  RealLanes& operator-=(const RealLanes& b) { return *this = *this - b; }
  RealLanes& operator*=(const RealLanes& b) { return *this = *this * b; }
  friend RealLanesMask<N> operator<(const RealLanes& a, const RealLanes& b)
  {
    RealLanesMask<N> r;
    for (int l = 0; l < N; ++l) r.m[l] = a.v[l] < b.v[l];
    return r;
  }
  friend RealLanesMask<N> operator<=(const RealLanes& a, const RealLanes& b)
  {
    RealLanesMask<N> r;
    for (int l = 0; l < N; ++l) r.m[l] = a.v[l] <= b.v[l];
    return r;
  }
  friend RealLanes select(const RealLanes& a, const RealLanes& b, const RealLanesMask<N>& c)
  {
    RealLanes r;
    for (int l = 0; l < N; ++l) r.v[l] = c.m[l] ? b.v[l] : a.v[l];
    return r;
  }
  friend RealLanes fmax(const RealLanes& a, const RealLanes& b) { return zip([](real x, real y) { return fmax(x, y); }, a, b); }
  friend RealLanes fmin(const RealLanes& a, const RealLanes& b) { return zip([](real x, real y) { return fmin(x, y); }, a, b); }
  friend RealLanes fabs(const RealLanes& a) { return map([](real x) { return fabs(x); }, a); }
  friend RealLanes sqrt(const RealLanes& a) { return map([](real x) { return sqrt(x); }, a); }
  friend RealLanes exp(const RealLanes& a) { return map([](real x) { return exp(x); }, a); }
  friend RealLanes clamp(const RealLanes& x, const RealLanes& lo, const RealLanes& hi)
  {
    RealLanes r;
    for (int l = 0; l < N; ++l) r.v[l] = clamp(x.v[l], lo.v[l], hi.v[l]);
    return r;
  }
};
