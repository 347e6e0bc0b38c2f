/* What a render counts over its pixels (RenderStats): written once, for the device's count
 * pass (render_tiles.cl: count_rays, so a PNG-only render need not read its pixels back) and
 * the host's summarize (host/render/renderer.cpp). */
#ifndef BC_PIXEL_COUNTS_H
#define BC_PIXEL_COUNTS_H

#ifdef __OPENCL_VERSION__
typedef ulong PixelCount;
#else
typedef unsigned long long PixelCount;
#endif

#define BC_COUNT_HITS 0
#define BC_COUNT_NEWTON_HITS 1
#define BC_COUNT_INTERVAL_HITS 2
#define BC_COUNT_UNRESOLVED 3
#define BC_COUNT_FELL_BACK 4
#define BC_COUNT_STREAMED 5
#define BC_COUNT_UNCERTIFIED 6
#define BC_COUNT_EVALUATIONS 7
#define BC_COUNT_ITERATIONS 8
#define BC_PIXEL_COUNTS 9

/* One ray's fields as PixelResult holds them. */
BC_FN void count_ray(uint status, uint newton_iterations, uint field_evaluations, uint flags, PixelCount* c)
{
  c[BC_COUNT_HITS] += (status == BC_STATUS_NEWTON || status == BC_STATUS_INTERVAL) ? 1 : 0;
  c[BC_COUNT_NEWTON_HITS] += status == BC_STATUS_NEWTON ? 1 : 0;
  c[BC_COUNT_INTERVAL_HITS] += status == BC_STATUS_INTERVAL ? 1 : 0;
  c[BC_COUNT_UNRESOLVED] += status == BC_STATUS_UNRESOLVED ? 1 : 0;
  c[BC_COUNT_FELL_BACK] += (flags & BC_FLAG_FELL_BACK) ? 1 : 0;
  c[BC_COUNT_STREAMED] += (flags & BC_FLAG_STREAMED) ? 1 : 0;
  c[BC_COUNT_UNCERTIFIED] += (flags & BC_FLAG_UNCERTIFIED) ? 1 : 0;
  c[BC_COUNT_EVALUATIONS] += field_evaluations;
  c[BC_COUNT_ITERATIONS] += newton_iterations;
}

BC_FN void count_pixel(PixelResult px, PixelCount* c)
{
  count_ray(px.status, px.newton_iterations, px.field_evaluations, px.flags, c);
}

#endif
