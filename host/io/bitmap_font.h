#pragma once
// A built-in 5x7 bitmap font (no font dependency): text becomes pixel rectangles, which the
// viewer's overlay fills with OpenGL and the fit's comparison image paints into its pixels.
// Lower case is drawn as upper case; characters outside the font as '?'.
#include <string>
#include <vector>

namespace bc {

inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6, kLineAdvance = 9;  // in font pixels

// Row r (0 = top) of the glyph for c: bit 4 is the leftmost column.
const unsigned char* glyph_rows(char c);

struct PixelRect {
  int x, y, width, height;  // window pixels, y down
};

// The lit font pixels of `text` with its top-left corner at (x, y), each font pixel a
// `scale` x `scale` square; runs of lit pixels in a row are merged into one rectangle.
std::vector<PixelRect> layout_text(const std::string& text, int x, int y, int scale);

// The width in window pixels of the longest line of text at `scale`.
int text_width(const std::string& text, int scale);

}  // namespace bc
