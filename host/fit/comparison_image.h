#pragma once
// The fit's comparison image (`blobcast fit --image`): three panels of the same camera —
// the target (CPU ray caster), the fit (the OpenCL renderer) and the target's surface coloured
// by its distance to the fit — under a title strip naming them, above a strip with the
// numbers (RMS, 99th percentile, Hausdorff, components) and the error panel's colour scale.
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "fit/fit_metrics.h"
#include "render/renderer.h"

namespace bc::fit {

// The colour scale of the error panel: error / full scale in [0, 1] (clamped) from blue
// through cyan, green and yellow to red, linear RGB.
glm::vec3 error_colour(double fraction);

// Where the parts lie in the image for panels of side `size` (pixels, y down).
struct ComparisonLayout {
  int panel = 0;        // panel side
  int title_height = 0; // strip above the panels
  int footer_height = 0;
  int width = 0, height = 0;
  int text_scale = 1;   // font pixel size
  int panel_x(int index) const { return index * panel; }  // 0 target, 1 fit, 2 error
  int panel_y() const { return title_height; }
  int legend_x = 0, legend_y = 0, legend_width = 0, legend_height = 0;  // the colour bar
};
ComparisonLayout comparison_layout(int panel_size);

// The target render's hit pixels coloured by error[pixel] / full_scale, shaded by the target's
// own lightness so the shape stays readable; error < 0 marks a miss (background kept).
RenderedImage error_panel(const RenderedImage& target, const std::vector<double>& error, double full_scale);

struct ComparisonNumbers {
  FitError error;
  size_t target_components = 0;
  size_t nodes = 0;
  double full_scale = 0;  // the error panel's full scale, x diagonal
};

// target | fit | error, with the labels and the legend. All three panels square, same size.
RenderedImage comparison_image(const RenderedImage& target, const RenderedImage& fit, const RenderedImage& error,
                               const ComparisonNumbers& numbers);

}  // namespace bc::fit
