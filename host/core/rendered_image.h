#pragma once
// A rendered frame as every layer passes it on: per-pixel results and the render's figures.
// Made by render/ (and judge/), written by io/, shown by view/.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/page_aligned.h"
#include "core/shared_types_host.h"

namespace bc {

struct RenderStats {
  double binning_seconds = 0;
  bool device_binning = false;  // the lists were built on the device (binning_seconds is its time)
  double kernel_seconds = 0;  // uploads, render and read-back, build and binning excluded
  double build_seconds = 0;
  size_t rays = 0, hits = 0, newton_hits = 0, interval_hits = 0, unresolved = 0;
  size_t fell_back = 0, streamed = 0;
  size_t uncertified = 0;  // rays that skipped a segment at hit_tolerance the bounds could not exclude
  double mean_evaluations = 0, mean_iterations = 0;
  size_t tile_entries = 0;
  uint32_t longest_list = 0;
  // render.k_largest > 0 (render/ambient_render.h): the grid's build, or its count pass alone
  // when no cell needed it, and its line for the log ("" when k_largest = 0).
  double ambient_build_seconds = 0;
  std::string ambient_summary;
};

struct RenderedImage {
  int width = 0, height = 0;
  // Row-major, j from the top; empty when the render kept them on the device. Page-aligned: on a
  // CPU device the render writes them in place (make_wrapping_output_buffer, cl/cl_objects.h).
  PageAlignedVector<PixelResult> pixels;
  // The shaded image as 8-bit sRGB RGBA (the PNG's bytes), when the renderer packed it on the
  // device; empty otherwise, and then made from `pixels` where needed (core/srgb_encoding.h).
  std::vector<uint8_t> rgba8;
  RenderStats stats;
};

}  // namespace bc
