#pragma once
// Everything one frame needs, derived from a scene: kernel parameters, camera-relative
// nodes (float for the device, double for the reference) and the per-tile node lists,
// binned on the host here or on the device by the renderer (device_binning.h).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include "core/page_aligned.h"
#include "core/ray_math_cpu.h"
#include "scene/scene.h"

namespace bc {

// Compressed per-tile node lists: tile t holds node_index[offset[t] .. offset[t+1]).
// Page-aligned, as the frame's nodes: the renderer's buffers wrap them in place on CPU devices.
struct TileBins {
  int tiles_x = 0, tiles_y = 0;
  PageAlignedVector<uint32_t> offset;
  PageAlignedVector<uint32_t> node_index;
  // Per entry, the pixels of its tile whose rays may meet the node's support: bit
  // (j % tile) * tile + (i % tile). Built for tiles of up to 8 (64 bits), where the kernel
  // skips an entry by its bit before it loads the node (BC_FEATURE_PIXEL_MASKS); else empty.
  PageAlignedVector<uint64_t> pixel_mask;
};

// The most entries any one tile's list has.
uint32_t longest_list(const TileBins& bins);

// bin_nodes builds pixel masks for tiles of up to kPixelMaskMaxTile pixels a side and lists of
// up to kPixelMaskMaxEntries entries in all (128 MiB of masks: beyond, the lists alone).
// Measured (README, "Pixel masks"): on the SPH frames more than half the entries a ray's
// scans looked at missed it; the masks made the render kernel 13% (bunny), 35% (dam break) and
// 39% (dense 10^5) faster, for 4-31 ms more binning.
constexpr int kPixelMaskMaxTile = 8;
constexpr size_t kPixelMaskMaxEntries = size_t{1} << 24;

// Where the tile lists are built: the host reference (bin_nodes, here) or the device
// (cl_kernels/bin_tiles.cl, in DeviceRenderer::render). Both give the same lists. Auto: the
// host up to kHostBinningMaxNodes nodes, the device beyond (prepare_frame decides).
enum class Binning { Host, Device, Auto };
// Measured on PoCL, whole process (README, "Start-up and output speed"): the host's binning
// took 0.2, 2 and 26 ms at 10^3, 10^4 and 10^5 nodes, and the device's needs its program
// loaded and seven kernels set up (~5 ms), so the host was faster up to 10^5 (3 nodes: 5 ms of
// an 80 ms render); at 10^6 the device's was (0.35 s of a 0.9 s render against 1.06 s).
constexpr size_t kHostBinningMaxNodes = 200000;
const char* binning_name(Binning b);
Binning parse_binning_name(const std::string& name, const std::string& where);

// Nodes that already live on the device (e.g. a simulation's particles), on the renderer's
// context: `count` world-space Node records, centre_radius.xyz the world position, .w the
// support radius R, strength_hull.x the strength s (the other fields are filled per frame on
// the device). `colors`, optional: one float4 per node, linear RGB (per-node colour).
// `median_radius`: the scale the tolerances are relative to (render.newton_tolerance,
// render.hit_tolerance); the host never sees the radii, so the caller gives it.
struct DeviceNodes {
  cl_mem world_nodes = nullptr;
  uint32_t count = 0;
  cl_mem colors = nullptr;
  double median_radius = 0;
};

struct FrameSetup {
  RenderParams params{};
  PageAlignedVector<Node> nodes;       // centres relative to the camera, float
  PageAlignedVector<cpu64::NodeT> nodes64;  // the same in double (64 bytes a node: huge pages past 2 MiB)
  PageAlignedVector<float4> node_colors;  // empty, or one linear RGB colour per node (material.color_by)
  TileBins bins;                       // filled when binning == Host
  Binning binning = Binning::Host;
  std::optional<DeviceNodes> device_nodes;  // then nodes, nodes64 and bins stay empty
  glm::dvec3 camera_position{0};
  double median_radius = 1;
  double binning_seconds = 0;          // host binning; the device's is in RenderStats
  // render.k_largest (0: exact) and render.ambient_resolution: the ambient grid's path
  // (render/ambient_render.h), which DeviceRenderer::render takes where a cell holds more than K.
  int k_largest = 0;
  int ambient_resolution = 64;

  size_t node_count() const { return device_nodes ? device_nodes->count : nodes.size(); }
  bool has_node_colors() const { return device_nodes ? device_nodes->colors != nullptr : !node_colors.empty(); }
};

// How tight the sum-mode hulls are (cl_kernels/node_setup.h). Overlap-counted: each node's
// hull is its solo sphere at the level T / (the positive nodes whose supports meet its own),
// counted for scenes of up to 20000 nodes where the count is cheap (in crowded scenes the hull
// is about the support anyway); rays that pass a node's support outside that sphere are
// certified misses without an interval search (107776 of the default scene's 262144 rays fell
// back before, 40526 after). Support: the hull is the support sphere, as for nodes already on
// the device, which are not counted.
enum class NodeHulls { OverlapCounted, Support };

// `scene` must be valid (validate_scene, after any overrides: app/render_job.h validates once).
// binning == Device leaves `bins` empty: DeviceRenderer::render bins on the device.
FrameSetup prepare_frame(const Scene& scene, Binning binning = Binning::Host, NodeHulls hulls = NodeHulls::OverlapCounted);

// A frame whose nodes are already on the device: `scene` gives camera, field, material and
// render settings and must have no nodes of its own. Always binned on the device; the hulls
// are the supports (NodeHulls::Support): the same nodes prepared on the host that way render
// the same pixels.
FrameSetup prepare_frame(const Scene& scene, const DeviceNodes& nodes);

// Radius fraction sqrt(q) at which s * k(q) = level, or 0 when s * k never reaches it (double).
double solo_radius_fraction(const RenderParams& params, double strength, double level);

// The screen-space pixel rectangle [i0, i1] x [j0, j1] whose rays may meet a sphere
// (camera-relative centre), in double (tile_bounds.h); false when no pixel's ray can.
bool sphere_pixel_bounds(const RenderParams& params, glm::dvec3 centre, double radius, int& i0, int& i1,
                         int& j0, int& j1);

// Node indices front to back by the depth along the view axis where each support begins
// (node_depth_key of the float node, ties by index): the order every node list handed to the
// ray math must have (it stops gathering early).
std::vector<uint32_t> depth_order(const RenderParams& params, const PageAlignedVector<cpu64::NodeT>& nodes);

// The host binning: each node's rectangle from tile_bounds.h in float, exactly as the device.
// With `threads` 2 and kBinningThreadEntries entries or more, two threads fill two bands of tile
// rows (the same lists and masks as one).
TileBins bin_nodes(const RenderParams& params, const PageAlignedVector<cpu64::NodeT>& nodes, int threads = 2);
constexpr uint64_t kBinningThreadEntries = uint64_t{1} << 18;

// Build-time defines that pick the frame's kernel variant (kernel, mode, method, ray cache
// size from the longest tile list, per-node colour).
std::map<std::string, std::string> variant_defines(const FrameSetup& frame, uint32_t longest_list);
std::map<std::string, std::string> variant_defines(const FrameSetup& frame);  // longest from frame.bins
// The defines variant_defines will most likely give the scene's frame, before it is prepared
// (volumes resolved, tiles binned): every node taken as one tile's, masks as bin_nodes builds
// them. A guess, to load the variant early (RenderSession::expect_variant); a wrong one costs
// that load only.
std::map<std::string, std::string> expected_variant_defines(const Scene& scene, Binning binning);

}  // namespace bc
