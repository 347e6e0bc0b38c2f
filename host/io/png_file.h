#pragma once
// 8-bit RGBA PNGs without OpenImageIO (blobcast's start stays fast): written chunk by chunk with
// zlib, the rows deflated in parts on the cores' threads; read through libpng.
#include <cstdint>
#include <string>
#include <vector>

namespace bc {

// zlib level 1 with run-length matches (Z_RLE) and the Sub row filter, RGB when every alpha is
// 255: measured fastest for rendered frames (README, "Start-up and output speed"); files are a
// little larger than at level 6. Each thread's part (128 rows or more) is its own deflate run:
// a few hundred bytes more than one.
constexpr int kPngZlibLevel = 1;

// Writes width x height RGBA rows (row 0 the top; an RGB PNG when all are opaque) to path as it is (not atomically: callers
// write through a temporary, io/atomic_file.h). Fails naming path and libpng's message.
// run_length false: zlib's hash-chain matching at zlib_level (slower here; for comparison).
// threads: how many parts to deflate at once (0: one per core, each of 128 rows or more).
void write_png_rgba8(const std::string& path, int width, int height, const uint8_t* rgba,
                     int zlib_level = kPngZlibLevel, bool run_length = true, int threads = 0);

struct PngImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // expanded to 8-bit RGBA whatever the file holds
};

// Reads any PNG as 8-bit RGBA (tests, comparisons). Fails naming path and the cause.
PngImage read_png_rgba8(const std::string& path);

}  // namespace bc
