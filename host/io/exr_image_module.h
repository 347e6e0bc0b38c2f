#pragma once
// Between exr_file and its on-demand OpenEXR module (blobcast-exr.so, built from
// exr_image_module.cpp): OpenEXR, Imath, IlmThread and Iex took 3 ms of dynamic loading at every
// start of the executable (a hello world linked with them: 3.8 ms, without: 1.0 ms), so they are
// loaded only when an EXR is written or read. Like the OpenImageIO module it uses none of
// blobcast's own code but the header-only core/error.h and io/exr_file.h's types.
#include <vector>

#include "io/exr_file.h"

namespace bc {

constexpr const char* kExrModuleFile = "blobcast-exr.so";
constexpr const char* kExrModulePurpose = "EXR images (OpenEXR)";  // what a missing module is needed for

// Float channels, interleaved: channels[p * count + c] is channel names[c] of pixel p (row-major).
struct ExrChannelImage {
  int width = 0, height = 0;
  int count = 0;
  const char* const* names = nullptr;
};

}  // namespace bc

extern "C" {
// Writes `pixels` (image.width * image.height * image.count floats) to path as it is, every
// channel 32-bit float; with a camera, its matrices as worldToCamera / worldToNDC. Throws
// bc::Error naming path and OpenEXR's message.
using ExrWriteChannels = void(const char* path, const bc::ExrChannelImage& image, const float* pixels,
                              bc::ExrCompression compression, const bc::ExrCamera* camera);
// Reads the named channels of path into *pixels (interleaved as above) and sets image->width and
// ->height. A channel absent from the file fails naming it, unless its index is `optional_channel`
// (then it reads as 0; -1: none is optional).
using ExrReadChannels = void(const char* path, bc::ExrChannelImage* image, int optional_channel,
                             std::vector<float>* pixels);
}
