// `blobcast bench scale`: the generated scenes are deterministic with the requested N and
// overlap, and a tiny run returns finite timings with brute force agreeing with the tiles.
#include <cmath>

#include "bench/scale_bench.h"
#include "test_support.h"

namespace bc::test {
namespace {

TEST(BenchScale, GeneratorIsDeterministicWithRequestedCountAndOverlap)
{
  for (ScaleLayout layout : {ScaleLayout::Dense, ScaleLayout::Sparse}) {
    SCOPED_TRACE(layout_name(layout));
    Scene a = scale_scene(layout, 1000, 64), b = scale_scene(layout, 1000, 64);
    ASSERT_EQ(a.nodes.size(), 1000u);
    EXPECT_EQ(scale_scene(layout, 1234, 64).nodes.size(), 1234u);
    for (size_t k = 0; k < a.nodes.size(); ++k) {
      ASSERT_EQ(a.nodes[k].centre, b.nodes[k].centre);
      ASSERT_EQ(a.nodes[k].radius, 1.0);
    }
    EXPECT_EQ(a.camera.position, b.camera.position);
    EXPECT_EQ(a.field.kernel, BC_KERNEL_BLOB);
    EXPECT_EQ(a.field.mode, BC_MODE_SUM);
    EXPECT_EQ(a.field.threshold, 0.5);
    EXPECT_EQ(a.camera.width, 64);
    LayoutOverlap o = layout_overlap(a.nodes);
    if (layout == ScaleLayout::Dense) {
      EXPECT_GE(o.median_cover, 10) << "dense: a node centre lies inside many supports";
      EXPECT_GT(o.overlapping_fraction, 0.99);
    } else {
      EXPECT_LT(o.mean_cover, 1.2) << "sparse: a node centre lies inside its own support only, mostly";
      EXPECT_LT(o.overlapping_fraction, 0.25);
    }
  }
}

TEST(BenchScale, TinyRunGivesFiniteTimesAndBruteForceAgrees)
{
  ScaleOptions opt;
  opt.counts = {100};
  opt.size = 32;
  opt.repeats = 1;
  opt.verbose = false;
  std::vector<ScaleRow> rows = run_scale(runtime(), opt);
  ASSERT_EQ(rows.size(), 2u);
  for (const ScaleRow& r : rows) {
    SCOPED_TRACE(layout_name(r.layout));
    EXPECT_EQ(r.n, 100u);
    EXPECT_TRUE(std::isfinite(r.render_ms) && r.render_ms > 0);
    EXPECT_TRUE(std::isfinite(r.mrays_per_s) && r.mrays_per_s > 0);
    EXPECT_GE(r.binning_ms, 0);
    EXPECT_GT(r.tile_entries, 0u);
    EXPECT_GT(r.hits, 0u);
    EXPECT_GT(r.device_bytes, 100 * sizeof(Node));
    ASSERT_TRUE(r.brute);
    EXPECT_TRUE(std::isfinite(r.brute_render_ms) && r.brute_render_ms > 0);
    EXPECT_TRUE(std::isfinite(r.brute_ratio) && r.brute_ratio > 0);
    EXPECT_LE(r.brute_mask_diff, 2u) << "brute force and tiles must give the same hit mask";
    EXPECT_FALSE(r.povray);
  }
}

}  // namespace
}  // namespace bc::test
