#include "io/image_output.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>
#include <vector>

#include "core/error.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

const char* kExrChannels[] = {"R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "iterations", "status", "evaluations"};
constexpr int kExrChannelCount = 11;

std::string extension_of(const std::string& path)
{
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

void write_image(const std::string& path, const RenderedImage& img)
{
  std::string ext = extension_of(path);
  if (ext != ".png" && ext != ".exr") fail(path, ": unsupported output format '", ext, "' (use .png or .exr)");
  fs::path target(path);
  fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(dir)) fail(path, ": output folder '", dir.string(), "' does not exist");
  fs::path tmp = dir / ("." + target.stem().string() + ".tmp" + std::to_string(getpid()) + ext);

  size_t n = img.pixels.size();
  OIIO::ImageSpec spec;
  std::vector<unsigned char> bytes;
  std::vector<float> floats;
  const void* data = nullptr;
  if (ext == ".png") {
    spec = OIIO::ImageSpec(img.width, img.height, 4, OIIO::TypeDesc::UINT8);
    bytes = rgba8_of(img);  // the one 8-bit sRGB encoding (cl_kernels/color_encoding.h), opaque
    data = bytes.data();
  } else {
    spec = OIIO::ImageSpec(img.width, img.height, kExrChannelCount, OIIO::TypeDesc::FLOAT);
    spec.channelnames.assign(kExrChannels, kExrChannels + kExrChannelCount);
    spec.alpha_channel = 3;
    spec.z_channel = 4;
    spec.attribute("compression", "zip");
    spec.attribute("DateTime", "");  // no time stamp: the same frame gives the same bytes (reproducible)
    floats.resize(n * kExrChannelCount);
    for (size_t k = 0; k < n; ++k) {
      const PixelResult& p = img.pixels[k];
      float* o = &floats[k * kExrChannelCount];
      bool hit = p.status == BC_STATUS_NEWTON || p.status == BC_STATUS_INTERVAL;
      o[0] = p.rgba.x, o[1] = p.rgba.y, o[2] = p.rgba.z;
      o[3] = hit ? 1.0f : 0.0f;
      o[4] = hit ? p.normal_depth.w : 0.0f;
      o[5] = p.normal_depth.x, o[6] = p.normal_depth.y, o[7] = p.normal_depth.z;
      o[8] = static_cast<float>(p.newton_iterations);
      o[9] = static_cast<float>(p.status);
      o[10] = static_cast<float>(p.field_evaluations);
    }
    data = floats.data();
  }
  auto out = OIIO::ImageOutput::create(tmp.string());
  if (!out) fail(path, ": OpenImageIO cannot create a writer: ", OIIO::geterror());
  bool ok = out->open(tmp.string(), spec) && out->write_image(spec.format, data) && out->close();
  if (!ok) {
    std::string why = out->geterror();
    std::error_code ec;
    fs::remove(tmp, ec);
    fail(path, ": writing failed: ", why);
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    fail(path, ": cannot move the finished image into place: ", ec.message());
  }
}

RenderedImage read_exr(const std::string& path)
{
  auto in = OIIO::ImageInput::open(path);
  if (!in) fail(path, ": cannot open: ", OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  // EXR keeps channels in its own order: look each one up by name.
  int index[kExrChannelCount];
  for (int c = 0; c < kExrChannelCount; ++c) {
    index[c] = spec.channelindex(kExrChannels[c]);
    if (index[c] < 0) fail(path, ": no channel '", kExrChannels[c], "'");
  }
  RenderedImage img;
  img.width = spec.width;
  img.height = spec.height;
  const int nc = spec.nchannels;
  std::vector<float> f(static_cast<size_t>(spec.width) * spec.height * nc);
  if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, f.data())) fail(path, ": read failed: ", in->geterror());
  img.pixels.resize(static_cast<size_t>(spec.width) * spec.height);
  for (size_t k = 0; k < img.pixels.size(); ++k) {
    float o[kExrChannelCount];
    for (int c = 0; c < kExrChannelCount; ++c) o[c] = f[k * nc + index[c]];
    PixelResult& p = img.pixels[k];
    p.rgba = {o[0], o[1], o[2], o[3]};
    p.normal_depth = {o[5], o[6], o[7], o[4]};
    p.newton_iterations = static_cast<uint32_t>(o[8]);
    p.status = static_cast<uint32_t>(o[9]);
    p.field_evaluations = static_cast<uint32_t>(o[10]);
    p.flags = 0;
  }
  return img;
}

}  // namespace bc
