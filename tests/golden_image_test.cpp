// A small golden image: the default scene at 48x48, made by the independent judge
// (regenerate: build/bin/blobcast render data/default.json --width 48 --height 48
// --reference -o tests/golden/default_48.exr). The device must match it within the stated
// tolerances; on failure the actual image and the difference are written to test-output/.
#include <filesystem>

#include "io/image_output.h"
#include "test_support.h"

namespace bc::test {
namespace {

TEST(GoldenImage, DefaultSceneMatchesWithinTolerance)
{
  const std::string golden_path = std::string(BLOBCAST_SOURCE_DIR) + "/tests/golden/default_48.exr";
  RenderedImage golden = read_exr(golden_path);
  Scene scene = load_scene(std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json");
  scene.camera.width = scene.camera.height = 48;
  RenderedImage actual = render_device(scene);
  ASSERT_EQ(golden.width, 48);
  ASSERT_EQ(golden.pixels.size(), actual.pixels.size());

  // Tolerances: coverage may differ only on grazing silhouette pixels (at most 2);
  // colour by 2e-3 and depth by 1e-4 scene units elsewhere.
  int coverage = 0, colour = 0, depth = 0;
  RenderedImage diff = actual;
  for (size_t k = 0; k < golden.pixels.size(); ++k) {
    const PixelResult &g = golden.pixels[k], &a = actual.pixels[k];
    PixelResult& d = diff.pixels[k];
    d.rgba = {std::fabs(g.rgba.x - a.rgba.x), std::fabs(g.rgba.y - a.rgba.y), std::fabs(g.rgba.z - a.rgba.z), 1};
    if ((g.rgba.w > 0.5f) != is_hit(a)) {
      ++coverage;
      continue;
    }
    if (std::max({d.rgba.x, d.rgba.y, d.rgba.z}) > 2e-3f) ++colour;
    if (is_hit(a) && std::fabs(g.normal_depth.w - a.normal_depth.w) > 1e-4f) ++depth;
  }
  EXPECT_LE(coverage, 2);
  EXPECT_EQ(colour, 0);
  EXPECT_EQ(depth, 0);
  if (HasFailure()) {
    write_image(std::string(BLOBCAST_TEST_OUTPUT_DIR) + "/golden_actual.exr", actual);
    write_image(std::string(BLOBCAST_TEST_OUTPUT_DIR) + "/golden_difference.exr", diff);
  }
}

}  // namespace
}  // namespace bc::test
