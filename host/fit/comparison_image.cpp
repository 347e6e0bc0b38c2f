#include "fit/comparison_image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "io/bitmap_font.h"

namespace bc::fit {
namespace {

const glm::vec3 kStrip(0.02f, 0.02f, 0.025f);  // strip background, linear RGB
const glm::vec3 kText(1.0f, 1.0f, 1.0f);

PixelResult flat_pixel(glm::vec3 c)
{
  PixelResult p{};
  p.rgba = {c.x, c.y, c.z, 1.0f};
  p.status = BC_STATUS_MISS;
  return p;
}

void fill(RenderedImage& img, int x, int y, int w, int h, glm::vec3 c)
{
  for (int j = std::max(y, 0); j < std::min(y + h, img.height); ++j)
    for (int i = std::max(x, 0); i < std::min(x + w, img.width); ++i) img.pixels[static_cast<size_t>(j) * img.width + i] = flat_pixel(c);
}

void draw_text(RenderedImage& img, const std::string& text, int x, int y, int scale)
{
  for (const PixelRect& r : layout_text(text, x, y, scale)) fill(img, r.x, r.y, r.width, r.height, kText);
}

void paste(RenderedImage& dst, const RenderedImage& src, int x0, int y0)
{
  for (int j = 0; j < src.height; ++j)
    for (int i = 0; i < src.width; ++i)
      dst.pixels[static_cast<size_t>(y0 + j) * dst.width + x0 + i] = src.pixels[static_cast<size_t>(j) * src.width + i];
}

std::string percent(double fraction)
{
  char s[32];
  std::snprintf(s, sizeof s, "%.3g%%", 100 * fraction);
  return s;
}

}  // namespace

glm::vec3 error_colour(double fraction)
{
  static const glm::vec3 stops[] = {{0.0f, 0.05f, 0.6f}, {0.0f, 0.6f, 0.9f}, {0.1f, 0.75f, 0.1f}, {0.95f, 0.85f, 0.0f},
                                    {0.9f, 0.02f, 0.0f}};
  double t = std::clamp(std::isfinite(fraction) ? fraction : 1.0, 0.0, 1.0) * 4;
  int k = std::min(static_cast<int>(t), 3);
  float u = static_cast<float>(t - k);
  return stops[k] * (1 - u) + stops[k + 1] * u;
}

ComparisonLayout comparison_layout(int size)
{
  ComparisonLayout l;
  l.panel = size;
  l.text_scale = std::max(1, size / 256);
  int line = kLineAdvance * l.text_scale;
  l.title_height = line + 2 * l.text_scale;
  l.footer_height = 3 * line + 4 * l.text_scale;
  l.width = 3 * size;
  l.height = l.title_height + size + l.footer_height;
  l.legend_x = 2 * size + 2 * l.text_scale;
  l.legend_y = l.title_height + size + l.text_scale + line;
  l.legend_width = size - 4 * l.text_scale;
  l.legend_height = line - 2 * l.text_scale;
  return l;
}

RenderedImage error_panel(const RenderedImage& target, const std::vector<double>& error, double full_scale)
{
  if (error.size() != target.pixels.size())
    fail("error panel: ", error.size(), " errors for ", target.pixels.size(), " pixels");
  if (!(full_scale > 0)) fail("error panel: the full scale ", full_scale, " must be > 0");
  RenderedImage out = target;
  for (size_t k = 0; k < error.size(); ++k) {
    if (error[k] < 0) continue;
    const PixelResult& t = target.pixels[k];
    float light = 0.3f + 0.7f * std::clamp(std::max({t.rgba.x, t.rgba.y, t.rgba.z}), 0.0f, 1.0f);
    glm::vec3 c = error_colour(error[k] / full_scale) * light;
    out.pixels[k].rgba = {c.x, c.y, c.z, 1.0f};
  }
  return out;
}

RenderedImage comparison_image(const RenderedImage& target, const RenderedImage& fit, const RenderedImage& error,
                               const ComparisonNumbers& n)
{
  for (const RenderedImage* p : {&target, &fit, &error})
    if (p->width != target.width || p->height != target.height || p->width != p->height)
      fail("comparison image: the panels must be square and of one size (", target.width, "x", target.height, ", ",
           fit.width, "x", fit.height, ", ", error.width, "x", error.height, ")");
  ComparisonLayout l = comparison_layout(target.width);
  RenderedImage out;
  out.width = l.width;
  out.height = l.height;
  out.pixels.assign(static_cast<size_t>(out.width) * out.height, flat_pixel(kStrip));
  paste(out, target, l.panel_x(0), l.panel_y());
  paste(out, fit, l.panel_x(1), l.panel_y());
  paste(out, error, l.panel_x(2), l.panel_y());

  int s = l.text_scale, pad = 2 * s, line = kLineAdvance * s;
  draw_text(out, "target", l.panel_x(0) + pad, s, s);
  draw_text(out, "fit: " + std::to_string(n.nodes) + " nodes", l.panel_x(1) + pad, s, s);
  draw_text(out, "error: distance target->fit", l.panel_x(2) + pad, s, s);

  const FitError& e = n.error;
  int y = l.panel_y() + l.panel + s;
  draw_text(out, "RMS " + percent(e.rms) + "  hausdorff " + percent(e.hausdorff) + " of the diagonal", pad, y, s);
  draw_text(out, "target->fit p99 " + percent(e.target_to_fit.p99) + "  fit->target p99 " + percent(e.fit_to_target.p99),
            pad, y + line, s);
  draw_text(out, "components: fit " + std::to_string(e.components) + ", target " + std::to_string(n.target_components),
            pad, y + 2 * line, s);
  draw_text(out, "0", l.legend_x, y, s);
  std::string top = percent(n.full_scale) + " of diag. or more";
  draw_text(out, top, l.legend_x + l.legend_width - text_width(top, s), y, s);
  for (int i = 0; i < l.legend_width; ++i)
    fill(out, l.legend_x + i, l.legend_y, 1, l.legend_height, error_colour((i + 0.5) / l.legend_width));
  out.stats = summarize(out.pixels);
  return out;
}

}  // namespace bc::fit
