#include "bench/throughput_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "bench/split_mix.h"
#include "cl/cl_objects.h"
#include "core/error.h"
#include "render/kernel_layout.h"

namespace bc {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kCapacity = 64;  // BC_RAY_CAPACITY for both sides (ray_math.h's default)
constexpr double kSpacing = 0.55;

// The workload's buffers: inputs copied, outputs (and the gathered caches) read-write.
void make(ClRuntime& rt, ClBuffer& b, size_t bytes, const void* data, const char* what, size_t& total)
{
  make_buffer(rt, b, bytes, data, what, "use a smaller block (--block)", total, data == nullptr);
}

// Work-items per group: small enough that each work-item's private ray cache fits (PoCL
// keeps a group's private arrays together; 4096 work-items of RaySet overflow its stack).
constexpr size_t kGroup = 64;

// The fastest of `repeats` runs of a 1-D kernel (after one warm-up), host-timed to clFinish.
double time_kernel(ClRuntime& rt, cl_kernel k, size_t global, int repeats)
{
  const size_t local = kGroup;
  double best = std::numeric_limits<double>::max();
  for (int r = 0; r <= repeats; ++r) {
    auto t0 = Clock::now();
    enqueue_1d(rt, k, global, local, "bench throughput");
    cl_check(clFinish(rt.queue()), "clFinish(bench throughput)");
    double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (r > 0) best = std::min(best, s);
  }
  return best;
}

double read_sum(ClRuntime& rt, cl_mem buf, size_t n)
{
  std::vector<float> v(n);
  read_buffer(rt, buf, n * sizeof(float), v.data(), "bench throughput sums");
  double s = 0;
  for (float x : v) s += x;
  return s;
}

}  // namespace

