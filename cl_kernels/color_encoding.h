/* Linear colour to 8-bit sRGB, the one encoding of the PNG writer (host/io/image_output.cpp)
 * and of the device's display outputs (render_tiles.cl, display_image.cl). The code of a value
 * is the number of code boundaries at or below it, found by comparisons only, so host and
 * device give the same byte whatever their pow(). The 255 boundaries (the linear value where
 * code k + 1 begins, sRGB (k + 0.5) / 255 decoded in double) come from
 * host/render/srgb_encoding.cpp. No include guard: the C++ side includes it per namespace. */

#define BC_SRGB8_BOUNDARIES 255

BC_FN uint srgb8_code(real linear, BC_GLOBAL const float* boundary)
{
  uint lo = 0, hi = 255; /* boundary[k] <= linear for every k < code; NaN gives 0 */
  while (lo < hi) {
    uint mid = (lo + hi + 1) / 2;
    if (boundary[mid - 1] <= linear) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}
