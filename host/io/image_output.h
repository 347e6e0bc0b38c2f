#pragma once
// Writes rendered frames through OpenImageIO, atomically (a temporary file in the same
// folder, then rename), so a failed write never leaves a partial image behind.
#include <string>

#include "render/renderer.h"

namespace bc {

// By extension: .png writes the shaded 8-bit sRGB image; .exr writes float channels
// R G B A Z N.X N.Y N.Z iterations status evaluations.
void write_image(const std::string& path, const RenderedImage& image);

// Reads an EXR written by write_image back into pixel results (tests, comparisons).
RenderedImage read_exr(const std::string& path);

}  // namespace bc
