#pragma once
// Tile binning on the device (cl_kernels/bin_tiles.cl): count, exclusive prefix sum, fill,
// then each tile's list sorted by (depth key, node index), the order the host's bin_nodes
// gives and ray_gather relies on. Lists are sized from the counts: any overlap depth works
// and no node is ever dropped. Also the preparation of nodes that already live on the device.
#include <cstdint>
#include <map>
#include <string>

#include <glm/glm.hpp>

#include "cl/cl_runtime.h"
#include "render/frame_setup.h"

namespace bc {

struct DeviceTileBins {
  ClBuffer offsets;     // uint, tiles + 1: tile t holds node_index[offsets[t] .. offsets[t+1])
  ClBuffer node_index;  // uint, `total` of them
  uint64_t total = 0;
  uint32_t longest = 0;  // the longest list (picks the ray cache's size)
  double seconds = 0;    // count to sorted lists, waited for (build excluded)
};

// The defines bin_tiles.cl is built with: the kernel profile and mode (node_setup.h needs k).
std::map<std::string, std::string> binning_defines(const RenderParams& params);

// Bins `count` camera-relative nodes already on the device. `params`: the frame's
// RenderParams in a device buffer. device_bytes adds up this frame's buffers (make_buffer).
DeviceTileBins bin_on_device(ClRuntime& rt, const RenderParams& p, cl_mem params, cl_mem nodes, uint32_t count,
                             size_t& device_bytes);

// Copies device lists back into the host's layout (tests, comparisons with bin_nodes).
TileBins read_device_bins(ClRuntime& rt, const DeviceTileBins& bins, const RenderParams& p);

// World-space nodes (centre_radius.xyz world position, .w R; strength_hull.x s) to the
// camera-relative nodes of the ray math, hull, solo radius and 1/R^2 filled in (node_setup.h),
// written to `out` (count Nodes). The camera position is rounded to float first.
void prepare_device_nodes(ClRuntime& rt, const RenderParams& p, cl_mem params, cl_mem world, uint32_t count,
                          glm::dvec3 camera_position, cl_mem out);

}  // namespace bc
