#pragma once
// Screenshots of the viewer: 8-bit RGBA rows (row 0 the top) to a PNG, atomically (a
// temporary file in the same folder, then rename).
#include <string>
#include <vector>

namespace bc {

void write_rgba8_png(const std::string& path, int width, int height, const std::vector<unsigned char>& rgba);

// The first free pair DIR/view_NNNN.png + DIR/view_NNNN.json (NNNN from 0001), as the base
// path without extension.
std::string next_capture_base(const std::string& dir);

}  // namespace bc
