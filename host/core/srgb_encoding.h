#pragma once
// The 8-bit sRGB encoding of the PNG writer and the device's display outputs, written once
// (cl_kernels/color_encoding.h): the code boundaries are computed here, in double.
#include <array>
#include <cstdint>
#include <cstring>

#include <vector>

#include "core/ray_math_cpu.h"
#include "core/rendered_image.h"

namespace bc {

// boundary[k]: the smallest float whose code is k + 1 (sRGB (k + 0.5) / 255, decoded).
const std::array<float, BC_SRGB8_BOUNDARIES>& srgb8_boundaries();

// The byte of a linear value, exactly as the device packs it (the device's binary search over
// the boundaries), by table: the code at the start of each run of 2^16 float bit patterns below
// 1.0, then a step or two up the boundaries. A binary search per channel was a tenth of a default
// render's CPU time.
constexpr uint32_t kSrgb8BucketShift = 16;
constexpr uint32_t kFloatOneBits = 0x3f800000u;
struct Srgb8Table {
  std::array<uint8_t, (kFloatOneBits >> kSrgb8BucketShift)> first_code;
  const float* boundary;
};
const Srgb8Table& srgb8_table();

inline uint8_t srgb8(float linear, const Srgb8Table& table = srgb8_table())
{
  uint32_t bits;
  std::memcpy(&bits, &linear, sizeof bits);
  // At or above 1.0, infinities, NaNs and everything negative (sign bit): 255 or 0.
  if (bits >= kFloatOneBits) return linear >= 1.0f ? 255 : 0;
  uint32_t code = table.first_code[bits >> kSrgb8BucketShift];
  while (code < BC_SRGB8_BOUNDARIES && table.boundary[code] <= linear) ++code;
  return static_cast<uint8_t>(code);
}

// The 8-bit sRGB RGBA bytes of an image's shaded colours, as the PNG writer and pack_rgba8.
std::vector<uint8_t> rgba8_of(const RenderedImage& image);

}  // namespace bc
