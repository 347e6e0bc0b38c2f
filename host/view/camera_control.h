#pragma once
// The interactive camera of `blobcast view`: orbit, pan and zoom about the look-at point,
// as plain math on bc::Camera (no OpenGL), so that tests cover it without a window.
//
// Screen conventions: pixels, x to the right, y downwards (GLFW's cursor coordinates).
// - orbit: dragging right turns the scene right, i.e. the camera moves to its own left
//   around look_at (about the camera's `up`); dragging down moves the camera up over the
//   scene. The distance to look_at is kept; the elevation stops kMaxElevationDegrees short
//   of `up`, so the view never flips.
// - pan: the scene follows the cursor: position and look_at move together, by the distance
//   that one pixel spans at the look_at depth.
// - zoom: one wheel step up (+1) moves the camera kZoomPerStep of the way closer to look_at;
//   negative steps move it away.
#include "scene/scene.h"

namespace bc {

inline constexpr double kOrbitDegreesPerPixel = 0.4;
inline constexpr double kMaxElevationDegrees = 89.0;
inline constexpr double kZoomPerStep = 0.1;
inline constexpr double kMinZoomDistance = 1e-6;  // relative to the starting distance

class CameraControl {
 public:
  explicit CameraControl(const Camera& camera);

  const Camera& camera() const { return camera_; }
  // Replaces the camera (a reload keeps the view; a scene file's camera resets it).
  void set_camera(const Camera& camera);

  // dx, dy: cursor movement in pixels; viewport_height: the window's height in pixels.
  void orbit(double dx, double dy);
  void pan(double dx, double dy, int viewport_height);
  void zoom(double steps);

  double distance() const;

 private:
  Camera camera_;
  double min_distance_;
};

}  // namespace bc
