#include "view/camera_control.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace bc {
namespace {

constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

// A unit vector perpendicular to `up`, for a camera that looks straight along it.
glm::dvec3 any_perpendicular(const glm::dvec3& up)
{
  glm::dvec3 axis = std::abs(up.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return glm::normalize(glm::cross(up, glm::cross(axis, up)));
}

}  // namespace

CameraControl::CameraControl(const Camera& camera) { set_camera(camera); }

void CameraControl::set_camera(const Camera& camera)
{
  double d = glm::length(camera.position - camera.look_at);
  if (!(d > 0) || !std::isfinite(d)) fail("view: the camera's position and look_at coincide; nothing to orbit about");
  camera_ = camera;
  min_distance_ = d * kMinZoomDistance;
}

double CameraControl::distance() const { return glm::length(camera_.position - camera_.look_at); }

void CameraControl::orbit(double dx, double dy)
{
  glm::dvec3 up = glm::normalize(camera_.up);
  glm::dvec3 offset = camera_.position - camera_.look_at;
  double d = glm::length(offset);
  glm::dvec3 dir = offset / d;
  double elevation = std::asin(std::clamp(glm::dot(dir, up), -1.0, 1.0));
  glm::dvec3 horizontal = dir - glm::dot(dir, up) * up;
  horizontal = glm::length(horizontal) > 1e-9 ? glm::normalize(horizontal) : any_perpendicular(up);
  // Positive angles about `up` move the camera towards its right (up x offset = right).
  double yaw = -dx * kOrbitDegreesPerPixel * kRadiansPerDegree;
  horizontal = std::cos(yaw) * horizontal + std::sin(yaw) * glm::cross(up, horizontal);
  double limit = kMaxElevationDegrees * kRadiansPerDegree;
  elevation = std::clamp(elevation + dy * kOrbitDegreesPerPixel * kRadiansPerDegree, -limit, limit);
  camera_.position = camera_.look_at + d * (std::cos(elevation) * horizontal + std::sin(elevation) * up);
}

void CameraControl::pan(double dx, double dy, int viewport_height)
{
  glm::dvec3 f = glm::normalize(camera_.look_at - camera_.position);
  glm::dvec3 r = glm::normalize(glm::cross(f, camera_.up));
  glm::dvec3 u = glm::cross(r, f);
  double per_pixel =
      2.0 * distance() * std::tan(0.5 * camera_.fov_y * kRadiansPerDegree) / std::max(1, viewport_height);
  glm::dvec3 shift = (-dx * r + dy * u) * per_pixel;
  camera_.position += shift;
  camera_.look_at += shift;
}

void CameraControl::zoom(double steps)
{
  glm::dvec3 offset = camera_.position - camera_.look_at;
  double d = glm::length(offset);
  double next = std::max(min_distance_, d * std::pow(1.0 - kZoomPerStep, steps));
  camera_.position = camera_.look_at + offset * (next / d);
}

}  // namespace bc
