#include "core/srgb_encoding.h"

#include <cmath>

namespace bc {

const std::array<float, BC_SRGB8_BOUNDARIES>& srgb8_boundaries()
{
  static const std::array<float, BC_SRGB8_BOUNDARIES> table = [] {
    std::array<float, BC_SRGB8_BOUNDARIES> b{};
    for (int k = 0; k < BC_SRGB8_BOUNDARIES; ++k) {
      double s = (k + 0.5) / 255.0;  // where round(255 s) steps from k to k + 1
      double linear = s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
      float f = static_cast<float>(linear);
      if (static_cast<double>(f) < linear) f = std::nextafter(f, 2.0f);  // the first float at or past it
      b[k] = f;
    }
    return b;
  }();
  return table;
}

}  // namespace bc

namespace bc {

const Srgb8Table& srgb8_table()
{
  static const Srgb8Table table = [] {
    Srgb8Table t{};
    t.boundary = srgb8_boundaries().data();
    for (uint32_t b = 0; b < t.first_code.size(); ++b) {
      uint32_t bits = b << BC_SRGB8_BUCKET_SHIFT;
      float first;
      std::memcpy(&first, &bits, sizeof first);
      t.first_code[b] = static_cast<uint8_t>(cpu32::srgb8_code(first, t.boundary));
    }
    return t;
  }();
  return table;
}

std::vector<uint8_t> rgba8_of(const RenderedImage& img)
{
  std::vector<uint8_t> bytes(img.pixels.size() * 4);
  const Srgb8Table& table = srgb8_table();
  for (size_t k = 0; k < img.pixels.size(); ++k) {
    const float4& c = img.pixels[k].rgba;
    bytes[4 * k + 0] = srgb8(c.x, table);
    bytes[4 * k + 1] = srgb8(c.y, table);
    bytes[4 * k + 2] = srgb8(c.z, table);
    bytes[4 * k + 3] = 255;  // opaque: the image shows the background
  }
  return bytes;
}

}  // namespace bc
