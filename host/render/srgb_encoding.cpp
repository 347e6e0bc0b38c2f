#include "render/srgb_encoding.h"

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
