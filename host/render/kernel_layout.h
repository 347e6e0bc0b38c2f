#pragma once
// How the render kernel lays out its hot loops for a device (cl_kernels/ray_math.h):
// BC_WORK_ITEM_LANES partial sums inside one work-item. PoCL's CPU drivers vectorise loops
// inside a work-item, so 8 lanes there fill the SIMD unit; implementations that vectorise
// across work-items (Intel's CPU runtime, every GPU) already spread work-items over their
// SIMD lanes, and in-item lanes only cost registers: they get 1. Chosen from the platform and
// the device type, deterministically; $BLOBCAST_WORK_ITEM_LANES overrides it (1, 2, 4, 8 or 16).
#include <string>

#include "cl/cl_runtime.h"

namespace bc {

struct KernelLayout {
  int work_item_lanes = 8;
  std::string reason;  // why, for the log: "PoCL CPU: vectorises inside a work-item", ...
};

// From the device alone, then the override (a bad override fails naming the variable).
KernelLayout kernel_layout(const DeviceInfo& device);
// The rule itself: platform name and device type ("CPU", "GPU", ...), no override.
KernelLayout kernel_layout_for(const std::string& platform, const std::string& type);

}  // namespace bc
