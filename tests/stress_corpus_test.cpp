// The stress corpus, every kernel and mode: newton+interval must give zero wrong pixels
// against the independent judge (judge/independent_judge.h), and against the double render
// of the same algorithm as a second check; Newton alone is recorded.
#include <chrono>
#include <filesystem>

#include "judge/reference_compare.h"
#include "bench/stress_corpus.h"
#include "test_support.h"

namespace bc::test {
namespace {

class StressCorpus : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(StressCorpus, CertifiedMethodHasNoWrongPixels)
{
  auto [kernel, mode] = GetParam();
  size_t cases = 0;
  for (StressCase& c : stress_corpus(kernel, mode)) {
    SCOPED_TRACE(c.name);
    auto t0 = std::chrono::steady_clock::now();
    ReferenceHits ref = independent_reference(c.scene);
    double ref_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    size_t ref_hits = ref.exact.hits, pixels = ref.exact.hit.size();
    EXPECT_GT(ref_hits, 0u) << "the case must show some surface";
    Scene certified = c.scene;
    certified.render.method = BC_METHOD_NEWTON_INTERVAL;
    RenderedImage img = render_device(certified);
    ErrorReport e = compare_to_reference(certified, img, ref);
    EXPECT_EQ(e.unresolved, 0u);
    EXPECT_EQ(e.wrong, 0u) << "against the " << ref.name << ": hit/miss " << e.wrong_hit_miss << ", later layer " << e.later_layer << ", off surface "
                           << e.off_surface << " (ambiguous skipped: " << e.ambiguous << ")";
    EXPECT_LT(e.ambiguous, pixels / 20) << "too many pixels left undecided by the reference";
    ReferenceHits second_ref = double_render_reference(c.scene);
    ErrorReport second = compare_to_reference(certified, img, second_ref);
    EXPECT_EQ(second.wrong, 0u) << "against the " << second_ref.name << ": hit/miss " << second.wrong_hit_miss << ", later layer "
                                << second.later_layer << ", off surface " << second.off_surface;

    Scene newton = c.scene;
    newton.render.method = BC_METHOD_NEWTON;
    ErrorReport en = compare_to_reference(newton, render_device(newton), ref);
    std::printf("  %-20s %-7s %-5s ref hits %5zu | newton wrong %4zu | newton+interval wrong %zu, fell back %zu (reference %.2f s)\n",
                c.name.c_str(), kernel_name(kernel), mode_name(mode), ref_hits, en.wrong, e.wrong, img.stats.fell_back, ref_seconds);
    std::fflush(stdout);
    RecordProperty(c.name + "_newton_wrong", static_cast<int>(en.wrong));
    ++cases;
  }
  EXPECT_GE(cases, mode == BC_MODE_SUM ? 16u : 15u);
}

// Scenes the random-scene property test once failed on (tests/data/property_failures/, written
// there by that test as seed_S_scene_N.json): each must now render without a wrong pixel.
TEST(StressCorpus, RecordedPropertyFailuresStayFixed)
{
  namespace fs = std::filesystem;
  size_t scenes = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(BLOBCAST_SOURCE_DIR) / "tests/data/property_failures")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().filename().string());
    Scene s = load_scene(entry.path().string());
    s.render.method = BC_METHOD_NEWTON_INTERVAL;
    ReferenceHits ref = independent_reference(s);
    ErrorReport e = compare_to_reference(s, render_device(s), ref);
    EXPECT_EQ(e.unresolved, 0u);
    EXPECT_EQ(e.wrong, 0u) << "hit/miss " << e.wrong_hit_miss << ", later layer " << e.later_layer << ", off surface "
                           << e.off_surface << "; first: " << e.first_wrong_kind << ", t " << e.first_wrong_t
                           << " against " << e.first_wrong_reference_t;
    EXPECT_GT(ref.exact.hits, 0u);
    ++scenes;
  }
  EXPECT_GE(scenes, 1u);
}

INSTANTIATE_TEST_SUITE_P(AllKernels, StressCorpus, all_kernels_and_modes(), kernel_mode_test_name);

}  // namespace
}  // namespace bc::test
