#pragma once
// The scene a fit writes: its nodes and field, a camera that frames the target, lights.
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace bc::fit {

// A camera looking at the box's centre from `view` (a direction, need not be unit), far
// enough that the box's bounding sphere fits the vertical field of view with some margin.
Camera framing_camera(glm::dvec3 lo, glm::dvec3 hi, glm::dvec3 view, int width, int height, double fov_y = 35);

Scene fit_scene(const FieldSettings& field, const std::vector<SceneNode>& nodes, const Camera& camera,
                const std::string& source);

}  // namespace bc::fit
