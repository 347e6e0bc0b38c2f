// The viewer's input without a window: camera orbit / pan / zoom math, the quality dial and
// frame plans, the event-script parser and the overlay font's layout.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/shared_types_host.h"
#include "view/camera_control.h"
#include "view/event_script.h"
#include "io/bitmap_font.h"
#include "view/view_controller.h"

namespace bc {
namespace {

Camera test_camera()
{
  Camera c;
  c.position = {0, 1, 6};
  c.look_at = {0, 1, 0};
  c.up = {0, 1, 0};
  c.fov_y = 40;
  return c;
}

glm::dvec3 right_of(const Camera& c) { return glm::normalize(glm::cross(c.look_at - c.position, c.up)); }

TEST(CameraControl, OrbitRightMovesTheCameraToItsLeftAndKeepsTheDistance)
{
  Camera start = test_camera();
  CameraControl cc(start);
  cc.orbit(50, 0);
  glm::dvec3 moved = cc.camera().position - start.position;
  EXPECT_LT(glm::dot(moved, right_of(start)), -1.0);  // 20 degrees on a radius of 6: ~2 to the left
  EXPECT_NEAR(cc.distance(), 6.0, 1e-12);
  EXPECT_NEAR(cc.camera().position.y, 1.0, 1e-12);  // a horizontal drag keeps the elevation
  // The angle turned is 50 px x kOrbitDegreesPerPixel.
  glm::dvec3 a = glm::normalize(start.position - start.look_at), b = glm::normalize(cc.camera().position - start.look_at);
  EXPECT_NEAR(std::acos(glm::dot(a, b)) * 180 / M_PI, 50 * kOrbitDegreesPerPixel, 1e-9);
  EXPECT_EQ(cc.camera().look_at, start.look_at);
}

TEST(CameraControl, OrbitDownRaisesTheCameraAndStopsShortOfThePole)
{
  CameraControl cc(test_camera());
  cc.orbit(0, 10);
  EXPECT_GT(cc.camera().position.y, 1.0);
  cc.orbit(0, 100000);  // far past the pole
  glm::dvec3 dir = glm::normalize(cc.camera().position - cc.camera().look_at);
  EXPECT_NEAR(std::asin(dir.y) * 180 / M_PI, kMaxElevationDegrees, 1e-9);
  EXPECT_NEAR(cc.distance(), 6.0, 1e-9);
  cc.orbit(0, -200000);
  dir = glm::normalize(cc.camera().position - cc.camera().look_at);
  EXPECT_NEAR(std::asin(dir.y) * 180 / M_PI, -kMaxElevationDegrees, 1e-9);
}

TEST(CameraControl, PanMovesPositionAndLookAtTogetherAcrossTheView)
{
  Camera start = test_camera();
  CameraControl cc(start);
  int height = 400;
  cc.pan(100, 0, height);
  glm::dvec3 shift = cc.camera().look_at - start.look_at;
  EXPECT_EQ(cc.camera().position - start.position, shift);
  // One pixel spans 2 d tan(fov/2) / height at the look-at depth; the scene follows the cursor.
  double per_pixel = 2 * 6 * std::tan(20 * M_PI / 180) / height;
  EXPECT_NEAR(glm::dot(shift, right_of(start)), -100 * per_pixel, 1e-12);
  EXPECT_NEAR(glm::dot(shift, glm::normalize(start.look_at - start.position)), 0.0, 1e-12);
  cc.pan(0, 50, height);  // dragging down moves the camera up
  EXPECT_NEAR(cc.camera().look_at.y - start.look_at.y, 50 * per_pixel, 1e-12);
}

TEST(CameraControl, ZoomStepsScaleTheDistanceAndStopAtTheMinimum)
{
  CameraControl cc(test_camera());
  cc.zoom(2);
  EXPECT_NEAR(cc.distance(), 6.0 * std::pow(1 - kZoomPerStep, 2), 1e-12);
  cc.zoom(-2);
  EXPECT_NEAR(cc.distance(), 6.0, 1e-12);
  cc.zoom(1e6);
  EXPECT_NEAR(cc.distance(), 6.0 * kMinZoomDistance, 1e-15);
  EXPECT_GT(cc.distance(), 0);
}

TEST(CameraControl, RefusesACameraOnItsLookAtPoint)
{
  Camera c = test_camera();
  c.position = c.look_at;
  EXPECT_THROW(CameraControl{c}, Error);
}

TEST(ViewController, KeysTurnTheDialAndReportTheChange)
{
  ViewController vc(test_camera(), QualitySettings{});
  EXPECT_EQ(vc.quality().method, BC_METHOD_NEWTON_INTERVAL);
  EXPECT_TRUE(vc.key({"M", false}));
  EXPECT_EQ(vc.quality().method, BC_METHOD_INTERVAL);
  EXPECT_NE(vc.take_settings_change().find("interval, scale 1"), std::string::npos);
  vc.key({"M", false});
  EXPECT_EQ(vc.quality().method, BC_METHOD_NEWTON);
  vc.key({"M", true});
  EXPECT_EQ(vc.quality().method, BC_METHOD_INTERVAL);
  vc.key({"minus", false});
  vc.key({"minus", false});
  EXPECT_DOUBLE_EQ(vc.quality().scale, 0.25);
  EXPECT_NE(vc.take_settings_change().find("scale 1/4"), std::string::npos);
  for (int i = 0; i < 10; ++i) vc.key({"minus", false});
  EXPECT_DOUBLE_EQ(vc.quality().scale, kMinScale);
  vc.key({"equal", false});
  EXPECT_DOUBLE_EQ(vc.quality().scale, 2 * kMinScale);
  vc.key({"T", false});
  EXPECT_NEAR(vc.quality().newton_tolerance, 1e-3, 1e-15);
  vc.key({"T", true});
  vc.key({"T", true});
  EXPECT_NEAR(vc.quality().newton_tolerance, 1e-5, 1e-18);
  EXPECT_FALSE(vc.key({"F1", false}));
}

TEST(ViewController, KLargestDoublesAndHalvesWithinItsRange)
{
  ViewController vc(test_camera(), QualitySettings{});
  vc.key({"K", false});
  EXPECT_FALSE(vc.quality().k_largest.has_value());  // not on the dial yet
  vc.enable_k_largest(0, 8);
  vc.key({"K", false});
  EXPECT_EQ(*vc.quality().k_largest, 1);
  for (int i = 0; i < 5; ++i) vc.key({"K", false});
  EXPECT_EQ(*vc.quality().k_largest, 8);
  vc.key({"K", true});
  EXPECT_EQ(*vc.quality().k_largest, 4);
  Scene s;
  s.nodes.push_back({{0, 0, 0}, 1, 1});
  FramePlan plan = plan_frame(vc.quality(), false, 64, 48);
  EXPECT_EQ(planned_scene(s, test_camera(), vc.quality(), plan).render.k_largest, 4);
}

TEST(ViewController, DragsOrbitOrPanAndMakeTheNextFrameAPreview)
{
  ViewController vc(test_camera(), QualitySettings{});
  vc.set_viewport(200, 100);
  vc.frame_rendered();
  EXPECT_FALSE(vc.moving());
  vc.mouse_button(MouseButton::Left, true, 10, 10);
  EXPECT_TRUE(vc.moving());  // a held button counts as moving
  vc.cursor_moved(40, 10);
  vc.mouse_button(MouseButton::Left, false, 40, 10);
  EXPECT_TRUE(vc.moving());  // moved since the last frame
  FramePlan preview = plan_frame(vc.quality(), vc.moving(), 200, 100);
  EXPECT_TRUE(preview.preview);
  EXPECT_EQ(preview.method, BC_METHOD_NEWTON);
  EXPECT_EQ(preview.width, 100);
  EXPECT_EQ(preview.height, 50);
  vc.frame_rendered();
  EXPECT_FALSE(vc.moving());
  FramePlan final_plan = plan_frame(vc.quality(), vc.moving(), 200, 100);
  EXPECT_FALSE(final_plan.preview);
  EXPECT_EQ(final_plan.method, BC_METHOD_NEWTON_INTERVAL);
  EXPECT_EQ(final_plan.width, 200);

  Camera before = vc.camera().camera();
  vc.mouse_button(MouseButton::Right, true, 0, 0);
  vc.cursor_moved(10, 0);
  vc.mouse_button(MouseButton::Right, false, 10, 0);
  EXPECT_NE(vc.camera().camera().look_at, before.look_at);  // right drag pans
  // Progressive off: moving frames render at the dial's settings.
  vc.key({"F", false});
  EXPECT_FALSE(plan_frame(vc.quality(), true, 200, 100).preview);
}

TEST(EventScript, ParsesEveryKindInOrder)
{
  auto ev = parse_event_script(
      "frame 3 drag left 100 100 160 100\n# a comment\nframe 5 key M; frame 5 key shift+t\n"
      "frame 6 scroll -2\nframe 7 key minus\nframe 8 wait /tmp/x # trailing\nframe 9 drag middle 1 2 3 4",
      "test");
  ASSERT_EQ(ev.size(), 7u);
  EXPECT_EQ(ev[0].kind, ScriptedEvent::Kind::Drag);
  EXPECT_EQ(ev[0].frame, 3);
  EXPECT_EQ(ev[0].button, MouseButton::Left);
  EXPECT_EQ(ev[0].x1, 160);
  EXPECT_EQ(ev[1].key.name, "M");
  EXPECT_FALSE(ev[1].key.shift);
  EXPECT_EQ(ev[2].key.name, "T");
  EXPECT_TRUE(ev[2].key.shift);
  EXPECT_EQ(ev[3].kind, ScriptedEvent::Kind::Scroll);
  EXPECT_EQ(ev[3].steps, -2);
  EXPECT_EQ(ev[4].key.name, "minus");
  EXPECT_EQ(ev[5].kind, ScriptedEvent::Kind::Wait);
  EXPECT_EQ(ev[5].path, "/tmp/x");
  EXPECT_EQ(ev[6].button, MouseButton::Middle);
}

TEST(EventScript, ErrorsNameTheEventAndTheWord)
{
  auto message = [](const std::string& text) {
    try {
      parse_event_script(text, "--events");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("frame 1 key M\nframe x key M").find("event 2"), std::string::npos);
  EXPECT_NE(message("frame 1 key F13").find("unknown key 'F13'"), std::string::npos);
  EXPECT_NE(message("frame 1 drag left 1 2 3").find("missing a number"), std::string::npos);
  EXPECT_NE(message("frame 1 drag thumb 1 2 3 4").find("unknown mouse button 'thumb'"), std::string::npos);
  EXPECT_NE(message("frame 1 jump").find("unknown event 'jump'"), std::string::npos);
  EXPECT_NE(message("frame 1 scroll 2 3").find("unexpected '3'"), std::string::npos);
  EXPECT_NE(message("frame -1 key M").find("not a frame number"), std::string::npos);
  EXPECT_NE(message("key M").find("expected 'frame N"), std::string::npos);
}

TEST(EventScript, ScriptedDragGoesThroughTheControllerHandlers)
{
  ViewController direct(test_camera(), QualitySettings{}), scripted(test_camera(), QualitySettings{});
  direct.mouse_button(MouseButton::Left, true, 100, 100);
  direct.cursor_moved(160, 100);
  direct.mouse_button(MouseButton::Left, false, 160, 100);
  for (const ScriptedEvent& e : parse_event_script("frame 0 drag left 100 100 160 100", "test")) apply_event(e, scripted);
  EXPECT_EQ(direct.camera().camera().position, scripted.camera().camera().position);
  EXPECT_NE(scripted.camera().camera().position, test_camera().position);
}

TEST(OverlayFont, LaysOutLitPixelsAsMergedRuns)
{
  // 'T': the top row is one run of 5, then a single column.
  std::vector<PixelRect> t = layout_text("T", 10, 20, 2);
  ASSERT_EQ(t.size(), 7u);
  EXPECT_EQ(t[0].x, 10);
  EXPECT_EQ(t[0].y, 20);
  EXPECT_EQ(t[0].width, 10);
  EXPECT_EQ(t[0].height, 2);
  EXPECT_EQ(t[1].x, 10 + 2 * 2);
  EXPECT_TRUE(layout_text(" ", 0, 0, 1).empty());
  EXPECT_EQ(glyph_rows('a'), glyph_rows('A'));
  EXPECT_EQ(glyph_rows('~'), glyph_rows('?'));
  EXPECT_EQ(text_width("ab\nabcd", 1), 4 * kGlyphAdvance);
  // A second line starts kLineAdvance lower.
  std::vector<PixelRect> two = layout_text("-\n-", 0, 0, 1);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[1].y - two[0].y, kLineAdvance);
}

}  // namespace
}  // namespace bc
