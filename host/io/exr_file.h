#pragma once
// The render's EXR (every AOV as a float channel) through OpenEXR, which an on-demand module holds
// (io/exr_image_module.h: a render that writes no EXR never loads it).
#include <array>
#include <limits>
#include <optional>
#include <string>

#include "core/rendered_image.h"

namespace bc {

// OpenEXR's compressions. Lossless: none rle zips zip piz, and b44 / b44a (they compress only half
// channels: ours stay raw). Lossy: pxr24 rounds floats to 24 bits; dwaa / dwab quantise R G B.
enum class ExrCompression { None, Rle, Zips, Zip, Piz, Pxr24, B44, B44a, Dwaa, Dwab };

// The default, none: the only compression that writes a 512^2 render's AOVs within the 20 ms
// budget of issue 14 (quiet 2-core machine: none 9-23 ms, rle 32-46 ms, zips ~100 ms; README,
// "Start-up and output speed"), at twice rle's size; --exr-compression rle / zips / zip / piz
// make files 1/2 to 1/3 as large, for 2x to 10x the time.
constexpr ExrCompression kDefaultExrCompression = ExrCompression::None;

// "zip" -> ExrCompression::Zip; an unknown name fails naming `where` and the names.
ExrCompression parse_exr_compression(const std::string& name, const std::string& where);
const char* exr_compression_name(ExrCompression c);
// Every name, space-separated (for help texts and messages).
const char* exr_compression_names();

// The camera as OpenEXR's standard attributes worldToCamera and worldToNDC (scene/camera_matrices.h),
// each 16 floats in Imath's order (row vectors, p' = p M: the column-vector matrix's column-major array).
struct ExrCamera {
  std::array<float, 16> world_to_camera, world_to_ndc;
};

// Z on a miss: +inf by default, what compositors and OpenEXR's deep-data conventions expect.
constexpr float kDefaultMissDepth = std::numeric_limits<float>::infinity();

// The channels, in this order: R G B A Z N.X N.Y N.Z iterations status evaluations flags (float).
// A is the coverage (the shaded colour's alpha: 1 on hits, 0 on misses, fractional with
// --samples), Z is miss_depth on misses. With a camera, its matrices as attributes. Written to path
// as it is (callers go through a temporary).
void write_aov_exr(const std::string& path, const RenderedImage& image, ExrCompression compression,
                   float miss_depth = kDefaultMissDepth, const std::optional<ExrCamera>& camera = {});

// Reads an EXR written by write_aov_exr back into pixel results (tests, comparisons); every
// channel is looked up by name. Fails naming the file and the missing channel or the cause.
RenderedImage read_exr(const std::string& path);

}  // namespace bc
