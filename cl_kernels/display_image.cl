/* The shaded colour written into an image for display (a GL texture shared through
 * clCreateFromGLTexture, format CL_RGBA / CL_UNORM_INT8, i.e. GL_RGBA8): the same sRGB codes
 * as pack_rgba8, written as code / 255 so the texture holds the PNG's bytes. Its own program:
 * a device without image support still renders everything else. */
#include "device_compat.h"
#include "shared_types.h"
#include "color_encoding.h"

__kernel void write_display_image(__global const PixelResult* pixels, __global const float* srgb_boundary,
                                  __global const uchar* srgb_first_code, int width, int height,
                                  __write_only image2d_t image)
{
  int i = get_global_id(0), j = get_global_id(1);
  if (i >= width || j >= height) return;
  float4 v = convert_float4(srgb8_rgba(pixels[j * width + i].rgba, srgb_first_code, srgb_boundary)) / 255.0f;
  write_imagef(image, (int2)(i, j), v);
}
