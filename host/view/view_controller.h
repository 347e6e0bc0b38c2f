#pragma once
// What `blobcast view` does with input, without OpenGL: the mouse and keys drive the camera
// and the quality dial, and the controller decides each frame's resolution and method.
// GLFW's callbacks and the scripted events (--events) call the same handlers.
#include <optional>
#include <string>

#include "scene/scene.h"
#include "view/camera_control.h"

namespace bc {

enum class MouseButton { Left, Right, Middle };

// A key by name: "A".."Z", "0".."9", or minus, equal, escape, backspace, home, space.
struct KeyPress {
  std::string name;
  bool shift = false;
};

// The dial the keys turn: the settings of the full-quality ("final") frame.
struct QualitySettings {
  int method = 1;              // BC_METHOD_*
  double scale = 1;            // render size / window size: 1, 1/2, ... kMinScale
  double newton_tolerance = 1e-4;
  std::optional<int> k_largest;  // render.k_largest (0: exact), once enable_k_largest is called
  bool progressive = true;     // preview frames while the camera moves
};

inline constexpr double kMinScale = 1.0 / 8;
inline constexpr double kMinNewtonTolerance = 1e-7;
inline constexpr double kMaxNewtonTolerance = 1e-1;

// What one frame renders.
struct FramePlan {
  int width = 0, height = 0;
  int method = 1;
  double newton_tolerance = 1e-4;
  bool preview = false;  // the fast frame while the camera moves: half the scale, Newton only
};

// The plan for a window of window_width x window_height pixels.
FramePlan plan_frame(const QualitySettings& q, bool moving, int window_width, int window_height);

// "newton+interval, scale 1/2, newton tolerance 0.001, progressive on" (the log and overlay).
std::string describe_settings(const QualitySettings& q);

// The scene `base` seen through `camera` at the plan's size and settings.
Scene planned_scene(const Scene& base, const Camera& camera, const QualitySettings& q, const FramePlan& plan);

// The requests a key makes that the window carries out (the controller only records them).
struct ViewRequests {
  bool reload = false, save = false, quit = false;
  bool sim_pause = false, sim_step = false, sim_reset = false;
};

class ViewController {
 public:
  ViewController(const Camera& camera, const QualitySettings& quality);

  // Input, in window pixels (y down).
  void mouse_button(MouseButton button, bool pressed, double x, double y);
  void cursor_moved(double x, double y);
  void scroll(double steps);
  // Returns false for a key with no binding (the caller may say so).
  bool key(const KeyPress& key);

  void set_viewport(int width, int height);
  int viewport_width() const { return viewport_width_; }
  int viewport_height() const { return viewport_height_; }

  CameraControl& camera() { return camera_; }
  const QualitySettings& quality() const { return quality_; }
  bool overlay_visible() const { return overlay_visible_; }
  void set_overlay_visible(bool on) { overlay_visible_ = on; }
  // Puts render.k_largest on the dial, 0..max_value (the K keys are inert otherwise).
  void enable_k_largest(int value, int max_value);

  // The camera moved since the last rendered frame, or a drag is under way.
  bool moving() const { return camera_changed_ || drag_ != Drag::None; }
  // Anything changed since the last rendered frame (camera, settings, viewport).
  bool dirty() const { return dirty_ || camera_changed_; }
  void frame_rendered()
  {
    camera_changed_ = false;
    dirty_ = false;
  }
  void mark_dirty() { dirty_ = true; }

  // The requests since the last call, cleared.
  ViewRequests take_requests();
  // A line describing the last settings change, cleared ("" when none).
  std::string take_settings_change();

 private:
  enum class Drag { None, Orbit, Pan };
  CameraControl camera_;
  QualitySettings quality_;
  ViewRequests requests_;
  std::string settings_change_;
  Drag drag_ = Drag::None;
  double last_x_ = 0, last_y_ = 0;
  int viewport_width_ = 1, viewport_height_ = 1;
  int k_max_ = 0;
  bool camera_changed_ = false, dirty_ = true, overlay_visible_ = true;
};

}  // namespace bc
