#pragma once
// Shared helpers for the tests: scenes built in code, the PoCL device, comparisons.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "cl/cl_runtime.h"
#include "render/frame_setup.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace bc::test {

// One runtime per test process, on the device named by $BLOBCAST_DEVICE (ctest sets PoCL).
// A missing platform fails the test: it is never skipped.
inline ClRuntime& runtime()
{
  static std::unique_ptr<ClRuntime> rt = std::make_unique<ClRuntime>();
  return *rt;
}

inline RenderedImage render_device(const Scene& s)
{
  DeviceRenderer r(runtime());
  return r.render(prepare_frame(s));
}

// A camera on +z looking at the origin, with a small odd-sized image (a centre pixel).
inline Scene basic_scene(int kernel, int mode, double threshold, int size = 65, double distance = 4,
                         double fov = 40)
{
  Scene s;
  s.source = "test-scene";
  s.camera.position = {0, 0, distance};
  s.camera.look_at = {0, 0, 0};
  s.camera.up = {0, 1, 0};
  s.camera.fov_y = fov;
  s.camera.width = s.camera.height = size;
  s.field.kernel = kernel;
  s.field.mode = mode;
  s.field.threshold = threshold;
  s.lights = {{glm::normalize(glm::dvec3(0.3, 0.5, 1)), {1, 1, 1}}};
  s.lights_follow_camera = false;
  return s;
}

#ifdef BLOBCAST_TEST_OUTPUT_DIR
// A fresh, empty folder under the test output folder.
inline std::filesystem::path fresh_output_dir(const std::string& name)
{
  std::filesystem::path d = std::filesystem::path(BLOBCAST_TEST_OUTPUT_DIR) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
#endif

inline bool is_hit(const PixelResult& p) { return p.status == BC_STATUS_NEWTON || p.status == BC_STATUS_INTERVAL; }

// Ray direction of pixel (i, j) in double, from the scene's camera (the formula).
inline glm::dvec3 pixel_ray(const Scene& s, int i, int j)
{
  const Camera& c = s.camera;
  glm::dvec3 f = glm::normalize(c.look_at - c.position), r = glm::normalize(glm::cross(f, c.up)), u = glm::cross(r, f);
  double h = std::tan(c.fov_y * M_PI / 360), W = c.width, H = c.height;
  return glm::normalize(f + (2 * (i + 0.5) / W - 1) * h * (W / H) * r + (1 - 2 * (j + 0.5) / H) * h * u);
}

inline const char* kernel_label(int k) { return kernel_name(k); }

// Every kernel family in both field modes, for INSTANTIATE_TEST_SUITE_P, named "blob_sum" etc.
inline auto all_kernels_and_modes()
{
  return ::testing::Combine(::testing::Range(0, 5), ::testing::Values(BC_MODE_SUM, BC_MODE_RATIO));
}
inline std::string kernel_mode_test_name(const ::testing::TestParamInfo<std::tuple<int, int>>& info)
{
  return std::string(kernel_name(std::get<0>(info.param))) + "_" + mode_name(std::get<1>(info.param));
}

}  // namespace bc::test
