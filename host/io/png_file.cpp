#include "io/png_file.h"

#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "core/error.h"

namespace bc {
namespace {

// libpng reports errors by longjmp; these C-style functions keep no C++ objects alive across
// setjmp and turn a failure into a message, which the callers throw.
struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

void record_png_error(png_structp png, png_const_charp message)
{
  auto* text = static_cast<char*>(png_get_error_ptr(png));
  std::snprintf(text, 256, "%s", message);
  png_longjmp(png, 1);
}

void ignore_png_warning(png_structp, png_const_charp) {}

bool write_png_rows(std::FILE* file, int width, int height, const uint8_t* rgba, int zlib_level, bool run_length,
                    char* error)
{
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, error, record_png_error, ignore_png_warning);
  if (!png) return std::snprintf(error, 256, "out of memory"), false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  // An opaque image (a render shows its background) as RGB: a quarter less to compress.
  bool opaque = true;
  for (size_t k = 3, n = static_cast<size_t>(width) * height * 4; k < n && opaque; k += 4) opaque = rgba[k] == 255;
  png_set_IHDR(png, info, width, height, 8, opaque ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGB_ALPHA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, zlib_level);
  // Run-length matches only: faster than level 1's hash chains, and smaller on filtered renders.
  png_set_compression_strategy(png, run_length ? Z_RLE : Z_DEFAULT_STRATEGY);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);  // one cheap filter, no per-row search
  png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  if (opaque) png_set_filler(png, 0, PNG_FILLER_AFTER);  // the rows stay RGBA: libpng drops the 4th byte
  for (int y = 0; y < height; ++y) png_write_row(png, rgba + static_cast<size_t>(y) * width * 4);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

bool read_png_rows(std::FILE* file, PngImage* out, char* error)
{
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, error, record_png_error, ignore_png_warning);
  if (!png) return std::snprintf(error, 256, "out of memory"), false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, file);
  png_read_info(png, info);
  // Every colour type and depth to 8-bit RGBA.
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_gray_to_rgb(png);
  png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  out->width = static_cast<int>(png_get_image_width(png, info));
  out->height = static_cast<int>(png_get_image_height(png, info));
  if (png_get_rowbytes(png, info) != static_cast<size_t>(out->width) * 4)
    png_error(png, "cannot expand to 8-bit RGBA");
  out->rgba.resize(static_cast<size_t>(out->width) * out->height * 4);
  for (int y = 0; y < out->height; ++y) png_read_row(png, out->rgba.data() + static_cast<size_t>(y) * out->width * 4, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

void write_png_rgba8(const std::string& path, int width, int height, const uint8_t* rgba, int zlib_level,
                     bool run_length)
{
  if (width <= 0 || height <= 0) fail(path, ": cannot write a ", width, "x", height, " PNG");
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) fail(path, ": cannot create (", std::strerror(errno), ")");
  char error[256] = "";
  if (!write_png_rows(file.get(), width, height, rgba, zlib_level, run_length, error)) fail(path, ": writing the PNG failed: ", error);
  if (std::fflush(file.get()) != 0 || std::ferror(file.get())) fail(path, ": write error (", std::strerror(errno), ")");
  if (std::fclose(file.release()) != 0) fail(path, ": write error on close (", std::strerror(errno), ")");
}

PngImage read_png_rgba8(const std::string& path)
{
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) fail(path, ": cannot open (", std::strerror(errno), ")");
  PngImage img;
  char error[256] = "";
  if (!read_png_rows(file.get(), &img, error)) fail(path, ": not a readable PNG: ", error);
  return img;
}

}  // namespace bc
