#include "view/display_path.h"

#include <CL/cl_gl.h>

#include <cstring>
#include <vector>

#include "core/error.h"

// Last: the X11 headers define macros (None, Status, Bool) that clash with ordinary names.
#define GLFW_EXPOSE_NATIVE_X11
#define GLFW_EXPOSE_NATIVE_GLX
#include <GLFW/glfw3native.h>

namespace bc {
namespace {

// The buffer-object entry points beyond OpenGL 1.1, from the driver (no loader library).
struct GlBufferFunctions {
  PFNGLGENBUFFERSPROC gen = nullptr;
  PFNGLDELETEBUFFERSPROC del = nullptr;
  PFNGLBINDBUFFERPROC bind = nullptr;
  PFNGLBUFFERDATAPROC data = nullptr;
  PFNGLMAPBUFFERRANGEPROC map = nullptr;
  PFNGLUNMAPBUFFERPROC unmap = nullptr;

  GlBufferFunctions()
  {
    gen = reinterpret_cast<PFNGLGENBUFFERSPROC>(glfwGetProcAddress("glGenBuffers"));
    del = reinterpret_cast<PFNGLDELETEBUFFERSPROC>(glfwGetProcAddress("glDeleteBuffers"));
    bind = reinterpret_cast<PFNGLBINDBUFFERPROC>(glfwGetProcAddress("glBindBuffer"));
    data = reinterpret_cast<PFNGLBUFFERDATAPROC>(glfwGetProcAddress("glBufferData"));
    map = reinterpret_cast<PFNGLMAPBUFFERRANGEPROC>(glfwGetProcAddress("glMapBufferRange"));
    unmap = reinterpret_cast<PFNGLUNMAPBUFFERPROC>(glfwGetProcAddress("glUnmapBuffer"));
    if (!gen || !del || !bind || !data || !map || !unmap)
      fail("view: the OpenGL driver lacks pixel-buffer objects (glMapBufferRange; OpenGL 3.0 or "
           "ARB_map_buffer_range): ", reinterpret_cast<const char*>(glGetString(GL_VERSION)));
  }
};

void check_gl(const char* what)
{
  GLenum e = glGetError();
  if (e != GL_NO_ERROR) fail("view: OpenGL: ", what, " failed with error 0x", std::hex, e);
}

// Frames to the host, then through a pixel-unpack buffer into the texture.
class PixelBufferTexture : public FrameTexture {
 public:
  PixelBufferTexture() { gl_.gen(1, &pbo_); }
  ~PixelBufferTexture() override { gl_.del(1, &pbo_); }

  RenderStats render(DeviceRenderer& renderer, const FrameSetup& frame) override
  {
    RenderOutputs outputs;
    outputs.read_pixels = false;  // only the display bytes come back
    outputs.rgba8 = &bytes_;
    RenderedImage img = renderer.render(frame, outputs);
    resize(frame.params.width, frame.params.height);
    size_t size = bytes_.size();
    gl_.bind(GL_PIXEL_UNPACK_BUFFER, pbo_);
    // A fresh store each frame: the driver need not wait for the texture's last upload.
    gl_.data(GL_PIXEL_UNPACK_BUFFER, static_cast<GLsizeiptr>(size), nullptr, GL_STREAM_DRAW);
    void* dst = gl_.map(GL_PIXEL_UNPACK_BUFFER, 0, static_cast<GLsizeiptr>(size),
                        GL_MAP_WRITE_BIT | GL_MAP_INVALIDATE_BUFFER_BIT);
    if (!dst) {
      gl_.bind(GL_PIXEL_UNPACK_BUFFER, 0);
      fail("view: OpenGL: glMapBufferRange of the ", size, "-byte pixel buffer failed");
    }
    std::memcpy(dst, bytes_.data(), size);
    gl_.unmap(GL_PIXEL_UNPACK_BUFFER);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    gl_.bind(GL_PIXEL_UNPACK_BUFFER, 0);
    check_gl("the pixel-buffer upload");
    return img.stats;
  }

