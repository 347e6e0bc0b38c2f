#include "view/view_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/shared_types_host.h"

namespace bc {
namespace {

std::string scale_text(double scale)
{
  if (scale >= 1) return "1";
  char buf[32];
  std::snprintf(buf, sizeof buf, "1/%d", static_cast<int>(std::lround(1 / scale)));
  return buf;
}

int scaled_size(int window, double scale) { return std::max(1, static_cast<int>(std::lround(window * scale))); }

}  // namespace

FramePlan plan_frame(const QualitySettings& q, bool moving, int window_width, int window_height)
{
  FramePlan plan;
  plan.preview = q.progressive && moving;
  double scale = plan.preview ? std::max(kMinScale / 2, q.scale / 2) : q.scale;
  plan.width = scaled_size(window_width, scale);
  plan.height = scaled_size(window_height, scale);
  plan.method = plan.preview ? BC_METHOD_NEWTON : q.method;
  plan.newton_tolerance = q.newton_tolerance;
  return plan;
}

std::string describe_settings(const QualitySettings& q)
{
  char tol[32];
  std::snprintf(tol, sizeof tol, "%g", q.newton_tolerance);
  std::string s = std::string(method_name(q.method)) + ", scale " + scale_text(q.scale) + ", newton tolerance " + tol;
  if (q.k_largest) s += *q.k_largest ? ", k " + std::to_string(*q.k_largest) : ", k exact";
  s += q.progressive ? ", progressive on" : ", progressive off";
  return s;
}

Scene planned_scene(const Scene& base, const Camera& camera, const QualitySettings& q, const FramePlan& plan)
{
  Scene s = base;
  s.camera = camera;
  s.camera.width = plan.width;
  s.camera.height = plan.height;
  s.render.method = plan.method;
  s.render.newton_tolerance = plan.newton_tolerance;
  if (q.k_largest) s.render.k_largest = *q.k_largest;
  return s;
}

ViewController::ViewController(const Camera& camera, const QualitySettings& quality)
    : camera_(camera), quality_(quality)
{
}

void ViewController::set_viewport(int width, int height)
{
  width = std::max(1, width);
  height = std::max(1, height);
  if (width != viewport_width_ || height != viewport_height_) dirty_ = true;
  viewport_width_ = width;
  viewport_height_ = height;
}

void ViewController::enable_k_largest(int value, int max_value)
{
  k_max_ = std::max(0, max_value);
  quality_.k_largest = std::clamp(value, 0, k_max_);
}

void ViewController::mouse_button(MouseButton button, bool pressed, double x, double y)
{
  if (pressed) {
    drag_ = button == MouseButton::Left ? Drag::Orbit : Drag::Pan;
    last_x_ = x;
    last_y_ = y;
  } else {
    cursor_moved(x, y);
    drag_ = Drag::None;
    dirty_ = true;  // the drag ended: refine
  }
}

void ViewController::cursor_moved(double x, double y)
{
  double dx = x - last_x_, dy = y - last_y_;
  last_x_ = x;
  last_y_ = y;
  if (drag_ == Drag::None || (dx == 0 && dy == 0)) return;
  if (drag_ == Drag::Orbit) camera_.orbit(dx, dy);
  else camera_.pan(dx, dy, viewport_height_);
  camera_changed_ = true;
}

void ViewController::scroll(double steps)
{
  if (steps == 0) return;
  camera_.zoom(steps);
  camera_changed_ = true;
}

bool ViewController::key(const KeyPress& k)
{
  const std::string& n = k.name;
  QualitySettings before = quality_;
  if (n == "M") {
    quality_.method = (quality_.method + (k.shift ? 2 : 1)) % 3;  // newton, newton+interval, interval
  } else if (n == "minus") {
    quality_.scale = std::max(kMinScale, quality_.scale / 2);
  } else if (n == "equal") {
    quality_.scale = std::min(1.0, quality_.scale * 2);
  } else if (n == "T") {
    double t = k.shift ? quality_.newton_tolerance / 10 : quality_.newton_tolerance * 10;
    quality_.newton_tolerance = std::clamp(t, kMinNewtonTolerance, kMaxNewtonTolerance);
  } else if (n == "K") {
    if (!quality_.k_largest) {
      settings_change_ = "k: no render.k_largest in this view";
      return true;
    }
    // Doubling steps: 0 (exact), 1, 2, 4, ... k_max; shift halves, from 1 back to exact.
    int kv = *quality_.k_largest;
    kv = k.shift ? kv / 2 : std::max(1, kv * 2);
    quality_.k_largest = std::clamp(kv, 0, k_max_);
  } else if (n == "F") {
    quality_.progressive = !quality_.progressive;
  } else if (n == "H") {
    overlay_visible_ = !overlay_visible_;
    dirty_ = true;
    return true;
  } else if (n == "R") {
    requests_.reload = true;
    return true;
  } else if (n == "S") {
    requests_.save = true;
    return true;
  } else if (n == "Q" || n == "escape") {
    requests_.quit = true;
    return true;
  } else if (n == "P") {
    requests_.sim_pause = true;
    return true;
  } else if (n == "N") {
    requests_.sim_step = true;
    return true;
  } else if (n == "backspace" || n == "home") {
    requests_.sim_reset = true;
    return true;
  } else {
    return false;
  }
  bool changed = before.method != quality_.method || before.scale != quality_.scale ||
                 before.newton_tolerance != quality_.newton_tolerance || before.k_largest != quality_.k_largest ||
                 before.progressive != quality_.progressive;
  if (changed) {
    dirty_ = true;
    settings_change_ = "settings: " + describe_settings(quality_);
  } else {
    settings_change_ = "settings unchanged (at the limit): " + describe_settings(quality_);
  }
  return true;
}

ViewRequests ViewController::take_requests()
{
  ViewRequests r = requests_;
  requests_ = {};
  return r;
}

std::string ViewController::take_settings_change()
{
  std::string s;
  s.swap(settings_change_);
  return s;
}

}  // namespace bc
