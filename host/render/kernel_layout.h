#pragma once
// How the per-ray kernels lay out their work for a device (cl_kernels/ray_math.h):
// BC_WORK_ITEM_LANES partial sums inside one work-item, and for Intel's CPU compiler
// BC_INTEL_VEC_LEN_HINT=1 (the kernel attribute intel_vec_len_hint(1)): one work-item per SIMD
// thread. PoCL's CPU drivers vectorise loops inside a work-item, so 8 lanes there fill the SIMD
// unit. Intel's CPU compiler vectorises across work-items unless told not to; rays diverge, and
// with the hint it vectorises the lane loops as PoCL does. Implementations that can only
// vectorise across work-items (GPUs) get 1 lane: in-item lanes would only cost registers.
// Chosen from the platform and the device type, deterministically; $BLOBCAST_WORK_ITEM_LANES
// (1, 2, 4, 8 or 16) and $BLOBCAST_INTEL_VEC_LEN_HINT (0: none, or 1) override it.
#include <map>
#include <string>

#include "cl/cl_runtime.h"

namespace bc {

struct KernelLayout {
  int work_item_lanes = 8;
  int intel_vec_len_hint = 0;  // 0: no attribute
  std::string reason;          // why, for the log: "PoCL CPU: vectorises loops inside a work-item", ...
};

// From the device alone, then the overrides (a bad override fails naming the variable).
KernelLayout kernel_layout(const DeviceInfo& device);
// The rule itself: platform name and device type ("CPU", "GPU", ...), no override.
KernelLayout kernel_layout_for(const std::string& platform, const std::string& type);
// The layout's build-time defines, added to a kernel variant's.
void add_layout_defines(const KernelLayout& layout, std::map<std::string, std::string>& defines);
// One line for `blobcast devices`: "8 work-item lanes (PoCL CPU: ...)".
std::string layout_summary(const KernelLayout& layout);

}  // namespace bc
