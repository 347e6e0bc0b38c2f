#pragma once
// Renders with render.k_largest: the ambient grid built on the device (render/ambient_grid.h)
// and render_ambient.cl walking it, or the host reference of the same approximate field.
#include <string>

#include "render/ambient_grid.h"
#include "render/renderer.h"

namespace bc {

AmbientOptions ambient_options(const FrameSetup& frame, bool force = false);

// What DeviceRenderer::render calls when frame.k_largest > 0. used == false: no cell holds
// more than K nodes, so nothing was built past the count pass and the caller renders exactly;
// summary says which, for the log, either way.
struct AmbientRender {
  bool used = false;
  RenderedImage image;  // stats.kernel_seconds: the render; stats.ambient_build_seconds: the grid
  std::string summary;
  double grid_seconds = 0;
};
AmbientRender render_with_ambient_grid(ClRuntime& runtime, const FrameSetup& frame, bool force = false);

// The render pass alone on a built grid.
RenderedImage render_on_ambient_grid(ClRuntime& runtime, const FrameSetup& frame, const DeviceAmbientGrid& grid);

// The host reference of the approximate field on a (downloaded or host-built) grid, in float
// like the device (cpu32), over `threads` threads.
ReferenceImage render_ambient_reference(const FrameSetup& frame, const AmbientGrid& grid, int threads = 2);

// F~ at a camera-relative point (cpu32), for the error of the approximation.
double ambient_field_at(const FrameSetup& frame, const AmbientGrid& grid, glm::dvec3 x);

// `blobcast render --reference`: the exact field in double (tile lists), or with k_largest > 0
// and a cell over K the approximate field on a host-built grid (cpu32); stats.ambient_summary
// says which.
RenderedImage render_host_reference(const FrameSetup& frame);

}  // namespace bc
