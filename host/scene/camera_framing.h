#pragma once
// A default camera for scenes that have none (particle files): it frames all nodes.
#include <vector>

#include "scene/scene.h"

namespace bc {

// The view direction of the framing camera, from the centre towards the camera: a 3/4 view
// from the front right and above (unit).
glm::dvec3 framing_direction();

// Looks at the centre of the nodes' bounding sphere (each node counted with its radius R)
// from framing_direction(), up +y, fov_y 40, at the distance where the sphere fits the
// vertical field of view with a 5% margin; width and height keep Camera's defaults.
// Fails (bc::Error) on an empty node list.
Camera frame_nodes(const std::vector<SceneNode>& nodes);

}  // namespace bc
