#pragma once
// How rendered frames reach the window. gl-interop: the OpenCL context is shared with the
// OpenGL context (cl_khr_gl_sharing) and frames go into a GL texture on the device;
// pixel-buffer: frames come to the host as 8-bit sRGB RGBA and are uploaded through a
// pixel-unpack buffer (PBO). Either way the texture holds exactly the bytes of the PNG that
// `blobcast render` writes, row 0 the top of the image.
#include <memory>
#include <string>

#define GLFW_INCLUDE_GLEXT
#include <GLFW/glfw3.h>

#include "cl/cl_runtime.h"
#include "render/frame_setup.h"
#include "render/renderer.h"

namespace bc {

enum class DisplayPath { GlInterop, PixelBuffer };

struct DisplayRuntime {
  std::unique_ptr<ClRuntime> runtime;
  DisplayPath path = DisplayPath::PixelBuffer;
  std::string reason;  // why not gl-interop
};

// auto: gl-interop where the device lists cl_khr_gl_sharing; pixel-buffer: never;
// gl-interop: try the shared context even where the extension is not listed.
enum class DisplayRequest { Auto, PixelBuffer, GlInterop };

// The runtime on `selector`'s device, its context shared with `window`'s current GLX context
// when the request allows it, the device offers cl_khr_gl_sharing (or the request insists) and
// the shared context can be made; otherwise a plain context and the reason.
DisplayRuntime create_display_runtime(const std::string& selector, GLFWwindow* window, DisplayRequest request);

// "gl-interop" or "pixel-buffer (REASON)", as the log prints it.
std::string display_path_text(const DisplayRuntime& display);

// The GL texture that holds the latest frame.
class FrameTexture {
 public:
  virtual ~FrameTexture();
  // Renders `frame` into the texture (resized to the frame) and returns the render's stats.
  virtual RenderStats render(DeviceRenderer& renderer, const FrameSetup& frame) = 0;
  GLuint texture() const { return texture_; }
  int width() const { return width_; }
  int height() const { return height_; }

 protected:
  FrameTexture();
  // (Re)allocates the texture storage; true when the size changed.
  bool resize(int width, int height);
  GLuint texture_ = 0;
  int width_ = 0, height_ = 0;
};

std::unique_ptr<FrameTexture> make_frame_texture(DisplayPath path, ClRuntime& runtime);

}  // namespace bc
