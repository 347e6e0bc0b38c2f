// The device against the host reference on random scenes, every kernel, both modes:
// against the same math in float over the same tile lists (near bit-exact), and against
// the double-precision reference over every node (which also checks the binning).
#include <random>

#include "test_support.h"

namespace bc::test {
namespace {

Scene random_scene(int kernel, int mode, unsigned seed)
{
  Scene s = basic_scene(kernel, mode, 0.5, 96, 9.0, 40);
  s.camera.position = {1.5, 2.0, 8.5};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-2.2, 2.2), rad(0.5, 1.1), str(0.7, 1.5), u(0, 1);
  for (int n = 0; n < 40; ++n) {
    double strength = str(rng);
    if (mode == BC_MODE_SUM && u(rng) < 0.15) strength = -0.6;  // subtractive nodes
    s.nodes.push_back({{pos(rng), pos(rng), pos(rng)}, rad(rng), strength});
  }
  return s;
}

struct Agreement {
  int mismatched = 0, both_hit = 0, far_depth = 0;
  double worst_depth = 0;
};

Agreement compare(const RenderedImage& a, const RenderedImage& b, double depth_tol)
{
  Agreement r;
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    bool ha = is_hit(a.pixels[k]), hb = is_hit(b.pixels[k]);
    if (ha != hb) {
      ++r.mismatched;
      continue;
    }
    if (!ha) continue;
    ++r.both_hit;
    double d = std::fabs(a.pixels[k].normal_depth.w - b.pixels[k].normal_depth.w);
    r.worst_depth = std::max(r.worst_depth, d);
    r.far_depth += d > depth_tol;
  }
  return r;
}

class RandomScenes : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(RandomScenes, DeviceMatchesHostReference)
{
  auto [kernel, mode] = GetParam();
  Scene scene = random_scene(kernel, mode, 1234u + 17u * kernel + 5u * mode);
  FrameSetup frame = prepare_frame(scene);
  DeviceRenderer renderer(runtime());
  RenderedImage dev = renderer.render(frame);
  ReferenceImage host32 = render_reference(frame, Precision::Float, false);
  ReferenceImage host64 = render_reference(frame, Precision::Double, true);
  const size_t pixels = dev.pixels.size();
  ASSERT_GT(dev.stats.hits, pixels / 10) << "the scene must cover the screen";
  ASSERT_LT(dev.stats.hits, pixels - pixels / 10);
  EXPECT_EQ(dev.stats.unresolved, 0u);

  // Same arithmetic, same lists: only contraction and ordering differ.
  Agreement same = compare(dev, host32.image, 1e-4);
  EXPECT_LE(same.mismatched, 2) << "device vs float host";
  EXPECT_LE(same.far_depth, 2) << "worst depth difference " << same.worst_depth;

  // Double precision over every node: differences only at grazing silhouettes.
  Agreement exact = compare(dev, host64.image, 1e-3);
  EXPECT_LE(exact.mismatched, int(pixels / 500)) << "device vs double host (brute force)";
  EXPECT_LE(exact.far_depth, int(pixels / 500)) << "worst depth difference " << exact.worst_depth;
}

INSTANTIATE_TEST_SUITE_P(AllKernels, RandomScenes, all_kernels_and_modes(), kernel_mode_test_name);

// Every node lands in each tile its projected support touches: compared with the exact
// per-pixel test (does the pixel's ray meet the support sphere?), binning never misses one.
TEST(TileBinning, NeverDropsANodeARayMeets)
{
  Scene scene = random_scene(BC_KERNEL_POLY6, BC_MODE_SUM, 99u);
  scene.render.tile_size = 8;
  FrameSetup frame = prepare_frame(scene);
  TileListCheck check = check_tile_lists(scene, frame, frame.bins);
  EXPECT_GT(check.checked, 1000u);
  EXPECT_EQ(check.missing, 0u);
}

}  // namespace
}  // namespace bc::test
