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

// The byte of a linear value, exactly as the device packs it: srgb8_code_by_table over the
// table (cl_kernels/color_encoding.h), which equals the binary search over the boundaries.
struct Srgb8Table {
  std::array<uint8_t, BC_SRGB8_BUCKETS> first_code;
  const float* boundary;
};
const Srgb8Table& srgb8_table();

inline uint8_t srgb8(float linear, const Srgb8Table& table = srgb8_table())
{
  uint32_t bits;
  std::memcpy(&bits, &linear, sizeof bits);
  return static_cast<uint8_t>(cpu32::srgb8_code_by_table(linear, bits, table.first_code.data(), table.boundary));
}

// The 8-bit sRGB RGBA bytes of an image's shaded colours, as the PNG writer and pack_rgba8.
std::vector<uint8_t> rgba8_of(const RenderedImage& image);

}  // namespace bc
