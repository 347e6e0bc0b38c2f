#include "io/png_file.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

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

// ---- the writer: PNG chunks by hand, the image data deflated in parts on threads -----------
// libpng deflates on the calling thread; a frame's rows split into parts, each filtered and
// deflated on its own thread as raw deflate data that ends byte-aligned (Z_SYNC_FLUSH, the last
// Z_FINISH), concatenate into one zlib stream whose Adler-32 is combined from the parts'.
// Each part starts with an empty window: a few hundred bytes larger than one stream.

constexpr int kRowsPerPart = 128;  // fewer rows than this to a thread: not worth one
constexpr size_t kMaxChunkBytes = size_t(1) << 30;

struct DeflatedPart {
  std::vector<uint8_t> bytes;
  uLong adler = 1;     // Adler-32 of the part's filtered rows
  z_off_t raw = 0;     // their length
  std::string error;   // empty: deflated
};

// Rows [first, end) as PNG filter type 1 (Sub): each byte less the same channel of the pixel to
// its left. channels 3 drops the alpha of every RGBA pixel.
void deflate_rows(const uint8_t* rgba, int width, int first, int end, int channels, int level, bool run_length,
                  bool last, DeflatedPart& part)
{
  z_stream z{};
  if (deflateInit2(&z, level, Z_DEFLATED, -15, 8, run_length ? Z_RLE : Z_DEFAULT_STRATEGY) != Z_OK) {
    part.error = "zlib: deflateInit2 failed";
    return;
  }
  const size_t row_bytes = 1 + static_cast<size_t>(width) * channels;
  std::vector<uint8_t> rows(row_bytes * 16), out(size_t(1) << 18);
  for (int y = first; y < end;) {
    int n = std::min(16, end - y);
    for (int r = 0; r < n; ++r) {
      const uint8_t* in = rgba + static_cast<size_t>(y + r) * width * 4;
      uint8_t* f = rows.data() + r * row_bytes;
      f[0] = 1;
      for (int x = 0; x < width; ++x)
        for (int c = 0; c < channels; ++c)
          f[1 + x * channels + c] = static_cast<uint8_t>(in[x * 4 + c] - (x > 0 ? in[(x - 1) * 4 + c] : 0));
    }
    y += n;
    const uInt filtered = static_cast<uInt>(n * row_bytes);
    part.adler = adler32(part.adler, rows.data(), filtered);
    part.raw += filtered;
    z.next_in = rows.data();
    z.avail_in = filtered;
    int flush = y < end ? Z_NO_FLUSH : last ? Z_FINISH : Z_SYNC_FLUSH;
    do {  // zlib's idiom: until deflate leaves room in the buffer, all of this flush is out
      z.next_out = out.data();
      z.avail_out = static_cast<uInt>(out.size());
      if (deflate(&z, flush) == Z_STREAM_ERROR) {
        part.error = "zlib: deflate failed";
        deflateEnd(&z);
        return;
      }
      part.bytes.insert(part.bytes.end(), out.data(), out.data() + (out.size() - z.avail_out));
    } while (z.avail_out == 0);
  }
  deflateEnd(&z);
}

void put_be32(uint8_t* p, uint32_t v)
{
  p[0] = uint8_t(v >> 24), p[1] = uint8_t(v >> 16), p[2] = uint8_t(v >> 8), p[3] = uint8_t(v);
}

// One chunk: length, type, data, CRC-32 of type and data. False when the file refused it.
bool put_chunk(std::FILE* file, const char* type, const uint8_t* data, size_t n)
{
  uint8_t head[8], tail[4];
  put_be32(head, static_cast<uint32_t>(n));
  std::memcpy(head + 4, type, 4);
  uLong crc = crc32(0, head + 4, 4);
  if (n > 0) crc = crc32(crc, data, static_cast<uInt>(n));  // crc32(c, NULL, 0) returns 0, not c
  put_be32(tail, static_cast<uint32_t>(crc));
  return std::fwrite(head, 1, 8, file) == 8 && (n == 0 || std::fwrite(data, 1, n, file) == n) &&
         std::fwrite(tail, 1, 4, file) == 4;
}