std::vector<ThroughputRow> run_throughput(ClRuntime& rt, const ThroughputWorkload& workload, bool log)
{
  ThroughputWorkload w = workload;  // whole work-groups
  w.points = (w.points + kGroup - 1) / kGroup * kGroup;
  w.rays = (w.rays + kGroup - 1) / kGroup * kGroup;
  if (w.block_side < 2 || w.points < 1 || w.rays < 1 || w.evaluations < 1 || w.repeats < 1)
    fail("bench throughput: the workload needs a block side >= 2 and at least one point, ray, evaluation, repeat");
  NativeInputs in{};
  in.capacity = kCapacity;
  in.evaluations = w.evaluations;
  RenderParams& p = in.params;
  p.kernel_family = BC_KERNEL_BLOB;
  p.field_mode = BC_MODE_SUM;
  p.method = BC_METHOD_NEWTON_INTERVAL;
  p.threshold = 0.5f;

  // A dense block of unit blob nodes in front of the camera (the local origin), along +z.
  SplitMix rng{7};
  const int n = w.block_side;
  const float side = static_cast<float>(n * kSpacing), z0 = 4;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        auto jitter = [&] { return static_cast<float>(kSpacing * 0.3 * (static_cast<float>(rng.uniform()) - 0.5)); };
        float x = static_cast<float>((a + 0.5) * kSpacing) - side / 2 + jitter();
        float y = static_cast<float>((b + 0.5) * kSpacing) - side / 2 + jitter();
        float z = z0 + static_cast<float>((c + 0.5) * kSpacing) + jitter();
        Node node{};
        node.centre_radius = {x, y, z, 1.f};
        node.strength_hull = {1.f, 1.f, 0.f, 1.f};
        in.nodes.push_back(node);
      }
  in.points.resize(w.points * 4);
  for (size_t i = 0; i < w.points; ++i) {
    in.points[4 * i] = (static_cast<float>(rng.uniform()) - 0.5f) * side;
    in.points[4 * i + 1] = (static_cast<float>(rng.uniform()) - 0.5f) * side;
    in.points[4 * i + 2] = z0 + static_cast<float>(rng.uniform()) * side;
    in.points[4 * i + 3] = 0;
  }
  // Rays from the origin through the block's front face (its inner 80%), each crossing it.
  std::vector<float> dirs(w.rays * 4);
  in.spans.resize(w.rays * 2);
  for (size_t r = 0; r < w.rays; ++r) {
    float x = (static_cast<float>(rng.uniform()) - 0.5f) * 0.8f * side, y = (static_cast<float>(rng.uniform()) - 0.5f) * 0.8f * side;
    float len = std::sqrt(x * x + y * y + z0 * z0);
    dirs[4 * r] = x / len, dirs[4 * r + 1] = y / len, dirs[4 * r + 2] = z0 / len, dirs[4 * r + 3] = 0;
    in.spans[2 * r] = len - 1;
    in.spans[2 * r + 1] = (len - 1) * (z0 + side) / z0 + 1;
  }
  native_gather(in, dirs);
  double cached_terms = 0;
  for (uint32_t c : in.ray_counts) cached_terms += c;
  const double brute_terms = static_cast<double>(w.points) * in.nodes.size();
  const double hot_terms = cached_terms * w.evaluations;
  if (log)
    std::printf("bench throughput: %zu unit blob nodes (a %d^3 block, spacing %.2f R); brute force: %zu points x "
                "every node; hot loop: %zu rays, %.1f cached nodes each (cache %d), %u field evaluations per ray\n",
                in.nodes.size(), n, kSpacing, w.points, w.rays, cached_terms / w.rays, kCapacity, w.evaluations);

  std::vector<ThroughputRow> rows;
  auto native_best = [&](auto fn, double& checksum) {
    double best = std::numeric_limits<double>::max();
    for (int r = 0; r <= w.repeats; ++r) {
      double s = fn(in, 2, checksum);
      if (r > 0) best = std::min(best, s);
    }
    return best;
  };
  ThroughputRow nb{"brute-force loop", "native C++ -O3 -march=native, 2 threads", brute_terms};
  nb.seconds = native_best(native_brute_seconds, nb.checksum);
  ThroughputRow nh{"hot loop (field_at)", "native C++ -O3 -march=native, 2 threads", hot_terms};
  nh.seconds = native_best(native_hot_seconds, nh.checksum);

  ThroughputRow nbd{"hot loop (bounds)", "native C++ -O3 -march=native, 2 threads", hot_terms};
  nbd.seconds = native_best(native_bound_seconds, nbd.checksum);

  std::map<std::string, std::string> defines = {{"BC_KERNEL", std::to_string(BC_KERNEL_BLOB)},
                                                {"BC_MODE", std::to_string(BC_MODE_SUM)},
                                                {"BC_METHOD", std::to_string(BC_METHOD_NEWTON_INTERVAL)},
                                                {"BC_RAY_CAPACITY", std::to_string(kCapacity)}};
  add_layout_defines(kernel_layout(rt.device_info()), defines);  // the render's layout
  cl_program program = rt.program("term_throughput.cl", defines);
  ClBuffer params, nodes, points, dir_buf, caches, counts, spans, out_brute, out_hot, out_bound;
  size_t total = 0;
  make(rt, params, sizeof p, &p, "render parameters", total);
  make(rt, nodes, in.nodes.size() * sizeof(Node), in.nodes.data(), "nodes", total);
  make(rt, points, in.points.size() * sizeof(float), in.points.data(), "points", total);
  make(rt, dir_buf, dirs.size() * sizeof(float), dirs.data(), "ray directions", total);
  make(rt, caches, w.rays * kCapacity * 4 * sizeof(float), nullptr, "ray caches", total);
  make(rt, counts, w.rays * sizeof(uint32_t), nullptr, "ray counts", total);
  make(rt, spans, in.spans.size() * sizeof(float), in.spans.data(), "ray spans", total);
  make(rt, out_brute, w.points * sizeof(float), nullptr, "brute-force sums", total);
  make(rt, out_hot, w.rays * sizeof(float), nullptr, "hot-loop sums", total);
  make(rt, out_bound, w.rays * sizeof(float), nullptr, "bound sums", total);
  ClKernel brute = make_kernel(program, "brute_terms"), gather = make_kernel(program, "gather_rays"),
           hot = make_kernel(program, "hot_terms"), bound = make_kernel(program, "hot_bounds");
  uint32_t node_count = static_cast<uint32_t>(in.nodes.size());
  set_args(brute.h, "brute_terms", params.h, points.h, nodes.h, node_count, out_brute.h);
  set_args(gather.h, "gather_rays", nodes.h, node_count, dir_buf.h, caches.h, counts.h);
  set_args(hot.h, "hot_terms", params.h, caches.h, counts.h, spans.h, w.evaluations, out_hot.h);
  set_args(bound.h, "hot_bounds", params.h, caches.h, counts.h, spans.h, w.evaluations, out_bound.h);

  ThroughputRow db{"brute-force loop", "device: " + rt.device_info().name, brute_terms};
  db.seconds = time_kernel(rt, brute.h, w.points, w.repeats);
  db.checksum = read_sum(rt, out_brute.h, w.points);
  time_kernel(rt, gather.h, w.rays, 0);
  std::vector<uint32_t> device_counts(w.rays);
  read_buffer(rt, counts.h, w.rays * sizeof(uint32_t), device_counts.data(), "ray counts");
  if (device_counts != in.ray_counts)
    fail("bench throughput: the device gathered other ray caches than the host (same ray_node_make code)");
  ThroughputRow dh{"hot loop (field_at)", "device: " + rt.device_info().name, hot_terms};
  dh.seconds = time_kernel(rt, hot.h, w.rays, w.repeats);
  dh.checksum = read_sum(rt, out_hot.h, w.rays);
  ThroughputRow dbd{"hot loop (bounds)", "device: " + rt.device_info().name, hot_terms};
  dbd.seconds = time_kernel(rt, bound.h, w.rays, w.repeats);
  dbd.checksum = read_sum(rt, out_bound.h, w.rays);
  // Same code, same inputs: the sums must agree to float rounding, or a side computed something else.
  auto agree = [](const ThroughputRow& a, const ThroughputRow& b) {
    return std::fabs(a.checksum - b.checksum) <= 1e-3 * std::max(1.0, std::fabs(a.checksum));
  };
  if (!agree(nb, db) || !agree(nh, dh) || !agree(nbd, dbd))
    fail("bench throughput: native and device results differ (brute ", nb.checksum, " vs ", db.checksum, ", hot ",
         nh.checksum, " vs ", dh.checksum, ", bounds ", nbd.checksum, " vs ", dbd.checksum, ")");
  rows = {nb, db, nh, dh, nbd, dbd};
  return rows;
}

