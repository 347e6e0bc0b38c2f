#pragma once
// The fitted field F(x) as the renderer defines it: F = sum s_i k(q_i) (sum mode) or
// F = sum K_i^2 / sum K_i with K_i = s_i k(q_i) (ratio mode), q_i = |x - c_i|^2 / R_i^2,
// evaluated with the renderer's own cpu64::kernel_value and kernel_slope. A spatial grid
// finds the nodes whose support reaches x.
#include <vector>

#include <glm/glm.hpp>

#include "core/ray_math_cpu.h"
#include "fit/sphere_grid.h"
#include "scene/scene.h"

namespace bc::fit {

class BlobField {
 public:
  BlobField(const FieldSettings& field, const std::vector<SceneNode>& nodes);

  double value(glm::dvec3 x) const;
  // F and its spatial gradient.
  double value_gradient(glm::dvec3 x, glm::dvec3& gradient) const;
  double threshold() const { return field_.threshold; }
  const RenderParams& params() const { return params_; }
  const std::vector<SceneNode>& nodes() const { return nodes_; }
  // The box holding every node's support.
  glm::dvec3 support_lo() const { return lo_; }
  glm::dvec3 support_hi() const { return hi_; }

  // Moves x onto F = T by Newton steps along the gradient; false when it does not converge
  // (no gradient, or more than `max_steps`). `max_step` caps each step's length.
  bool project_to_surface(glm::dvec3& x, double max_step, int max_steps = 40) const;

 private:
  FieldSettings field_;
  RenderParams params_;
  std::vector<SceneNode> nodes_;
  SphereGrid grid_;
  glm::dvec3 lo_{0}, hi_{0};
};

}  // namespace bc::fit
