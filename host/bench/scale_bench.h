#pragma once
// The scaling benchmark behind `blobcast bench scale`: generated scenes of 10^2..10^6 `blob`
// nodes (a dense SPH-like block and a sparse cloud), rendered tiled and brute force (every
// node for every ray), optionally against POV-Ray's `blob` primitive (bench/povray_peer.h).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cl/cl_runtime.h"
#include "scene/scene.h"

namespace bc {

enum class ScaleLayout { Dense, Sparse };
const char* layout_name(ScaleLayout layout);

// Deterministic (own splitmix64, no std distributions). Dense: unit `blob` nodes (R = 1,
// s = 1) on a jittered grid of spacing 0.55 R (jitter +-0.15 spacing per axis), an
// nx x nx x nz block, nx = ceil(cbrt N). Sparse: centres uniform in a ball of radius
// cbrt(80 N) R, so a node's support meets another's about 0.1 times on average.
// Both: kernel blob, mode sum, T = 0.5, frame_nodes' camera at size x size.
Scene scale_scene(ScaleLayout layout, size_t n, int size, uint64_t seed = 1);

// Overlap of a node set, sampled at up to `samples` node centres: how many supports cover
// each centre (its own included), and the fraction of nodes whose support meets another's.
struct LayoutOverlap {
  double mean_cover = 0;
  double median_cover = 0;
  double overlapping_fraction = 0;
};
LayoutOverlap layout_overlap(const std::vector<SceneNode>& nodes, size_t samples = 4000);

struct ScaleOptions {
  std::vector<size_t> counts{100, 1000, 10000, 100000};
  std::vector<ScaleLayout> layouts{ScaleLayout::Dense, ScaleLayout::Sparse};
  int size = 512;
  int repeats = 3;
  size_t brute_max = 10000;    // brute force only up to this N
  std::string povray;          // the povray executable; "" skips the peer
  size_t povray_min = 10000;   // POV-Ray renders dense rows with N >= this
  std::string povray_dir;      // its scene/output files ("" : a temporary folder)
  bool verbose = true;
};

struct ScaleRow {
  size_t n = 0;
  ScaleLayout layout = ScaleLayout::Dense;
  int width = 0, height = 0;
  double render_ms = 0;   // fastest kernel time (dispatch to results) of `repeats` after a warm-up
  double binning_ms = 0;  // FrameSetup::binning_seconds
  double device_binning_ms = 0;  // the same lists built on the device (bin_tiles.cl), fastest of `repeats`
  double mrays_per_s = 0; // rays / render time
  double evaluations_per_ray = 0;
  size_t tile_entries = 0;
  size_t hits = 0, unresolved = 0;
  size_t device_bytes = 0;  // params + nodes + tile offsets + tile lists + pixel results
  double vm_hwm_mib = 0;    // the process's VmHWM after the row
  // brute force: one tile covering the image
  bool brute = false;
  double brute_render_ms = 0, brute_binning_ms = 0, brute_evaluations_per_ray = 0;
  double brute_ratio = 0;        // (brute render + binning) / (tiled render + binning)
  size_t brute_mask_diff = 0;    // pixels where one hits and the other misses
  // POV-Ray
  bool povray = false;
  double povray_seconds = 0;     // whole-process wall time
  double povray_ratio = 0;       // povray_seconds / (tiled render + binning)
  size_t povray_mask_diff = 0;
  size_t povray_hits = 0;
};

std::vector<ScaleRow> run_scale(ClRuntime& runtime, const ScaleOptions& options);

void print_scale_table(const std::vector<ScaleRow>& rows);
void write_scale_csv(const std::string& path, const std::vector<ScaleRow>& rows);

// VmHWM of this process in MiB (0 where /proc/self/status cannot be read).
double peak_resident_mib();

}  // namespace bc
