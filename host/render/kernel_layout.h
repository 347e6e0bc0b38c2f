#pragma once
// How the per-ray kernels lay out their work for a device (cl_kernels/ray_math.h):
// BC_WORK_ITEM_LANES partial sums inside one work-item, and for Intel's CPU compiler
// BC_INTEL_VEC_LEN_HINT (the kernel attribute intel_vec_len_hint(N); 1: one work-item per SIMD
// thread). PoCL's CPU drivers vectorise loops inside a work-item, so 8 lanes there fill the SIMD
// unit. Intel's CPU compiler vectorises across work-items unless told not to; with the hint and
// 8 lanes it ran every profile measured faster (README, "More than one OpenCL", the measured
// table). Implementations that can only vectorise across work-items (GPUs) get
// 1 lane: in-item lanes would only cost registers. Chosen from the platform and the device type,
// deterministically; $BLOBCAST_WORK_ITEM_LANES (1, 2, 4, 8 or 16) and
// $BLOBCAST_INTEL_VEC_LEN_HINT (0: none, or 1, 4, 8, 16) override it. The render kernel's tile
// staging likewise, from the measured table, and $BLOBCAST_TILE_STAGING (0: none, or a
// capacity 16, 64, 256, 1024) overrides it; a capacity is cut to what the device's local
// memory holds. Intel's CPU compiler also gets its dots by components and the gather out of
// line ($BLOBCAST_DOT_BY_COMPONENTS and $BLOBCAST_GATHER_OUT_OF_LINE, 0 or 1, override them).
#include <map>
#include <string>

#include "cl/cl_runtime.h"

namespace bc {

struct KernelLayout {
  int work_item_lanes = 8;
  int intel_vec_len_hint = 0;  // 0: no attribute
  // Nodes of a tile list the render's work-group stages in local memory (BC_TILE_STAGE_CAPACITY,
  // cl_kernels/tile_stage.h); 0: none, the rays read the list in global memory.
  int tile_stage_capacity = 0;
  // BC_DOT_BY_COMPONENTS (cl_kernels/device_compat.h): the kernels' 3-vector dots written as
  // products and sums, the bits of PoCL's dot; Intel's CPU compiler makes a dpps of dot.
  bool dot_by_components = false;
  // BC_GATHER_OUT_OF_LINE (cl_kernels/ray_math.h): the tile scan's gather kept out of the
  // kernel's body, with registers of its own; Intel's CPU compiler inlines it.
  bool gather_out_of_line = false;
  std::string reason;          // why, for the log: "PoCL CPU: vectorises loops inside a work-item", ...
};

// Local memory per staged node: the Node and its depth key.
constexpr int kTileStageBytesPerNode = 36;

// From the device, then the overrides (a bad override fails naming the variable).
KernelLayout kernel_layout(const DeviceInfo& device);
// The rule itself: platform name and device type ("CPU", "GPU", ...), no override.
KernelLayout kernel_layout_for(const std::string& platform, const std::string& type);
// The layout's build-time defines, added to a kernel variant's (the loop layout only: the
// render's staging define needs a work-group per tile, which the renderer adds).
void add_layout_defines(const KernelLayout& layout, std::map<std::string, std::string>& defines);
// The render kernel's staging define, for a layout that stages.
void add_tile_staging_define(const KernelLayout& layout, std::map<std::string, std::string>& defines);
// One line for `blobcast devices`: "8 work-item lanes (PoCL CPU: ...)".
std::string layout_summary(const KernelLayout& layout);
// The device's layout for `blobcast devices`.
std::string device_layout_summary(const DeviceInfo& device);

}  // namespace bc