 private:
  GlBufferFunctions gl_;
  GLuint pbo_ = 0;
  std::vector<uint8_t> bytes_;
};

// The OpenCL image shares the texture's storage: the device writes it, GL draws it.
class GlInteropTexture : public FrameTexture {
 public:
  explicit GlInteropTexture(ClRuntime& runtime) : runtime_(runtime) {}

  RenderStats render(DeviceRenderer& renderer, const FrameSetup& frame) override
  {
    const RenderParams& p = frame.params;
    if (resize(p.width, p.height) || !image_.h) {
      image_.reset();
      image_ = make_image_from_gl_texture(runtime_, CL_MEM_WRITE_ONLY, GL_TEXTURE_2D, texture_);
    }
    // GL is done with the texture before OpenCL takes it, and OpenCL before GL draws it.
    glFinish();
    cl_check(clEnqueueAcquireGLObjects(runtime_.queue(), 1, &image_.h, 0, nullptr, nullptr),
             "clEnqueueAcquireGLObjects");
    RenderStats stats;
    try {
      RenderOutputs outputs;
      outputs.read_pixels = false;  // the frame stays on the device
      outputs.gl_image = image_.h;
      stats = renderer.render(frame, outputs).stats;
    } catch (...) {
      clEnqueueReleaseGLObjects(runtime_.queue(), 1, &image_.h, 0, nullptr, nullptr);
      clFinish(runtime_.queue());
      throw;
    }
    cl_check(clEnqueueReleaseGLObjects(runtime_.queue(), 1, &image_.h, 0, nullptr, nullptr),
             "clEnqueueReleaseGLObjects");
    cl_check(clFinish(runtime_.queue()), "clFinish");
    return stats;
  }

 private:
  ClRuntime& runtime_;
  ClBuffer image_;
};

}  // namespace

FrameTexture::FrameTexture()
{
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  // Nearest: at scale 1 each texel is one window pixel, exactly; smaller frames show blocky.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

FrameTexture::~FrameTexture() { glDeleteTextures(1, &texture_); }

bool FrameTexture::resize(int width, int height)
{
  if (width == width_ && height == height_) return false;
  width_ = width;
  height_ = height;
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  check_gl("glTexImage2D (the frame texture)");
  return true;
}

std::unique_ptr<FrameTexture> make_frame_texture(DisplayPath path, ClRuntime& runtime)
{
  if (path == DisplayPath::GlInterop) return std::make_unique<GlInteropTexture>(runtime);
  return std::make_unique<PixelBufferTexture>();
}

DisplayRuntime create_display_runtime(const std::string& selector, GLFWwindow* window, DisplayRequest request)
{
  DeviceInfo device = select_device(selector);
  DisplayRuntime d;
  if (request == DisplayRequest::PixelBuffer) {
    d.reason = "--display pixel-buffer";
  } else if (request == DisplayRequest::Auto && !device_has_extension(device.device_id, "cl_khr_gl_sharing")) {
    d.reason = device.platform + ": " + device.name + " offers no cl_khr_gl_sharing";
  } else {
    GLXContext glx = glfwGetGLXContext(window);
    ::Display* x11 = glfwGetX11Display();
    if (!glx || !x11) {
      d.reason = "the OpenGL context is not a GLX context";
    } else {
      std::vector<cl_context_properties> props = {CL_GL_CONTEXT_KHR, reinterpret_cast<cl_context_properties>(glx),
                                                  CL_GLX_DISPLAY_KHR, reinterpret_cast<cl_context_properties>(x11)};
      try {
        d.runtime = std::make_unique<ClRuntime>(selector, props);
        d.path = DisplayPath::GlInterop;
        return d;
      } catch (const std::exception& e) {
        d.reason = std::string("no OpenCL context shared with the GL context: ") + e.what();
      }
    }
  }
  d.runtime = std::make_unique<ClRuntime>(selector);
  d.path = DisplayPath::PixelBuffer;
  return d;
}

std::string display_path_text(const DisplayRuntime& d)
{
  return d.path == DisplayPath::GlInterop ? "gl-interop" : "pixel-buffer (" + d.reason + ")";
}

}  // namespace bc
