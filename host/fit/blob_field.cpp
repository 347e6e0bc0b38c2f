#include "fit/blob_field.h"

#include <cmath>

#include "fit/kernel_taylor.h"

namespace bc::fit {

BlobField::BlobField(const FieldSettings& field, const std::vector<SceneNode>& nodes)
    : field_(field), params_(kernel_params(field)), nodes_(nodes)
{
  std::vector<glm::dvec3> centres;
  std::vector<double> radii;
  lo_ = glm::dvec3(INFINITY);
  hi_ = glm::dvec3(-INFINITY);
  for (const SceneNode& n : nodes_) {
    centres.push_back(n.centre);
    radii.push_back(n.radius);
    lo_ = glm::min(lo_, n.centre - n.radius);
    hi_ = glm::max(hi_, n.centre + n.radius);
  }
  grid_ = SphereGrid(centres, radii);
}

double BlobField::value(glm::dvec3 x) const
{
  glm::dvec3 g;
  return value_gradient(x, g);
}

double BlobField::value_gradient(glm::dvec3 x, glm::dvec3& gradient) const
{
  uint32_t count;
  const uint32_t* list = grid_.candidates(x, count);
  double s1 = 0, s2 = 0;
  glm::dvec3 g1(0), g2(0);
  for (uint32_t m = 0; m < count; ++m) {
    const SceneNode& n = nodes_[list[m]];
    glm::dvec3 d = x - n.centre;
    double inv_r2 = 1 / (n.radius * n.radius);
    double q = glm::dot(d, d) * inv_r2;
    if (q >= 1) continue;
    double k = n.strength * cpu64::kernel_value(&params_, q);
    glm::dvec3 gk = (n.strength * cpu64::kernel_slope(&params_, q) * 2 * inv_r2) * d;
    s1 += k;
    g1 += gk;
    s2 += k * k;
    g2 += (2 * k) * gk;
  }
  if (field_.mode == BC_MODE_SUM) {
    gradient = g1;
    return s1;
  }
  if (!(s1 > 0)) {
    gradient = glm::dvec3(0);
    return 0;
  }
  double f = s2 / s1;
  gradient = (g2 - f * g1) / s1;
  return f;
}

bool BlobField::project_to_surface(glm::dvec3& x, double max_step, int max_steps) const
{
  double T = field_.threshold;
  for (int it = 0; it < max_steps; ++it) {
    glm::dvec3 g;
    double f = value_gradient(x, g) - T;
    double g2 = glm::dot(g, g);
    if (!(g2 > 0)) return false;
    glm::dvec3 step = -(f / g2) * g;
    double len = glm::length(step);
    if (len > max_step) step *= max_step / len;
    x += step;
    if (len < 1e-10 * max_step) return true;
  }
  glm::dvec3 g;
  return std::fabs(value_gradient(x, g) - T) < 1e-9 * T;
}

}  // namespace bc::fit
