// The host binning's pixel masks (TileBins::pixel_mask, BC_FEATURE_PIXEL_MASKS): for every
// list entry, every pixel of its tile whose ray the device's float test (ray_node_along on
// camera_ray, the kernel's own code compiled for the host) finds meeting the node's support
// has its bit set, on random scenes near, far and around the camera, tiny and huge radii,
// wide and narrow views, odd image sizes and tiles of 4 and 8; the masks leave most missing
// pixels out (else they would save nothing); one and two binning threads give the same; and the
// device's image is the same, byte for byte, with and without them.
#include <random>

#include "test_support.h"

namespace bc::test {
namespace {

struct MaskCheck {
  size_t met = 0, met_but_cleared = 0;  // pairs whose ray meets the support; of those, bit not set
  size_t missed = 0, missed_cleared = 0; // pairs whose ray misses it; of those, bit cleared
  size_t entries = 0;
};

MaskCheck check_masks(const FrameSetup& frame)
{
  const RenderParams& p = frame.params;
  const TileBins& bins = frame.bins;
  const int ts = p.tile_size;
  MaskCheck out;
  EXPECT_EQ(bins.pixel_mask.size(), bins.node_index.size());
  if (bins.pixel_mask.size() != bins.node_index.size()) return out;
  for (int ty = 0; ty < p.tiles_y; ++ty)
    for (int tx = 0; tx < p.tiles_x; ++tx) {
      size_t t = static_cast<size_t>(ty) * p.tiles_x + tx;
      for (uint32_t e = bins.offset[t]; e < bins.offset[t + 1]; ++e) {
        ++out.entries;
        const Node& n = frame.nodes[bins.node_index[e]];
        glm::vec3 c(n.centre_radius.x, n.centre_radius.y, n.centre_radius.z);
        for (int y = 0; y < ts; ++y)
          for (int x = 0; x < ts; ++x) {
            int i = tx * ts + x, j = ty * ts + y;
            if (i >= p.width || j >= p.height) continue;
            cpu32::RayNode r;
            float h;
            glm::vec3 dir = cpu32::camera_ray(&p, i, j);
            bool meets =
                cpu32::ray_node_along(c, n.centre_radius.w, n.strength_hull.w, n.strength_hull.x, dir, 0, &r, &h);
            bool bit = (bins.pixel_mask[e] >> (y * ts + x)) & 1;
            if (meets) {
              ++out.met;
              out.met_but_cleared += !bit;
            } else {
              ++out.missed;
              out.missed_cleared += !bit;
            }
          }
      }
    }
  return out;
}

Scene random_scene(unsigned seed, int nodes, int width, int height, int tile, double fov, glm::dvec3 camera,
                   double spread, double rmin, double rmax)
{
  Scene s = basic_scene(BC_KERNEL_POLY6, BC_MODE_SUM, 0.5, width, 9.0, fov);
  s.camera.height = height;
  s.camera.position = camera;
  s.camera.look_at = {0, 0, 0};
  s.render.tile_size = tile;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-spread, spread), u(0, 1);
  for (int n = 0; n < nodes; ++n)
    s.nodes.push_back({{pos(rng), pos(rng), pos(rng)}, rmin * std::pow(rmax / rmin, u(rng)), 1.0});
  return s;
}

struct MaskCase {
  const char* name;
  unsigned seed;
  int nodes, width, height, tile;
  double fov;
  glm::dvec3 camera;
  double spread, rmin, rmax;
  double least_cleared;  // the fraction of missing pairs the masks must leave out
};

void PrintTo(const MaskCase& c, std::ostream* os) { *os << c.name; }

class PixelMasks : public ::testing::TestWithParam<MaskCase> {};

TEST_P(PixelMasks, CoverEveryPixelWhoseRayMeetsTheSupport)
{
  const MaskCase c = GetParam();
  Scene scene = random_scene(c.seed, c.nodes, c.width, c.height, c.tile, c.fov, c.camera, c.spread, c.rmin, c.rmax);
  FrameSetup frame = prepare_frame(scene, Binning::Host);
  ASSERT_FALSE(frame.bins.pixel_mask.empty()) << "tiles of " << c.tile << " get masks";
  EXPECT_EQ(variant_defines(frame).count("BC_FEATURE_PIXEL_MASKS"), 1u);
  MaskCheck m = check_masks(frame);
  ASSERT_GT(m.met, 1000u) << "the scene must put nodes on the screen";
  EXPECT_EQ(m.met_but_cleared, 0u) << "of " << m.met << " (pixel, node) pairs whose ray meets the support";
  EXPECT_GE(static_cast<double>(m.missed_cleared), c.least_cleared * static_cast<double>(m.missed))
      << m.missed_cleared << " of " << m.missed << " missing pairs left out, over " << m.entries << " entries";
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, PixelMasks,
    ::testing::Values(
        // name, seed, nodes, width, height, tile, fov, camera, spread, radii, least cleared
        MaskCase{"Overlapping", 1, 300, 96, 80, 8, 45, {1.5, 2.0, 8.5}, 3, 0.2, 1.5, 0.5},
        MaskCase{"OddSizeTile4", 2, 300, 61, 47, 4, 45, {1.5, 2.0, 8.5}, 3, 0.2, 1.5, 0.5},
        MaskCase{"SmallNodesManyTiles", 3, 3000, 128, 96, 8, 40, {0.5, 1.0, 9.0}, 4, 0.02, 0.3, 0.5},
        MaskCase{"AroundTheCamera", 4, 400, 80, 80, 8, 60, {0.0, 0.0, 2.0}, 3, 0.1, 2.5, 0.1},
        MaskCase{"WideView", 5, 400, 96, 64, 8, 120, {0.5, 0.5, 5.0}, 4, 0.1, 1.0, 0.4},
        MaskCase{"NarrowView", 6, 400, 96, 96, 8, 2, {0.0, 0.0, 200.0}, 3, 0.05, 0.5, 0.5},
        MaskCase{"FarFromTheOrigin", 7, 400, 96, 96, 8, 1, {3e4, 2e4, 1e5}, 400, 2, 60, 0.5},
        // radii from 5e-7 of the distance: below 1e-6 the masks keep the whole rectangle
        MaskCase{"TinyRadiiFarAway", 8, 2000, 64, 64, 8, 0.02, {0, 0, 2e3}, 0.3, 1e-3, 3e-2, 0.2},
        MaskCase{"HugeRadii", 9, 60, 96, 96, 8, 50, {0.0, 0.0, 30.0}, 40, 2, 25, 0.1}),
    [](const ::testing::TestParamInfo<MaskCase>& info) { return std::string(info.param.name); });

TEST(PixelMasksBuilt, OnlyForTilesOfUpTo8)
{
  Scene scene = random_scene(11, 200, 96, 96, 16, 45, {1.5, 2.0, 8.5}, 3, 0.2, 1.5);
  FrameSetup frame = prepare_frame(scene, Binning::Host);
  EXPECT_TRUE(frame.bins.pixel_mask.empty());
  EXPECT_EQ(variant_defines(frame).count("BC_FEATURE_PIXEL_MASKS"), 0u);
  scene.render.tile_size = 8;
  EXPECT_FALSE(prepare_frame(scene, Binning::Host).bins.pixel_mask.empty());
  EXPECT_TRUE(prepare_frame(scene, Binning::Device).bins.pixel_mask.empty()) << "device binning has none";
}

TEST(PixelMasksBuilt, TwoThreadsGiveTheSameListsAndMasks)
{
  Scene scene = random_scene(12, 6000, 320, 256, 8, 45, {1.5, 2.0, 8.5}, 3, 0.3, 1.2);
  FrameSetup frame = prepare_frame(scene, Binning::Device);  // the nodes and parameters, no lists
  TileBins one = bin_nodes(frame.params, frame.nodes64, 1), two = bin_nodes(frame.params, frame.nodes64, 2);
  ASSERT_GE(one.node_index.size(), kBinningThreadEntries) << "enough entries for two threads";
  EXPECT_EQ(one.offset, two.offset);
  EXPECT_TRUE(one.node_index == two.node_index);
  EXPECT_TRUE(one.pixel_mask == two.pixel_mask);
  EXPECT_EQ(one.pixel_mask.size(), one.node_index.size());
}

// A block of overlapping particles, as an SPH frame: rays gather dozens of nodes each, most of
// a tile's list missing any one ray. The image must not change with the masks.
TEST(PixelMasksRender, SameImageWithAndWithoutMasks)
{
  for (int mode : {BC_MODE_SUM, BC_MODE_RATIO}) {
    Scene s = basic_scene(BC_KERNEL_CUBIC, mode, mode == BC_MODE_SUM ? 0.6 : 0.3, 96, 9.0, 40);
    s.camera.height = 80;
    s.camera.position = {3.0, 4.0, 7.0};
    s.render.tile_size = 8;
    std::mt19937 rng(5u + mode);
    std::uniform_real_distribution<double> jitter(-0.02, 0.02);
    for (int x = 0; x < 14; ++x)
      for (int y = 0; y < 10; ++y)
        for (int z = 0; z < 14; ++z)
          s.nodes.push_back({{-1.3 + 0.2 * x + jitter(rng), -1.0 + 0.2 * y + jitter(rng), -1.3 + 0.2 * z + jitter(rng)},
                             0.45, 1.0});
    FrameSetup with = prepare_frame(s, Binning::Host);
    ASSERT_FALSE(with.bins.pixel_mask.empty());
    size_t cleared = 0;
    for (uint64_t m : with.bins.pixel_mask) cleared += 64 - __builtin_popcountll(m);
    EXPECT_GT(cleared, with.bins.pixel_mask.size() * 4) << "the masks must leave pixels out";
    FrameSetup without = with;
    without.bins.pixel_mask.clear();
    DeviceRenderer renderer(runtime());
    RenderedImage a = renderer.render(with);
    EXPECT_NE(renderer.build_options().find("BC_FEATURE_PIXEL_MASKS"), std::string::npos);
    RenderedImage b = renderer.render(without);
    EXPECT_EQ(renderer.build_options().find("BC_FEATURE_PIXEL_MASKS"), std::string::npos);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    ASSERT_GT(a.stats.hits, a.pixels.size() / 5) << "the block must fill the view";
    EXPECT_EQ(differing_pixels(a, b), 0u) << mode_name(mode);
  }
}

}  // namespace
}  // namespace bc::test
