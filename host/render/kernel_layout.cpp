#include "render/kernel_layout.h"

#include <cstdlib>

#include "core/error.h"

namespace bc {

KernelLayout kernel_layout_for(const std::string& platform, const std::string& type)
{
  // Measured (README, "Performance portability"): the 24k-particle SPH frame on this Xeon,
  // PoCL 8 lanes faster than 1, Intel's CPU runtime 1 lane several times faster than 8.
  KernelLayout k;
  if (platform.find("Portable Computing Language") != std::string::npos && type == "CPU") {
    k.work_item_lanes = 8;
    k.reason = "PoCL CPU: vectorises loops inside a work-item";
  } else {
    k.work_item_lanes = 1;
    k.reason = platform + " " + type + ": vectorises across work-items";
  }
  return k;
}

KernelLayout kernel_layout(const DeviceInfo& device)
{
  KernelLayout k = kernel_layout_for(device.platform, device.type);
  if (const char* env = std::getenv("BLOBCAST_WORK_ITEM_LANES"); env && *env) {
    std::string v = env;
    if (v != "1" && v != "2" && v != "4" && v != "8" && v != "16")
      fail("$BLOBCAST_WORK_ITEM_LANES: '", v, "' is not one of 1, 2, 4, 8, 16 (partial sums per work-item)");
    k.work_item_lanes = std::atoi(v.c_str());
    k.reason = "forced by $BLOBCAST_WORK_ITEM_LANES";
  }
  return k;
}

}  // namespace bc
