#pragma once
// The camera as matrices, for files other tools read (OpenEXR's worldToCamera / worldToNDC).
// The rays are those of the render kernel (cl_kernels/ray_math.h): pixel (i, j)'s centre looks
// along f + x r + y u, x = (2 (i + 0.5) / W - 1) tan(fov_y / 2) W / H, y = (1 - 2 (j + 0.5) / H) tan(fov_y / 2).
#include <glm/glm.hpp>

#include "scene/scene.h"

namespace bc {

struct CameraMatrices {
  // Column vectors (glm): p_camera = world_to_camera * (p, 1). OpenEXR's camera space, left-handed:
  // x right, y up, z the viewing direction, the camera at the origin.
  glm::dmat4 world_to_camera;
  // NDC (OpenEXR): x right, y down, (0, 0) the image's upper-left corner, (1, 1) its lower-right;
  // after the division by w (the camera-space depth z); z / w is 1 / depth.
  glm::dmat4 world_to_ndc;
};
CameraMatrices camera_matrices(const Camera& camera);

}  // namespace bc
