#pragma once
// Shared helpers for the tests: scenes built in code, the PoCL device, comparisons.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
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

// A file's bytes ("" when it cannot be read).
inline std::string file_bytes(const std::filesystem::path& p)
{
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool is_hit(const PixelResult& p) { return p.status == BC_STATUS_NEWTON || p.status == BC_STATUS_INTERVAL; }

// Pixels whose PixelResult differs in any byte (images of the same size).
inline size_t differing_pixels(const RenderedImage& a, const RenderedImage& b)
{
  size_t differ = 0;
  for (size_t k = 0; k < a.pixels.size() && k < b.pixels.size(); ++k)
    differ += std::memcmp(&a.pixels[k], &b.pixels[k], sizeof(PixelResult)) != 0;
  return differ;
}

// Ray direction of pixel (i, j) in double, from the scene's camera (the formula).
inline glm::dvec3 pixel_ray(const Scene& s, int i, int j)
{
  const Camera& c = s.camera;
  glm::dvec3 f = glm::normalize(c.look_at - c.position), r = glm::normalize(glm::cross(f, c.up)), u = glm::cross(r, f);
  double h = std::tan(c.fov_y * M_PI / 360), W = c.width, H = c.height;
  return glm::normalize(f + (2 * (i + 0.5) / W - 1) * h * (W / H) * r + (1 - 2 * (j + 0.5) / H) * h * u);
}

// Compares tile lists with the exact per-pixel test in double (does the pixel's ray meet the
// node's support sphere?): how many (pixel, node) pairs met, and how many of those the
// pixel's tile list lacks.
struct TileListCheck {
  size_t checked = 0, missing = 0;
};
inline TileListCheck check_tile_lists(const Scene& scene, const FrameSetup& frame, const TileBins& bins)
{
  const RenderParams& p = frame.params;
  TileListCheck out;
  for (int j = 0; j < p.height; ++j)
    for (int i = 0; i < p.width; ++i) {
      glm::dvec3 d = pixel_ray(scene, i, j);
      size_t tile = size_t(j / p.tile_size) * p.tiles_x + i / p.tile_size;
      std::vector<bool> listed(frame.nodes64.size(), false);
      for (uint32_t k = bins.offset[tile]; k < bins.offset[tile + 1]; ++k) listed[bins.node_index[k]] = true;
      for (uint32_t n = 0; n < frame.nodes64.size(); ++n) {
        const auto& node = frame.nodes64[n];
        glm::dvec3 c(node.centre_radius.x, node.centre_radius.y, node.centre_radius.z);
        double b = glm::dot(c, d);
        if (glm::length(c - b * d) >= node.centre_radius.w || b + node.centre_radius.w < 0) continue;
        ++out.checked;
        out.missing += !listed[n];
      }
    }
  return out;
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
