#include "io/exr_file.h"

#include <vector>

#include "core/error.h"
#include "core/module_loader.h"
#include "core/page_aligned.h"
#include "io/exr_image_module.h"

namespace bc {
namespace {

const char* kExrChannels[] = {"R",          "G",      "B",           "A",    "Z", "N.X", "N.Y", "N.Z",
                              "iterations", "status", "evaluations", "flags"};
constexpr int kExrChannelCount = 12;
constexpr int kFlagsChannel = 11;  // optional on reading: files written before it existed lack it

struct CompressionName {
  ExrCompression value;
  const char* name;
};
const CompressionName kCompressions[] = {
    {ExrCompression::None, "none"},   {ExrCompression::Rle, "rle"},   {ExrCompression::Zips, "zips"},
    {ExrCompression::Zip, "zip"},     {ExrCompression::Piz, "piz"},   {ExrCompression::Pxr24, "pxr24"},
    {ExrCompression::B44, "b44"},     {ExrCompression::B44a, "b44a"}, {ExrCompression::Dwaa, "dwaa"},
    {ExrCompression::Dwab, "dwab"}};

const CompressionName& entry_of(ExrCompression c)
{
  for (const CompressionName& e : kCompressions)
    if (e.value == c) return e;
  fail("EXR compression ", static_cast<int>(c), ": not a compression");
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
  PageAlignedVector<float> floats(n * kExrChannelCount);  // 12.6 MB at 512^2: huge pages (core/page_aligned.h)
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
  auto* write = module_function<ExrWriteChannels>(kExrModuleFile, "blobcast_exr_write", kExrModulePurpose);
  entry_of(compression);  // an unknown value fails here, naming it
  ExrChannelImage layout{img.width, img.height, kExrChannelCount, kExrChannels};
  write(path.c_str(), layout, floats.data(), compression, camera ? &*camera : nullptr);
}

RenderedImage read_exr(const std::string& path)
{
  auto* read = module_function<ExrReadChannels>(kExrModuleFile, "blobcast_exr_read", kExrModulePurpose);
  RenderedImage img;
  std::vector<float> f;
  ExrChannelImage layout{0, 0, kExrChannelCount, kExrChannels};
  read(path.c_str(), &layout, kFlagsChannel, &f);
  img.width = layout.width;
  img.height = layout.height;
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