void print_throughput_table(const std::vector<ThroughputRow>& rows)
{
  std::printf("  %-20s %-52s %12s %10s %10s %9s\n", "loop", "where", "terms", "best ms", "G terms/s", "vs native");
  for (const ThroughputRow& r : rows) {
    const ThroughputRow* native = nullptr;
    for (const ThroughputRow& n : rows)
      if (n.loop == r.loop && n.where.rfind("native", 0) == 0) native = &n;
    double ratio = native ? r.terms_per_second() / native->terms_per_second() : 0;
    std::printf("  %-20s %-52s %12.4g %10.3f %10.3f %9.3f\n", r.loop.c_str(), r.where.c_str(), r.terms, r.seconds * 1e3,
                r.terms_per_second() * 1e-9, ratio);
  }
  double brute_native = 0;
  for (const ThroughputRow& r : rows)
    if (r.loop == "brute-force loop" && r.where.rfind("native", 0) == 0) brute_native = r.terms_per_second();
  for (const ThroughputRow& r : rows)
    if (r.loop != "brute-force loop" && r.where.rfind("device", 0) == 0 && brute_native > 0)
      std::printf("bench throughput: device %s / native brute-force loop = %.3f\n", r.loop.c_str(),
                  r.terms_per_second() / brute_native);
}

}  // namespace bc
