// blobcast-oiio.so: every output format OpenImageIO writes, loaded on demand (oiio_image_module.h).
#include <OpenImageIO/imageio.h>

#include <cstring>
#include <string>

#include "core/error.h"
#include "io/oiio_image_module.h"

namespace {

// Formats that hold only floating-point pixels get the linear values; the rest the display bytes.
bool float_only_format(const char* format_name)
{
  return std::strcmp(format_name, "hdr") == 0 || std::strcmp(format_name, "pfm") == 0;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) bool blobcast_oiio_can_write(const char* path)
{
  return OIIO::ImageOutput::create(path) != nullptr;
}

extern "C" __attribute__((visibility("default"))) void blobcast_oiio_write(const char* path, const bc::OiioImage& img)
{
  auto out = OIIO::ImageOutput::create(path);
  if (!out) bc::fail(path, ": OpenImageIO has no writer for this extension: ", OIIO::geterror());
  const bool linear = float_only_format(out->format_name());
  const int channels = out->supports("alpha") ? 4 : 3;
  OIIO::TypeDesc type = linear ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
  OIIO::ImageSpec spec(img.width, img.height, channels, type);
  if (!linear) spec.attribute("oiio:ColorSpace", "sRGB");
  // The source buffers are RGBA: a 3-channel file reads every fourth value past.
  const void* data = linear ? static_cast<const void*>(img.linear_rgba) : static_cast<const void*>(img.rgba8);
  const OIIO::stride_t pixel_stride = 4 * static_cast<OIIO::stride_t>(type.size());
  bool ok = out->open(path, spec) && out->write_image(type, data, pixel_stride) && out->close();
  if (!ok) bc::fail(path, ": OpenImageIO (", out->format_name(), ") failed to write: ", out->geterror());
}
