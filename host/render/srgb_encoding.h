#pragma once
// The 8-bit sRGB encoding of the PNG writer and the device's display outputs, written once
// (cl_kernels/color_encoding.h): the code boundaries are computed here, in double.
#include <array>
#include <cstdint>

#include "core/ray_math_cpu.h"

namespace bc {

// boundary[k]: the smallest float whose code is k + 1 (sRGB (k + 0.5) / 255, decoded).
const std::array<float, BC_SRGB8_BOUNDARIES>& srgb8_boundaries();

// The byte of a linear value, exactly as the device packs it.
inline uint8_t srgb8(float linear)
{
  return static_cast<uint8_t>(cpu32::srgb8_code(linear, srgb8_boundaries().data()));
}

}  // namespace bc
