#include "scene/camera_framing.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace bc {

glm::dvec3 framing_direction() { return glm::normalize(glm::dvec3(1.0, 0.75, 1.25)); }

Camera frame_nodes(const std::vector<SceneNode>& nodes)
{
  if (nodes.empty()) fail("camera framing: no nodes to frame");
  // The centre of the box around all node spheres, then the smallest sphere about it
  // that holds them all (within sqrt(3) of the optimum, exact for boxes and symmetric sets).
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (const SceneNode& n : nodes) {
    lo = glm::min(lo, n.centre - n.radius);
    hi = glm::max(hi, n.centre + n.radius);
  }
  glm::dvec3 centre = 0.5 * (lo + hi);
  double radius = 0;
  for (const SceneNode& n : nodes) radius = std::max(radius, glm::length(n.centre - centre) + n.radius);
  if (!(radius > 0) || !std::isfinite(radius)) fail("camera framing: the nodes' bounding sphere has radius ", radius);

  Camera c;
  c.fov_y = 40;
  c.up = {0, 1, 0};
  c.look_at = centre;
  // A sphere of radius r seen from distance d fills the half-angle asin(r / d).
  double half = c.fov_y * 0.5 * M_PI / 180;
  double distance = 1.05 * radius / std::sin(half);
  c.position = centre + distance * framing_direction();
  return c;
}

}  // namespace bc
