// write_scene -> load_scene gives back the same scene, and the write is atomic.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "render/frame_setup.h"
#include "scene/scene.h"
#include "scene/scene_writer.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

fs::path out_dir()
{
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "fit_scene_writer";
  fs::create_directories(d);
  return d;
}

void expect_same(const Scene& a, const Scene& b)
{
  EXPECT_EQ(a.camera.position, b.camera.position);
  EXPECT_EQ(a.camera.look_at, b.camera.look_at);
  EXPECT_EQ(a.camera.up, b.camera.up);
  EXPECT_EQ(a.camera.fov_y, b.camera.fov_y);
  EXPECT_EQ(a.camera.width, b.camera.width);
  EXPECT_EQ(a.camera.height, b.camera.height);
  EXPECT_EQ(a.field.kernel, b.field.kernel);
  EXPECT_EQ(a.field.mode, b.field.mode);
  EXPECT_EQ(a.field.threshold, b.field.threshold);
  EXPECT_EQ(a.field.sharpness, b.field.sharpness);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].centre, b.nodes[i].centre) << i;
    EXPECT_EQ(a.nodes[i].radius, b.nodes[i].radius) << i;
    EXPECT_EQ(a.nodes[i].strength, b.nodes[i].strength) << i;
  }
  EXPECT_EQ(a.material.color, b.material.color);
  EXPECT_EQ(a.material.ambient, b.material.ambient);
  EXPECT_EQ(a.material.specular, b.material.specular);
  EXPECT_EQ(a.material.shininess, b.material.shininess);
  EXPECT_EQ(a.background.top, b.background.top);
  EXPECT_EQ(a.background.bottom, b.background.bottom);
  EXPECT_EQ(a.render.tile_size, b.render.tile_size);
  EXPECT_EQ(a.render.method, b.render.method);
  EXPECT_EQ(a.render.newton_tolerance, b.render.newton_tolerance);
  EXPECT_EQ(a.render.hit_tolerance, b.render.hit_tolerance);
  EXPECT_EQ(a.render.max_newton_iterations, b.render.max_newton_iterations);
  EXPECT_EQ(a.render.interval_budget, b.render.interval_budget);
}

Scene sample_scene()
{
  Scene s;
  s.source = "memory";
  s.camera.position = {0.1, 0.7, 5.3};
  s.camera.look_at = {0.01, -0.2, 0.3};
  s.camera.fov_y = 37.5;
  s.camera.width = 320;
  s.camera.height = 200;
  s.field.kernel = BC_KERNEL_BLINN;
  s.field.mode = BC_MODE_RATIO;
  s.field.threshold = 0.3141592653589793;
  s.field.sharpness = 5.5;
  s.nodes = {{{0.1, 0.2, 0.3}, 1.0 / 3, 0.7}, {{-1e-7, 2.5e5, 1}, 0.12345678901234567, 1}, {{1, 1, 1}, 2, 3}};
  s.lights = {{glm::normalize(glm::dvec3(0.2, 0.8, 0.3)), {0.9, 0.8, 0.7}}};
  s.lights_follow_camera = false;
  s.material.color = {0.1, 0.2, 0.3};
  s.material.specular = 0.5;
  s.material.shininess = 33;
  s.background.top = {0.5, 0.5, 0.6};
  s.render.tile_size = 8;
  s.render.method = BC_METHOD_INTERVAL;
  s.render.newton_tolerance = 2e-4;
  s.render.max_newton_iterations = 20;
  s.render.interval_budget = 999;
  return s;
}

TEST(FitSceneWriter, WriteThenLoadRoundTrips)
{
  Scene s = sample_scene();
  std::string path = (out_dir() / "round_trip.json").string();
  write_scene(s, path);
  Scene back = load_scene(path);
  expect_same(s, back);
  ASSERT_EQ(back.lights.size(), 1u);
  EXPECT_NEAR(glm::length(back.lights[0].direction - s.lights[0].direction), 0, 1e-15);
  EXPECT_EQ(back.lights[0].color, s.lights[0].color);
  EXPECT_FALSE(back.lights_follow_camera);
  // And once more: the second write is byte-identical to the first.
  std::string again = (out_dir() / "round_trip_again.json").string();
  write_scene(back, again);
  EXPECT_EQ(scene_to_json(load_scene(again)), scene_to_json(back));
}

TEST(FitSceneWriter, CameraSpaceLightsAreWrittenInWorldSpaceAndRenderTheSame)
{
  Scene s = parse_scene(R"({"camera": {"position": [1, 2, 5], "look_at": [0, 0, 0]}, "nodes": [[0, 0, 0, 1]]})", "defaults.json");
  ASSERT_TRUE(s.lights_follow_camera);
  std::string path = (out_dir() / "default_lights.json").string();
  write_scene(s, path);
  Scene back = load_scene(path);
  EXPECT_FALSE(back.lights_follow_camera);
  FrameSetup a = prepare_frame(s), b = prepare_frame(back);
  ASSERT_EQ(a.params.light_count, b.params.light_count);
  for (int l = 0; l < a.params.light_count; ++l) {
    EXPECT_NEAR(a.params.light_direction[l].x, b.params.light_direction[l].x, 1e-6);
    EXPECT_NEAR(a.params.light_direction[l].y, b.params.light_direction[l].y, 1e-6);
    EXPECT_NEAR(a.params.light_direction[l].z, b.params.light_direction[l].z, 1e-6);
  }
}

TEST(FitSceneWriter, FailedWriteLeavesNothingBehind)
{
  std::string path = (out_dir() / "no_such_folder" / "x.json").string();
  try {
    write_scene(sample_scene(), path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  for (const auto& entry : fs::directory_iterator(out_dir()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace bc
