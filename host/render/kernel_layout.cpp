#include "render/kernel_layout.h"

#include <cstdlib>

#include "core/error.h"
#include "core/shared_types_host.h"

static_assert(bc::kTileStageBytesPerNode == sizeof(Node) + sizeof(float),
              "the stage holds each node and its depth key (cl_kernels/tile_stage.h)");

namespace bc {
namespace {

// $name, when set and not empty, as one of `allowed`; -1 when unset.
int override_from(const char* name, std::initializer_list<int> allowed, const char* meaning)
{
  const char* env = std::getenv(name);
  if (!env || !*env) return -1;
  std::string v = env, list;
  for (int a : allowed) {
    if (v == std::to_string(a)) return a;
    list += (list.empty() ? "" : ", ") + std::to_string(a);
  }
  fail("$", name, ": '", v, "' is not one of ", list, " (", meaning, ")");
}

}  // namespace

KernelLayout kernel_layout_for(const std::string& platform, const std::string& type)
{
  // Measured (README, "More than one OpenCL"): on this Xeon, PoCL is fastest with 8 lanes, and
  // so is Intel's CPU runtime with intel_vec_len_hint(1) (one work-item per SIMD thread) for
  // every profile since the caches' block pruning and windows of 32 (fbcc2b1): SPH frames (cubic)
  // 1.2-1.8x, bench scale's blocks (blob) 1.5-2x and the default scene (poly6) 1.3x faster than
  // across work-items with 1 lane, which had been faster on the SPH frames and the blocks before
  // (the rule then depended on the field's profile).
  // Tile staging (cl_kernels/tile_stage.h) stays off everywhere: on both CPU runtimes the
  // staged scans measured no faster than the global ones (README, the table), within the noise
  // of a loaded machine; $BLOBCAST_TILE_STAGING turns it on.
  KernelLayout k;
  bool intel_cpu = platform.find("Intel(R) OpenCL") != std::string::npos && type == "CPU";
  if (platform.find("Portable Computing Language") != std::string::npos && type == "CPU") {
    k.reason = "PoCL CPU: vectorises loops inside a work-item";
  } else if (intel_cpu) {
    // Its dot is a dpps, microcoded on AMD's cores: by components its renders ran 4-8%
    // faster on an EPYC (README, 2026-12-23 night), the same pixels. PoCL's code for dot is
    // the products and sums already, and its schedule for the written-out ones measured 1%
    // slower, so it keeps dot. It also inlines the gather into the kernel, whose registers
    // its scan then lacks: out of line, 1-6% faster on the same scenes.
    k.intel_vec_len_hint = 1;
    k.dot_by_components = true;
    k.gather_out_of_line = true;
    k.reason = "Intel CPU: intel_vec_len_hint(1), loops inside a work-item vectorised, dots by components, "
               "gather out of line (measured table)";
  } else {
    k.work_item_lanes = 1;
    k.reason = platform + " " + type + ": vectorises across work-items";
  }
  return k;
}

KernelLayout kernel_layout(const DeviceInfo& device)
{
  KernelLayout k = kernel_layout_for(device.platform, device.type);
  int lanes = override_from("BLOBCAST_WORK_ITEM_LANES", {1, 2, 4, 8, 16}, "partial sums per work-item");
  int hint = override_from("BLOBCAST_INTEL_VEC_LEN_HINT", {0, 1, 4, 8, 16}, "0: no intel_vec_len_hint attribute");
  int stage = override_from("BLOBCAST_TILE_STAGING", {0, 16, 64, 256, 1024}, "0: none, else nodes staged per tile");
  int dots = override_from("BLOBCAST_DOT_BY_COMPONENTS", {0, 1}, "1: dots as products and sums, 0: OpenCL's dot");
  int gather = override_from("BLOBCAST_GATHER_OUT_OF_LINE", {0, 1}, "1: the gather a function of its own, 0: inlined");
  if (lanes >= 0) k.work_item_lanes = lanes;
  if (hint >= 0) k.intel_vec_len_hint = hint;
  if (stage >= 0) k.tile_stage_capacity = stage;
  if (dots >= 0) k.dot_by_components = dots == 1;
  if (gather >= 0) k.gather_out_of_line = gather == 1;
  if (lanes >= 0 || hint >= 0)
    k.reason = "forced by $BLOBCAST_WORK_ITEM_LANES / $BLOBCAST_INTEL_VEC_LEN_HINT";
  if (stage >= 0) k.reason += "; staging forced by $BLOBCAST_TILE_STAGING";
  if (dots >= 0) k.reason += "; dots forced by $BLOBCAST_DOT_BY_COMPONENTS";
  if (gather >= 0) k.reason += "; gather forced by $BLOBCAST_GATHER_OUT_OF_LINE";
  // The stage takes at most half the device's local memory (the rest is the compiler's), in
  // powers of two: a GPU's 48 KiB holds 512 nodes.
  cl_ulong local_bytes = 0;
  if (k.tile_stage_capacity > 0 &&
      clGetDeviceInfo(device.device_id, CL_DEVICE_LOCAL_MEM_SIZE, sizeof local_bytes, &local_bytes, nullptr) == CL_SUCCESS)
    while (k.tile_stage_capacity > 0 && static_cast<cl_ulong>(k.tile_stage_capacity) * kTileStageBytesPerNode > local_bytes / 2)
      k.tile_stage_capacity /= 2;
  if (k.tile_stage_capacity < 16) k.tile_stage_capacity = 0;  // too small to pay for the barrier
  return k;
}

void add_layout_defines(const KernelLayout& layout, std::map<std::string, std::string>& defines)
{
  defines["BC_WORK_ITEM_LANES"] = std::to_string(layout.work_item_lanes);
  if (layout.intel_vec_len_hint > 0) defines["BC_INTEL_VEC_LEN_HINT"] = std::to_string(layout.intel_vec_len_hint);
  if (layout.dot_by_components) defines["BC_DOT_BY_COMPONENTS"] = "1";
  if (layout.gather_out_of_line) defines["BC_GATHER_OUT_OF_LINE"] = "1";
}

void add_tile_staging_define(const KernelLayout& layout, std::map<std::string, std::string>& defines)
{
  if (layout.tile_stage_capacity > 0) defines["BC_TILE_STAGE_CAPACITY"] = std::to_string(layout.tile_stage_capacity);
}

std::string layout_summary(const KernelLayout& layout)
{
  return std::to_string(layout.work_item_lanes) + (layout.work_item_lanes == 1 ? " work-item lane" : " work-item lanes") +
         (layout.intel_vec_len_hint ? ", intel_vec_len_hint(" + std::to_string(layout.intel_vec_len_hint) + ")" : "") +
         (layout.dot_by_components ? ", dots by components" : "") +
         (layout.gather_out_of_line ? ", gather out of line" : "") +
         (layout.tile_stage_capacity ? ", tile lists of up to " + std::to_string(layout.tile_stage_capacity) +
                                           " nodes staged in local memory"
                                     : "") +
         " (" + layout.reason + ")";
}

std::string device_layout_summary(const DeviceInfo& device) { return layout_summary(kernel_layout(device)); }

}  // namespace bc
