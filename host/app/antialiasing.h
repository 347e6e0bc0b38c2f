#pragma once
// Anti-aliasing (`render --samples N`, N = s x s): the frame is rendered at s times the width and
// height, so each pixel gets s x s sub-pixel rays at the centres of a regular stratification of
// the pixel, and each block of s x s results is reduced to one pixel: colour averaged (coverage,
// the alpha, becomes the fraction of rays that hit), depth, normal and status from the nearest
// hit (the surface the pixel shows in front), iterations and evaluations averaged, flags or'ed.
#include "render/renderer.h"

namespace bc {

// s for N samples a pixel: N must be a square, 1..kMaxSamples. Fails naming `where`.
inline constexpr int kMaxSamples = 64;
int samples_per_side(int samples, const char* where = "render.samples");

// The image of `fine` (s times as wide and high) with one pixel per s x s block; its stats stay
// those of every ray.
RenderedImage resolve_samples(const RenderedImage& fine, int side);

}  // namespace bc
