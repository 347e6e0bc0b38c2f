#pragma once
// `blobcast bench throughput` (issue 4, item 5): node-kernel terms per second of the
// brute-force loop and of the render's hot loop (field_at over a ray's node cache), each run
// natively (C++ -O3 -march=native, 2 threads) and on the OpenCL device, from the same source.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cl/cl_runtime.h"
#include "core/shared_types_host.h"

namespace bc {

struct ThroughputWorkload {
  int block_side = 16;       // nodes per side of the dense block (spacing 0.55 R, unit blob nodes)
  size_t points = 16384;     // brute force: points, each summing every node
  size_t rays = 16384;       // hot loop: rays through the block
  uint32_t evaluations = 64; // hot loop: field evaluations per ray
  int repeats = 5;           // the fastest run is kept
};

struct ThroughputRow {
  std::string loop, where;
  double terms = 0;    // node-kernel terms per run
  double seconds = 0;  // fastest run
  double checksum = 0; // sum of the outputs, to compare native and device
  double terms_per_second() const { return seconds > 0 ? terms / seconds : 0; }
};

// The native side (host/bench/native_term_loops.cpp, built with -O3 -march=native).
struct NativeInputs {
  RenderParams params;
  std::vector<Node> nodes;
  std::vector<float> points;       // x y z w per point
  std::vector<float> ray_caches;   // RayNode records, BC_RAY_CAPACITY per ray (b, inv_r2, hq, s)
  std::vector<uint32_t> ray_counts;
  std::vector<float> spans;        // t0 t1 per ray
  uint32_t evaluations = 0;
  int capacity = 0;
};
double native_brute_seconds(const NativeInputs& in, int threads, double& checksum);
double native_bound_seconds(const NativeInputs& in, int threads, double& checksum);
double native_hot_seconds(const NativeInputs& in, int threads, double& checksum);
void native_gather(NativeInputs& in, const std::vector<float>& dirs);

std::vector<ThroughputRow> run_throughput(ClRuntime& runtime, const ThroughputWorkload& w, bool log);
void print_throughput_table(const std::vector<ThroughputRow>& rows);

}  // namespace bc
