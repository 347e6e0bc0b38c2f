#pragma once
// Renders a prepared frame on the OpenCL device, or with the host reference (the same
// ray math compiled as C++), into per-pixel results and, for display, 8-bit sRGB.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "cl/cl_runtime.h"
#include "core/rendered_image.h"
#include "render/frame_setup.h"

namespace bc {

// Counts statuses, fallbacks and evaluations.
RenderStats summarize(const PageAlignedVector<PixelResult>& pixels);

// What a device render delivers besides (or instead of) the per-pixel results.
struct RenderOutputs {
  bool read_pixels = true;  // PixelResults into RenderedImage::pixels (and the stats counted from them)
  // 8-bit sRGB RGBA, opaque, row-major, top row first: byte for byte what `render -o x.png`
  // writes (one encoding, cl_kernels/color_encoding.h). Only these bytes come back.
  std::vector<uint8_t>* rgba8 = nullptr;
  // A CL image on the renderer's context, CL_RGBA / CL_UNORM_INT8 (a GL_RGBA8 texture from
  // clCreateFromGLTexture, acquired by the caller): gets the same sRGB bytes, never leaving
  // the device. width x height of the frame.
  cl_mem gl_image = nullptr;
};

class DeviceRenderer {
 public:
  explicit DeviceRenderer(ClRuntime& runtime) : runtime_(runtime) {}
  // Bins on the device when frame.binning is Device or its nodes are on the device.
  RenderedImage render(const FrameSetup& frame, const RenderOutputs& outputs = {});
  // The render variant's build options (the -D defines) of the last render, for the log.
  const std::string& build_options() const { return build_options_; }
  ClRuntime& runtime() const { return runtime_; }

 private:
  ClRuntime& runtime_;
  std::string build_options_;
};

// The render kernel's variant on `runtime`: the frame's defines (variant_defines) with the
// device's loop layout, tile staging where a work-group can be a tile, and the variant that
// writes only the 8-bit image.
std::map<std::string, std::string> render_program_defines(std::map<std::string, std::string> frame_defines,
                                                          int tile_size, bool image_only, const ClRuntime& runtime);
// That variant from the on-disk program cache, ahead of its render (never compiled: false when
// it is not cached); the render then finds it in memory.
bool load_cached_render_variant(ClRuntime& runtime, const std::map<std::string, std::string>& frame_defines,
                                int tile_size, bool image_only);

enum class Precision { Float, Double };

// The host reference. brute_force: every node for every ray (also checks the binning);
// otherwise the tile lists, exactly as the device sees them (host-binned when the frame was
// prepared for device binning). Frames of device nodes have no host copy: it fails.
struct ReferenceImage {
  RenderedImage image;
  std::vector<double> depth;  // t in the reference's precision
};
ReferenceImage render_reference(const FrameSetup& frame, Precision precision, bool brute_force = true,
                                int threads = 2);

}  // namespace bc
