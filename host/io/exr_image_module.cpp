// blobcast-exr.so: EXR files through OpenEXR, loaded on demand (exr_image_module.h).
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfThreading.h>

#include <algorithm>
#include <cstddef>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "io/exr_image_module.h"

namespace {

using bc::ExrCompression;

Imf::Compression imf_compression(ExrCompression c)
{
  switch (c) {
    case ExrCompression::None: return Imf::NO_COMPRESSION;
    case ExrCompression::Rle: return Imf::RLE_COMPRESSION;
    case ExrCompression::Zips: return Imf::ZIPS_COMPRESSION;
    case ExrCompression::Zip: return Imf::ZIP_COMPRESSION;
    case ExrCompression::Piz: return Imf::PIZ_COMPRESSION;
    case ExrCompression::Pxr24: return Imf::PXR24_COMPRESSION;
    case ExrCompression::B44: return Imf::B44_COMPRESSION;
    case ExrCompression::B44a: return Imf::B44A_COMPRESSION;
    case ExrCompression::Dwaa: return Imf::DWAA_COMPRESSION;
    case ExrCompression::Dwab: return Imf::DWAB_COMPRESSION;
  }
  bc::fail("EXR compression ", static_cast<int>(c), ": not a compression");
}

// OpenEXR compresses a file's line blocks on its global thread pool: one thread per core,
// started with the first EXR written (not at start-up). For none and rle (blocks of one line,
// little work each) the pool only adds hand-over: measured on 2 cores, a 512^2 file of 12
// channels took 9 ms without threads and 18 ms with 2 (none), 32 ms either way (rle); those are
// written on the calling thread, the others (zip, piz, dwa: 16-32 lines a block) on the pool.
int exr_threads_for(Imf::Compression compression)
{
  if (compression == Imf::NO_COMPRESSION || compression == Imf::RLE_COMPRESSION) return 0;
  static std::once_flag once;
  std::call_once(once, [] { Imf::setGlobalThreadCount(std::max(1u, std::thread::hardware_concurrency())); });
  return Imf::globalThreadCount();
}

Imath::M44f m44(const std::array<float, 16>& a)
{
  return Imath::M44f(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11], a[12], a[13], a[14],
                     a[15]);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) void blobcast_exr_write(const char* path,
                                                                          const bc::ExrChannelImage& image,
                                                                          const float* pixels,
                                                                          bc::ExrCompression compression,
                                                                          const bc::ExrCamera* camera)
{
  try {
    Imf::Header header(image.width, image.height);
    header.compression() = imf_compression(compression);
    if (camera) {
      Imf::addWorldToCamera(header, m44(camera->world_to_camera));
      Imf::addWorldToNDC(header, m44(camera->world_to_ndc));
    }
    Imf::FrameBuffer frame;
    const size_t x_stride = sizeof(float) * image.count, y_stride = x_stride * image.width;
    char* base = reinterpret_cast<char*>(const_cast<float*>(pixels));  // OpenEXR's slices are not const
    for (int c = 0; c < image.count; ++c) {
      header.channels().insert(image.names[c], Imf::Channel(Imf::FLOAT));
      frame.insert(image.names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), x_stride, y_stride));
    }
    Imf::OutputFile file(path, header, exr_threads_for(header.compression()));
    file.setFrameBuffer(frame);
    file.writePixels(image.height);
  } catch (const bc::Error&) {
    throw;
  } catch (const std::exception& e) {
    bc::fail(path, ": writing the EXR failed: ", e.what());
  }
}

extern "C" __attribute__((visibility("default"))) void blobcast_exr_read(const char* path, bc::ExrChannelImage* image,
                                                                         int optional_channel,
                                                                         std::vector<float>* pixels)
{
  try {
    Imf::InputFile file(path);
    const Imath::Box2i window = file.header().dataWindow();
    image->width = window.max.x - window.min.x + 1;
    image->height = window.max.y - window.min.y + 1;
    pixels->assign(static_cast<size_t>(image->width) * image->height * image->count, 0.0f);
    const size_t x_stride = sizeof(float) * image->count, y_stride = x_stride * image->width;
    // The frame buffer's origin is the data window's corner (OpenEXR addresses by absolute pixel).
    char* origin = reinterpret_cast<char*>(pixels->data()) - window.min.x * static_cast<ptrdiff_t>(x_stride) -
                   window.min.y * static_cast<ptrdiff_t>(y_stride);
    Imf::FrameBuffer frame;
    for (int c = 0; c < image->count; ++c) {
      if (!file.header().channels().findChannel(image->names[c]) && c != optional_channel)
        bc::fail(path, ": no channel '", image->names[c], "'");
      frame.insert(image->names[c], Imf::Slice(Imf::FLOAT, origin + c * sizeof(float), x_stride, y_stride));
    }
    file.setFrameBuffer(frame);
    file.readPixels(window.min.y, window.max.y);
  } catch (const bc::Error&) {
    throw;
  } catch (const std::exception& e) {
    bc::fail(path, ": cannot read the EXR: ", e.what());
  }
}
