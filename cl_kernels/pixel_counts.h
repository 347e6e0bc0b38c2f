/* What a render counts over its pixels (RenderStats): written once, for the device's count
 * pass (render_tiles.cl: count_pixels, so a PNG-only render need not read its pixels back) and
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

BC_FN void count_pixel(PixelResult px, PixelCount* c)
{
  c[BC_COUNT_HITS] += (px.status == BC_STATUS_NEWTON || px.status == BC_STATUS_INTERVAL) ? 1 : 0;
  c[BC_COUNT_NEWTON_HITS] += px.status == BC_STATUS_NEWTON ? 1 : 0;
  c[BC_COUNT_INTERVAL_HITS] += px.status == BC_STATUS_INTERVAL ? 1 : 0;
  c[BC_COUNT_UNRESOLVED] += px.status == BC_STATUS_UNRESOLVED ? 1 : 0;
  c[BC_COUNT_FELL_BACK] += (px.flags & BC_FLAG_FELL_BACK) ? 1 : 0;
  c[BC_COUNT_STREAMED] += (px.flags & BC_FLAG_STREAMED) ? 1 : 0;
  c[BC_COUNT_UNCERTIFIED] += (px.flags & BC_FLAG_UNCERTIFIED) ? 1 : 0;
  c[BC_COUNT_EVALUATIONS] += px.field_evaluations;
  c[BC_COUNT_ITERATIONS] += px.newton_iterations;
}

#endif