// The IDAT chunks of data, at most kMaxChunkBytes each (a chunk's length is 31 bits).
bool put_image_data(std::FILE* file, const uint8_t* data, size_t n)
{
  for (size_t at = 0; at < n; at += kMaxChunkBytes)
    if (!put_chunk(file, "IDAT", data + at, std::min(kMaxChunkBytes, n - at))) return false;
  return true;
}

bool write_png_rows(std::FILE* file, int width, int height, const uint8_t* rgba, int zlib_level, bool run_length,
                    int threads, char* error)
{
  // An opaque image (a render shows its background) as RGB: a quarter less to compress.
  bool opaque = true;
  for (size_t k = 3, n = static_cast<size_t>(width) * height * 4; k < n && opaque; k += 4) opaque = rgba[k] == 255;
  const int channels = opaque ? 3 : 4;
  int parts = threads > 0 ? std::min(threads, height)
                          : std::max(1, std::min(static_cast<int>(std::min(std::thread::hardware_concurrency(), 8u)),
                                                 height / kRowsPerPart));
  std::vector<DeflatedPart> deflated(parts);
  auto part_rows = [&](int k) { return static_cast<int>(static_cast<int64_t>(height) * k / parts); };
  auto run_part = [&](int k) {
    try {
      deflate_rows(rgba, width, part_rows(k), part_rows(k + 1), channels, zlib_level, run_length, k == parts - 1,
                   deflated[k]);
    } catch (const std::exception& e) {  // out of memory: reported, never thrown across a thread
      deflated[k].error = e.what();
    }
  };
  {
    std::vector<std::thread> threads;
    int k = 1;
    try {
      for (; k < parts; ++k) threads.emplace_back(run_part, k);
    } catch (const std::exception&) {  // no thread to be had: the rest here
      for (; k < parts; ++k) run_part(k);
    }
    run_part(0);
    for (std::thread& t : threads) t.join();
  }
  uLong adler = deflated[0].adler;
  for (int k = 0; k < parts; ++k) {
    if (!deflated[k].error.empty()) return std::snprintf(error, 256, "%s", deflated[k].error.c_str()), false;
    if (k > 0) adler = adler32_combine(adler, deflated[k].adler, deflated[k].raw);
  }
  static const uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  uint8_t ihdr[13];
  put_be32(ihdr, static_cast<uint32_t>(width));
  put_be32(ihdr + 4, static_cast<uint32_t>(height));
  ihdr[8] = 8;                 // bits per channel
  ihdr[9] = opaque ? 2 : 6;    // RGB, RGBA
  ihdr[10] = ihdr[11] = ihdr[12] = 0;  // deflate, adaptive filtering (here Sub throughout), no interlace
  const uint8_t srgb_intent = 0;       // perceptual
  const uint8_t zlib_header[2] = {0x78, 0x01};  // deflate with a 32 KiB window, no dictionary
  uint8_t adler_bytes[4];
  put_be32(adler_bytes, static_cast<uint32_t>(adler));
  bool ok = std::fwrite(signature, 1, 8, file) == 8 && put_chunk(file, "IHDR", ihdr, 13) &&
            put_chunk(file, "sRGB", &srgb_intent, 1) && put_chunk(file, "IDAT", zlib_header, 2);
  for (int k = 0; k < parts && ok; ++k) ok = put_image_data(file, deflated[k].bytes.data(), deflated[k].bytes.size());
  ok = ok && put_chunk(file, "IDAT", adler_bytes, 4) && put_chunk(file, "IEND", nullptr, 0);
  if (!ok) return std::snprintf(error, 256, "write error (%s)", std::strerror(errno)), false;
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
                     bool run_length, int threads)
{
  if (width <= 0 || height <= 0) fail(path, ": cannot write a ", width, "x", height, " PNG");
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) fail(path, ": cannot create (", std::strerror(errno), ")");
  char error[256] = "";
  if (!write_png_rows(file.get(), width, height, rgba, zlib_level, run_length, threads, error)) fail(path, ": writing the PNG failed: ", error);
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
