/* Linear colour to 8-bit sRGB, the one encoding of the PNG writer (host/io/image_output.cpp)
 * and of the device's display outputs (render_tiles.cl, display_image.cl). The code of a value
 * is the number of code boundaries at or below it, found by comparisons only, so host and
 * device give the same byte whatever their pow(). The 255 boundaries (the linear value where
 * code k + 1 begins, sRGB (k + 0.5) / 255 decoded in double) come from
 * host/render/srgb_encoding.cpp. No include guard: the C++ side includes it per namespace. */

#define BC_SRGB8_BOUNDARIES 255
/* The table: the code at the start of each run of 2^16 float bit patterns below 1.0. */
#define BC_SRGB8_BUCKET_SHIFT 16
#define BC_FLOAT_ONE_BITS 0x3f800000u
#define BC_SRGB8_BUCKETS (BC_FLOAT_ONE_BITS >> BC_SRGB8_BUCKET_SHIFT)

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

/* The same code by table (first_code: srgb8_code at each bucket's first float), then a step or
 * two up the boundaries: the binary search per channel was a tenth of a default render's CPU on
 * the host and as much again in the device's packing. bits: linear's IEEE bit pattern. */
BC_FN uint srgb8_code_by_table(float linear, uint bits, BC_GLOBAL const unsigned char* first_code,
                               BC_GLOBAL const float* boundary)
{
  /* At or above 1.0, infinities, NaNs and everything negative (sign bit): 255 or 0. */
  if (bits >= BC_FLOAT_ONE_BITS) return linear >= 1.0f ? 255u : 0u;
  uint code = first_code[bits >> BC_SRGB8_BUCKET_SHIFT];
  while (code < BC_SRGB8_BOUNDARIES && boundary[code] <= linear) ++code;
  return code;
}

#ifdef __OPENCL_VERSION__
/* A shaded colour as 8-bit sRGB RGBA, opaque: the PNG's bytes (the device's packing, its
 * image-only render and its display image). */
uchar4 srgb8_rgba(float4 c, __global const uchar* srgb_first_code, __global const float* srgb_boundary)
{
  uint4 bits = as_uint4(c);
  return (uchar4)((uchar)srgb8_code_by_table(c.x, bits.x, srgb_first_code, srgb_boundary),
                  (uchar)srgb8_code_by_table(c.y, bits.y, srgb_first_code, srgb_boundary),
                  (uchar)srgb8_code_by_table(c.z, bits.z, srgb_first_code, srgb_boundary), (uchar)255);
}
#endif
