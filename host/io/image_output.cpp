#include "io/image_output.h"

#include <cctype>
#include <filesystem>
#include <vector>

#include "core/error.h"
#include "core/module_loader.h"
#include "core/srgb_encoding.h"
#include "io/atomic_file.h"
#include "io/exr_image_module.h"
#include "io/oiio_image_module.h"
#include "io/png_file.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

std::string extension_of(const std::string& path)
{
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

const char* kOiioPurpose = "image formats other than .png and .exr (OpenImageIO)";

void write_through_oiio(const std::string& path, const RenderedImage& img)
{
  auto* write = module_function<OiioWrite>(kOiioModuleFile, "blobcast_oiio_write", kOiioPurpose);
  std::vector<uint8_t> bytes = rgba8_of(img);
  std::vector<float> linear(img.pixels.size() * 4);
  for (size_t k = 0; k < img.pixels.size(); ++k) {
    const PixelResult& p = img.pixels[k];
    float* o = &linear[4 * k];
    // alpha: the coverage (1 on a hit, 0 on a miss; the fraction of rays that hit with --samples)
    o[0] = p.rgba.x, o[1] = p.rgba.y, o[2] = p.rgba.z, o[3] = p.rgba.w;
  }
  OiioImage image;
  image.width = img.width;
  image.height = img.height;
  image.rgba8 = bytes.data();
  image.linear_rgba = linear.data();
  write(path.c_str(), image);
}

}  // namespace

void check_image_format(const std::string& path)
{
  std::string ext = extension_of(path);
  if (ext == ".png") return;
  if (ext == ".exr") return check_module_present(kExrModuleFile, kExrModulePurpose);
  if (ext.empty()) fail(path, ": no extension to choose the image format by (.png, .exr, .tif ...)");
  auto* can_write = module_function<OiioCanWrite>(kOiioModuleFile, "blobcast_oiio_can_write", kOiioPurpose);
  if (!can_write(path.c_str()))
    fail(path, ": unsupported output format '", ext, "' (.png, .exr, or a format OpenImageIO writes: .tif .jpg .hdr ...)");
}

void check_image_output(const std::string& path)
{
  check_output_folder(path);
  check_image_format(path);
}

bool writes_only_rgba8(const std::string& path) { return extension_of(path) == ".png"; }

void write_image(const std::string& path, const RenderedImage& img, const ImageWriteOptions& options)
{
  check_image_output(path);
  std::string ext = extension_of(path);
  const size_t pixels = static_cast<size_t>(img.width) * img.height;
  const bool packed = ext == ".png" && img.rgba8.size() == pixels * 4 && pixels > 0;
  if (!packed && (img.pixels.size() != pixels || img.pixels.empty()))
    fail(path, ": cannot write a ", img.width, "x", img.height, " image of ", img.pixels.size(), " pixels");
  write_through_temporary(path, [&](const std::string& tmp) {
    if (ext == ".png") {
      // the one 8-bit sRGB encoding (cl_kernels/color_encoding.h), on the device or here
      std::vector<uint8_t> bytes = packed ? std::vector<uint8_t>{} : rgba8_of(img);
      write_png_rgba8(tmp, img.width, img.height, packed ? img.rgba8.data() : bytes.data());
    } else if (ext == ".exr") {
      write_aov_exr(tmp, img, options.exr_compression, options.miss_depth, options.camera);
    } else {
      write_through_oiio(tmp, img);
    }
  });
}

}  // namespace bc
