#pragma once
// Everything one frame needs, derived from a scene: kernel parameters, camera-relative
// nodes (float for the device, double for the reference) and the per-tile node lists.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/ray_math_cpu.h"
#include "scene/scene.h"

namespace bc {

// Compressed per-tile node lists: tile t holds node_index[offset[t] .. offset[t+1]).
struct TileBins {
  int tiles_x = 0, tiles_y = 0;
  std::vector<uint32_t> offset;
  std::vector<uint32_t> node_index;
};

struct FrameSetup {
  RenderParams params{};
  std::vector<Node> nodes;             // centres relative to the camera, float
  std::vector<cpu64::NodeT> nodes64;   // the same in double
  TileBins bins;
  double median_radius = 1;
  double binning_seconds = 0;
};

FrameSetup prepare_frame(const Scene& scene);

// Radius fraction sqrt(q) at which s * k(q) = level, or 0 when s * k never reaches it.
double solo_radius_fraction(const RenderParams& params, double strength, double level);

// The screen-space pixel rectangle [i0, i1] x [j0, j1] whose rays may meet a sphere
// (camera-relative centre); false when no pixel's ray can.
bool sphere_pixel_bounds(const RenderParams& params, glm::dvec3 centre, double radius, int& i0, int& i1,
                         int& j0, int& j1);

// Node indices front to back by the depth along the view axis where each support begins:
// the order every node list handed to the ray math must have (it stops gathering early).
std::vector<uint32_t> depth_order(const RenderParams& params, const std::vector<cpu64::NodeT>& nodes);

TileBins bin_nodes(const RenderParams& params, const std::vector<cpu64::NodeT>& nodes);

// Build-time defines that pick the frame's kernel variant (kernel, mode, method, ray cache size).
std::map<std::string, std::string> variant_defines(const FrameSetup& frame);

}  // namespace bc
