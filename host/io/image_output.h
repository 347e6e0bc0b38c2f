#pragma once
// Writes rendered frames, atomically (a temporary file in the same folder, then rename), so a
// failed write never leaves a partial image behind. PNG goes through libpng, EXR through OpenEXR
// in its own module (io/exr_image_module.h), any other format through OpenImageIO
// (io/oiio_image_module.h): each module is loaded only when its format is written.
#include <string>

#include "io/exr_file.h"
#include "core/rendered_image.h"

namespace bc {

struct ImageWriteOptions {
  ExrCompression exr_compression = kDefaultExrCompression;
  float miss_depth = kDefaultMissDepth;  // the EXR's Z on misses
  std::optional<ExrCamera> camera;       // the EXR's worldToCamera / worldToNDC (the render job sets it)
};

// By extension: .png writes the shaded 8-bit sRGB image; .exr writes float channels
// R G B A Z N.X N.Y N.Z iterations status evaluations flags (io/exr_file.h); any other extension that
// OpenImageIO writes (.tif .jpg .bmp .hdr ...) the shaded image: 8-bit sRGB, linear float for
// float-only formats (.hdr .pfm), with alpha (1 on hits) where the format has it.
// A .png needs image.rgba8 or image.pixels, every other format image.pixels.
void write_image(const std::string& path, const RenderedImage& image, const ImageWriteOptions& options = {});

// The formats whose writer takes only the 8-bit image (.png): a render with only such outputs
// need not bring its per-pixel results back from the device.
bool writes_only_rgba8(const std::string& path);

// Before a render: path's extension has a writer (.exr: the EXR module is there, not yet loaded;
// other than .png and .exr this loads OpenImageIO). Fails naming path and the cause.
void check_image_format(const std::string& path);
// The same, and path's folder exists.
void check_image_output(const std::string& path);

}  // namespace bc
