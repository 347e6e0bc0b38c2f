#include "scene/camera_matrices.h"

#include <cmath>

namespace bc {

CameraMatrices camera_matrices(const Camera& cam)
{
  // The render's basis (render/frame_setup.cpp): forward, right = forward x up, true up.
  glm::dvec3 f = glm::normalize(cam.look_at - cam.position);
  glm::dvec3 r = glm::normalize(glm::cross(f, cam.up));
  glm::dvec3 u = glm::cross(r, f);
  glm::dmat4 view(1.0);
  for (int k = 0; k < 3; ++k) {  // glm is column-major: view[column][row]
    view[k][0] = r[k];
    view[k][1] = u[k];
    view[k][2] = f[k];
  }
  view[3][0] = -glm::dot(r, cam.position);
  view[3][1] = -glm::dot(u, cam.position);
  view[3][2] = -glm::dot(f, cam.position);
  double ty = std::tan(cam.fov_y * M_PI / 360.0), tx = ty * cam.width / cam.height;
  // x' = x / (2 tx) + z / 2, y' = -y / (2 ty) + z / 2, z' = 1, w' = z.
  glm::dmat4 ndc(0.0);
  ndc[0][0] = 0.5 / tx;
  ndc[1][1] = -0.5 / ty;
  ndc[2][0] = 0.5;
  ndc[2][1] = 0.5;
  ndc[2][3] = 1;
  ndc[3][2] = 1;
  return {view, ndc * view};
}

}  // namespace bc
