#include "fit/fit_scene.h"

#include <cmath>

namespace bc::fit {

Camera framing_camera(glm::dvec3 lo, glm::dvec3 hi, glm::dvec3 view, int width, int height, double fov_y)
{
  Camera cam;
  glm::dvec3 centre = 0.5 * (lo + hi);
  double radius = 0.5 * glm::length(hi - lo);
  double half = fov_y * M_PI / 360;
  if (width < height) half = std::atan(std::tan(half) * width / height);  // the narrower side limits
  double distance = 1.08 * radius / std::sin(half);
  cam.position = centre + distance * glm::normalize(view);
  cam.look_at = centre;
  cam.up = {0, 1, 0};
  if (glm::length(glm::cross(glm::normalize(view), cam.up)) < 1e-3) cam.up = {0, 0, 1};
  cam.fov_y = fov_y;
  cam.width = width;
  cam.height = height;
  return cam;
}

Scene fit_scene(const FieldSettings& field, const std::vector<SceneNode>& nodes, const Camera& camera,
                const std::string& source)
{
  Scene s;
  s.source = source;
  s.camera = camera;
  s.field = field;
  s.nodes = nodes;
  // A key light from above the camera's left shoulder and a cool fill from the right.
  glm::dvec3 f = glm::normalize(camera.look_at - camera.position);
  glm::dvec3 r = glm::normalize(glm::cross(f, camera.up)), u = glm::cross(r, f);
  s.lights = {{glm::normalize(-0.45 * r + 0.7 * u - 0.55 * f), {0.88, 0.85, 0.80}},
              {glm::normalize(0.7 * r - 0.1 * u - 0.5 * f), {0.25, 0.28, 0.35}}};
  s.lights_follow_camera = false;
  s.render.tile_size = 16;
  return s;
}

}  // namespace bc::fit
