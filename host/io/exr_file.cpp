#include "io/exr_file.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfThreading.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include "core/error.h"

namespace bc {
namespace {

const char* kExrChannels[] = {"R",          "G",      "B",           "A",    "Z", "N.X", "N.Y", "N.Z",
                              "iterations", "status", "evaluations", "flags"};
constexpr int kExrChannelCount = 12;
constexpr int kFlagsChannel = 11;  // optional on reading: files written before it existed lack it

struct CompressionName {
  ExrCompression value;
  const char* name;
  Imf::Compression imf;
};
const CompressionName kCompressions[] = {
    {ExrCompression::None, "none", Imf::NO_COMPRESSION},  {ExrCompression::Rle, "rle", Imf::RLE_COMPRESSION},
    {ExrCompression::Zips, "zips", Imf::ZIPS_COMPRESSION}, {ExrCompression::Zip, "zip", Imf::ZIP_COMPRESSION},
    {ExrCompression::Piz, "piz", Imf::PIZ_COMPRESSION},    {ExrCompression::Pxr24, "pxr24", Imf::PXR24_COMPRESSION},
    {ExrCompression::B44, "b44", Imf::B44_COMPRESSION},    {ExrCompression::B44a, "b44a", Imf::B44A_COMPRESSION},
    {ExrCompression::Dwaa, "dwaa", Imf::DWAA_COMPRESSION}, {ExrCompression::Dwab, "dwab", Imf::DWAB_COMPRESSION}};

const CompressionName& entry_of(ExrCompression c)
{
  for (const CompressionName& e : kCompressions)
    if (e.value == c) return e;
  fail("EXR compression ", static_cast<int>(c), ": not a compression");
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

}  // namespace

ExrCompression parse_exr_compression(const std::string& name, const std::string& where)
{
  for (const CompressionName& e : kCompressions)
    if (name == e.name) return e.value;
  fail(where, ": '", name, "' is not an EXR compression (", exr_compression_names(), ")");
}

const char* exr_compression_name(ExrCompression c) { return entry_of(c).name; }

const char* exr_compression_names() { return "none rle zips zip piz pxr24 b44 b44a dwaa dwab"; }

void write_aov_exr(const std::string& path, const RenderedImage& img, ExrCompression compression, float miss_depth,
                   const std::optional<ExrCamera>& camera)
{
  if (img.width <= 0 || img.height <= 0 || img.pixels.size() != static_cast<size_t>(img.width) * img.height)
    fail(path, ": cannot write a ", img.width, "x", img.height, " image of ", img.pixels.size(), " pixels");
  const size_t n = img.pixels.size();
  std::vector<float> floats(n * kExrChannelCount);
  for (size_t k = 0; k < n; ++k) {
    const PixelResult& p = img.pixels[k];
    float* o = &floats[k * kExrChannelCount];
    bool hit = p.status == BC_STATUS_NEWTON || p.status == BC_STATUS_INTERVAL;
    o[0] = p.rgba.x, o[1] = p.rgba.y, o[2] = p.rgba.z;
    o[3] = p.rgba.w;  // coverage: 1 on a hit, 0 on a miss, the fraction of hit rays with --samples
    o[4] = hit ? p.normal_depth.w : miss_depth;
    o[5] = p.normal_depth.x, o[6] = p.normal_depth.y, o[7] = p.normal_depth.z;
    o[8] = static_cast<float>(p.newton_iterations);
    o[9] = static_cast<float>(p.status);
    o[10] = static_cast<float>(p.field_evaluations);
    o[11] = static_cast<float>(p.flags);
  }
  try {
    Imf::Header header(img.width, img.height);
    header.compression() = entry_of(compression).imf;
    if (camera) {
      auto m44 = [](const std::array<float, 16>& a) {
        return Imath::M44f(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11], a[12], a[13],
                           a[14], a[15]);
      };
      Imf::addWorldToCamera(header, m44(camera->world_to_camera));
      Imf::addWorldToNDC(header, m44(camera->world_to_ndc));
    }
    Imf::FrameBuffer frame;
    const size_t x_stride = sizeof(float) * kExrChannelCount, y_stride = x_stride * img.width;
    for (int c = 0; c < kExrChannelCount; ++c) {
      header.channels().insert(kExrChannels[c], Imf::Channel(Imf::FLOAT));
      frame.insert(kExrChannels[c],
                   Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(floats.data() + c), x_stride, y_stride));
    }
    Imf::OutputFile file(path.c_str(), header, exr_threads_for(header.compression()));
    file.setFrameBuffer(frame);
    file.writePixels(img.height);
  } catch (const std::exception& e) {
    fail(path, ": writing the EXR failed: ", e.what());
  }
}

RenderedImage read_exr(const std::string& path)
{
  RenderedImage img;
  std::vector<float> f;
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i window = file.header().dataWindow();
    img.width = window.max.x - window.min.x + 1;
    img.height = window.max.y - window.min.y + 1;
    f.resize(static_cast<size_t>(img.width) * img.height * kExrChannelCount);
    const size_t x_stride = sizeof(float) * kExrChannelCount, y_stride = x_stride * img.width;
    // The frame buffer's origin is the data window's corner (OpenEXR addresses by absolute pixel).
    char* origin = reinterpret_cast<char*>(f.data()) - window.min.x * static_cast<ptrdiff_t>(x_stride) -
                   window.min.y * static_cast<ptrdiff_t>(y_stride);
    Imf::FrameBuffer frame;
    for (int c = 0; c < kExrChannelCount; ++c) {
      if (!file.header().channels().findChannel(kExrChannels[c]) && c != kFlagsChannel)
        fail(path, ": no channel '", kExrChannels[c], "'");
      frame.insert(kExrChannels[c], Imf::Slice(Imf::FLOAT, origin + c * sizeof(float), x_stride, y_stride));
    }
    file.setFrameBuffer(frame);
    file.readPixels(window.min.y, window.max.y);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail(path, ": cannot read the EXR: ", e.what());
  }
  img.pixels.resize(static_cast<size_t>(img.width) * img.height);
  for (size_t k = 0; k < img.pixels.size(); ++k) {
    const float* o = &f[k * kExrChannelCount];
    PixelResult& p = img.pixels[k];
    p.rgba = {o[0], o[1], o[2], o[3]};
    p.normal_depth = {o[5], o[6], o[7], o[4]};
    p.newton_iterations = static_cast<uint32_t>(o[8]);
    p.status = static_cast<uint32_t>(o[9]);
    p.field_evaluations = static_cast<uint32_t>(o[10]);
    p.flags = static_cast<uint32_t>(o[kFlagsChannel]);  // a missing channel reads as 0
  }
  return img;
}

}  // namespace bc
