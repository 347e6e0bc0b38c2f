#pragma once
// Renders a prepared frame on the OpenCL device, or with the host reference (the same
// ray math compiled as C++), into per-pixel results.
#include <string>
#include <vector>

#include "cl/cl_runtime.h"
#include "render/frame_setup.h"

namespace bc {

struct RenderStats {
  double binning_seconds = 0;
  double kernel_seconds = 0;  // dispatch to results on the host, build excluded
  double build_seconds = 0;
  size_t rays = 0, hits = 0, newton_hits = 0, interval_hits = 0, unresolved = 0;
  size_t fell_back = 0, streamed = 0;
  double mean_evaluations = 0, mean_iterations = 0;
  size_t tile_entries = 0;
};

struct RenderedImage {
  int width = 0, height = 0;
  std::vector<PixelResult> pixels;  // row-major, j from the top
  RenderStats stats;
};

// Counts statuses, fallbacks and evaluations.
RenderStats summarize(const std::vector<PixelResult>& pixels);

class DeviceRenderer {
 public:
  explicit DeviceRenderer(ClRuntime& runtime) : runtime_(runtime) {}
  RenderedImage render(const FrameSetup& frame);
  const std::string& build_options() const { return runtime_.last_build_options(); }

 private:
  ClRuntime& runtime_;
};

enum class Precision { Float, Double };

// The host reference. brute_force: every node for every ray (also checks the binning);
// otherwise the tile lists, exactly as the device sees them.
struct ReferenceImage {
  RenderedImage image;
  std::vector<double> depth;  // t in the reference's precision
};
ReferenceImage render_reference(const FrameSetup& frame, Precision precision, bool brute_force = true,
                                int threads = 2);

}  // namespace bc
