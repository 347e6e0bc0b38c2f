#pragma once
// The ambient grid of render.k_largest (the poster's approximation; the field math is in
// cl_kernels/ambient_field.h): built on the OpenCL device by cl_kernels/ambient_grid.cl, or
// on the host by the same BC_FN functions (for the tests). A frame whose cells all hold
// <= K nodes needs no grid: the device stops after the count pass and the exact path runs.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "cl/cl_runtime.h"
#include "render/frame_setup.h"

namespace bc {

// K (kMaxKLargest) and the resolution (kMaxAmbientResolution) are limited in scene/scene.h.
static_assert(kMaxKLargest <= BC_AMBIENT_CAPACITY, "the host reference's per-cell arrays hold K nodes");
inline constexpr size_t kMaxAmbientCells = size_t(1) << 25;
inline constexpr size_t kMaxAmbientEntries = size_t(1) << 28;  // node-cell pairs (1 GiB of lists)

struct AmbientOptions {
  int k_largest = 8;
  int resolution = 64;
  bool force = false;  // build even where no cell has more than K nodes (tests)
};

// The grid over the nodes' supports (camera-relative): cell side = longest extent / resolution.
// Fails naming render.ambient_resolution when the grid or its lists would be too large.
AmbientGridInfo ambient_grid_geometry(const FrameSetup& frame, const AmbientOptions& options);

// The grid on the host: the arrays ambient_field.h describes.
struct AmbientGrid {
  AmbientGridInfo info{};
  bool built = false;          // false: no cell over K (and not forced); only max_overlap is set
  uint32_t max_overlap = 0;    // the most nodes whose supports meet one cell
  size_t cells_over_k = 0;
  std::vector<uint32_t> cell_offset;  // cells + 1
  std::vector<uint32_t> cell_nodes;
  std::vector<uint32_t> cell_slot;    // cells (+1: the scan's total, unused)
  std::vector<float> corners;         // 8 per cell over K
  size_t cells() const { return size_t(info.nx) * info.ny * info.nz; }
};

// The same grid computed on the host (single thread), cpu32: for the tests.
AmbientGrid build_ambient_grid_host(const FrameSetup& frame, const AmbientOptions& options);

// The grid on the device; its buffers stay there for render_ambient.cl.
class DeviceAmbientGrid {
 public:
  DeviceAmbientGrid(ClRuntime& runtime, const FrameSetup& frame, const AmbientOptions& options);
  DeviceAmbientGrid(const DeviceAmbientGrid&) = delete;
  DeviceAmbientGrid& operator=(const DeviceAmbientGrid&) = delete;

  bool built() const { return built_; }
  const AmbientGridInfo& info() const { return info_; }
  uint32_t max_overlap() const { return max_overlap_; }
  size_t cells_over_k() const { return cells_over_k_; }
  size_t entries() const { return entries_; }
  double seconds() const { return seconds_; }  // the whole build (or the count pass alone)
  size_t device_bytes() const { return bytes_; }
  std::string summary() const;  // one line for the render log

  // The buffers render_ambient.cl reads.
  cl_mem params() const { return params_.h; }
  cl_mem info_buffer() const { return info_buf_.h; }
  cl_mem nodes() const { return nodes_.h; }
  cl_mem cell_offset() const { return offset_.h; }
  cl_mem cell_nodes() const { return list_.h; }
  cl_mem cell_slot() const { return slot_.h; }
  cl_mem corners() const { return corners_.h; }

  AmbientGrid download() const;  // reads the arrays back (tests)

 private:
  void build(const FrameSetup& frame, const AmbientOptions& options);
  ClRuntime& rt_;
  AmbientGridInfo info_{};
  bool built_ = false;
  bool nodes_bound_ = false;  // max_overlap_ is the node count, at most K: the count pass was skipped
  uint32_t max_overlap_ = 0;
  size_t cells_over_k_ = 0, entries_ = 0, bytes_ = 0;
  double seconds_ = 0;
  ClBuffer params_, info_buf_, nodes_, offset_, list_, slot_, corners_;
};

// Build-time defines of ambient_grid.cl and render_ambient.cl: the frame's variant plus
// BC_AMBIENT_CAPACITY, the smallest power of two >= K (at least 4).
std::map<std::string, std::string> ambient_defines(const FrameSetup& frame, int k_largest);

}  // namespace bc
