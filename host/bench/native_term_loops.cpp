// The native halves of `blobcast bench throughput`, compiled with -O3 -march=native
// (CMakeLists.txt): the same term_loop.h and ray_math.h code as the device, with the kernel
// family and field mode fixed at compile time as the device's build defines fix them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "bench/throughput_bench.h"
#include "core/shared_types_host.h"
// Not core/ray_math_cpu.h: its inline cpu32/cpu64 functions compiled here with -march=native
// could be the copies the linker keeps for the whole program. This file's own namespace holds
// everything it compiles, the OpenCL built-ins' stand-ins included.

// The variant is fixed here, as BC_KERNEL / BC_MODE fix it on the device: no switch per term.
#undef BC_KERNEL_OF
#undef BC_MODE_OF
#undef BC_METHOD_OF
#define BC_KERNEL_OF(params) BC_KERNEL_BLOB
#define BC_MODE_OF(params) BC_MODE_SUM
#define BC_METHOD_OF(params) BC_METHOD_NEWTON_INTERVAL

namespace bc::native_blob_sum {
// Own scalar and vector types (not glm's, whose inline templates the rest of the program shares).
using real = float;
struct real4 {
  float x, y, z, w;
};
struct vec3r {
  float x, y, z;
};
inline vec3r operator+(vec3r a, vec3r b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline vec3r operator-(vec3r a, vec3r b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline vec3r operator-(vec3r a) { return {-a.x, -a.y, -a.z}; }
inline vec3r operator*(float s, vec3r a) { return {s * a.x, s * a.y, s * a.z}; }
inline vec3r operator*(vec3r a, float s) { return s * a; }
inline vec3r operator/(vec3r a, float s) { return {a.x / s, a.y / s, a.z / s}; }
inline vec3r& operator+=(vec3r& a, vec3r b) { return a = a + b; }
inline vec3r& operator-=(vec3r& a, vec3r b) { return a = a - b; }
inline float dot(vec3r a, vec3r b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
using NodeT = ::Node;
#include "core/opencl_builtin_standins.inc"  // inside this namespace: copies of its own
#include "core/real_lanes_standin.inc"
#include "field_kernels.h"
#include "ray_math.h"
#include "term_loop.h"
}  // namespace bc::native_blob_sum

namespace bc {
namespace {
namespace nb = native_blob_sum;
using Clock = std::chrono::steady_clock;

// Runs body(first, step) on `threads` threads and returns the wall time.
template <typename Body>
double timed_parallel(int threads, Body body)
{
  auto t0 = Clock::now();
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(body, t, threads);
  body(0, threads);
  for (auto& th : pool) th.join();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

double native_brute_seconds(const NativeInputs& in, int threads, double& checksum)
{
  size_t n = in.points.size() / 4;
  std::vector<float> out(n);
  double s = timed_parallel(threads, [&](int first, int step) {
    for (size_t i = first; i < n; i += step)
      out[i] = nb::brute_field(&in.params, in.nodes.data(), static_cast<uint>(in.nodes.size()),
                               nb::vec3r{in.points[4 * i], in.points[4 * i + 1], in.points[4 * i + 2]});
  });
  checksum = 0;
  for (float v : out) checksum += v;
  return s;
}

void native_gather(NativeInputs& in, const std::vector<float>& dirs)
{
  size_t rays = dirs.size() / 4;
  in.ray_caches.assign(rays * in.capacity * 4, 0.f);
  in.ray_counts.assign(rays, 0);
  for (size_t r = 0; r < rays; ++r) {
    nb::vec3r dir{dirs[4 * r], dirs[4 * r + 1], dirs[4 * r + 2]};
    uint32_t n = 0;
    for (const Node& node : in.nodes) {
      if (n >= static_cast<uint32_t>(in.capacity)) break;
      nb::RayNode rec;
      float h;
      if (!nb::ray_node_make(&node, dir, 0, &rec, &h)) continue;
      float* o = &in.ray_caches[(r * in.capacity + n++) * 4];
      o[0] = rec.b, o[1] = rec.inv_r2, o[2] = rec.hq, o[3] = rec.s;
    }
    in.ray_counts[r] = n;
  }
}

namespace {
// The ray's cache as the device kernels load it.
void load_cache(const NativeInputs& in, size_t r, nb::RaySet& rs)
{
  rs.count = static_cast<int>(std::min<uint32_t>(in.ray_counts[r], BC_RAY_CAPACITY));
  rs.streaming = 0;
  rs.evaluations = 0;
  for (int i = 0; i < rs.count; ++i) {
    const float* c = &in.ray_caches[(r * in.capacity + i) * 4];
    nb::ray_cache_put(&rs, i, {c[0], c[1], c[2], c[3]});
  }
  nb::ray_cache_mark_all_blocks(&rs);  // every term counted, as the device's loops
}
}  // namespace

double native_bound_seconds(const NativeInputs& in, int threads, double& checksum)
{
  size_t rays = in.ray_counts.size();
  std::vector<float> out(rays);
  double s = timed_parallel(threads, [&](int first, int step) {
    nb::RaySet rs;
    for (size_t r = first; r < rays; r += step) {
      load_cache(in, r, rs);
      float t0 = in.spans[2 * r], t1 = in.spans[2 * r + 1];
      float step_t = (t1 - t0) / static_cast<float>(in.evaluations), acc = 0;
      for (uint32_t e = 0; e < in.evaluations; ++e) {
        nb::SegmentBound b = nb::segment_bound(&in.params, &rs, t0 + step_t * static_cast<float>(e),
                                               t0 + step_t * static_cast<float>(e + 1));
        acc += b.fhi - b.flo + 0.001f * (b.dhi - b.dlo);
      }
      out[r] = acc;
    }
  });
  checksum = 0;
  for (float v : out) checksum += v;
  return s;
}

double native_hot_seconds(const NativeInputs& in, int threads, double& checksum)
{
  size_t rays = in.ray_counts.size();
  std::vector<float> out(rays);
  double s = timed_parallel(threads, [&](int first, int step) {
    nb::RaySet rs;  // large: one per thread, as the device keeps one per work-item
    for (size_t r = first; r < rays; r += step) {
      load_cache(in, r, rs);
      float t0 = in.spans[2 * r], t1 = in.spans[2 * r + 1];
      float step_t = (t1 - t0) / static_cast<float>(in.evaluations), acc = 0;
      for (uint32_t e = 0; e < in.evaluations; ++e) {
        float g, dg;
        nb::field_at(&in.params, &rs, t0 + step_t * (static_cast<float>(e) + 0.5f), &g, &dg);
        acc += g + 0.001f * dg;
      }
      out[r] = acc;
    }
  });
  checksum = 0;
  for (float v : out) checksum += v;
  return s;
}

}  // namespace bc
