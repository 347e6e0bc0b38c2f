#pragma once
// Between image_output and its on-demand OpenImageIO module (blobcast-oiio.so, built from
// oiio_image_module.cpp): OpenImageIO pulls ~250 shared libraries (OpenCV, ffmpeg, OpenVDB...),
// so it is loaded only for an output that is neither .png nor .exr. The module uses nothing of
// blobcast's own code, so any executable (the tests too) can load it.
#include <cstdint>

namespace bc {

constexpr const char* kOiioModuleFile = "blobcast-oiio.so";

struct OiioImage {
  int width = 0, height = 0;
  const uint8_t* rgba8 = nullptr;       // the shaded image, 8-bit sRGB, opaque (the PNG's bytes)
  const float* linear_rgba = nullptr;   // the shaded image, linear RGB, A 1 on hits and 0 on misses
};

}  // namespace bc

extern "C" {
// Whether OpenImageIO has a writer for path's extension.
using OiioCanWrite = bool(const char* path);
// Writes the image to path as it is (8-bit sRGB, or linear float for float-only formats; RGBA,
// or RGB where the format has no alpha). Throws bc::Error naming path and OpenImageIO's message.
using OiioWrite = void(const char* path, const bc::OiioImage& image);
}
