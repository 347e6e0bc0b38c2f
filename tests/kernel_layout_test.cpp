// The render kernel's loop layout per device (host/render/kernel_layout.h): the rule is
// deterministic and says why, the log shows it, and every layout, forced on PoCL through
// $BLOBCAST_WORK_ITEM_LANES and $BLOBCAST_INTEL_VEC_LEN_HINT, compiles and renders the host
// reference's pixels.
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>

#include "bench/device_sweep.h"
#include "cli_runner.h"
#include "render/kernel_layout.h"
#include "test_support.h"

namespace bc::test {
namespace {

// Sets $BLOBCAST_WORK_ITEM_LANES for one scope, and restores what was there.
class EnvOverride {
 public:
  EnvOverride(const char* variable, const char* value) : variable_(variable)
  {
    if (const char* old = std::getenv(variable)) saved_ = old, had_ = true;
    setenv(variable, value, 1);
  }
  ~EnvOverride()
  {
    if (had_) setenv(variable_.c_str(), saved_.c_str(), 1);
    else unsetenv(variable_.c_str());
  }
  EnvOverride(const EnvOverride&) = delete;
  EnvOverride& operator=(const EnvOverride&) = delete;

 private:
  std::string variable_, saved_;
  bool had_ = false;
};

struct LanesOverride : EnvOverride {
  explicit LanesOverride(const char* value) : EnvOverride("BLOBCAST_WORK_ITEM_LANES", value) {}
};

TEST(KernelLayout, ChosenFromPlatformAndTypeTheSameEveryTime)
{
  KernelLayout pocl = kernel_layout_for("Portable Computing Language", "CPU");
  EXPECT_EQ(pocl.work_item_lanes, 8);
  EXPECT_NE(pocl.reason.find("PoCL"), std::string::npos) << pocl.reason;
  EXPECT_EQ(pocl.intel_vec_len_hint, 0);
  // The measured table: Intel's CPU runtime, with intel_vec_len_hint(1) and 8 lanes.
  KernelLayout intel = kernel_layout_for("Intel(R) OpenCL", "CPU");
  EXPECT_EQ(intel.work_item_lanes, 8);
  EXPECT_EQ(intel.intel_vec_len_hint, 1);
  EXPECT_NE(intel.reason.find("Intel CPU"), std::string::npos) << intel.reason;
  EXPECT_TRUE(intel.dot_by_components);
  EXPECT_FALSE(pocl.dot_by_components);
  EXPECT_TRUE(intel.gather_out_of_line);
  EXPECT_FALSE(pocl.gather_out_of_line);
  KernelLayout gpu = kernel_layout_for("NVIDIA CUDA", "GPU");
  EXPECT_EQ(gpu.work_item_lanes, 1);
  EXPECT_EQ(gpu.intel_vec_len_hint, 0);
  EXPECT_NE(gpu.reason.find("across work-items"), std::string::npos) << gpu.reason;
  EXPECT_EQ(kernel_layout_for("Portable Computing Language", "GPU").work_item_lanes, 1);  // PoCL's CUDA driver
  EXPECT_EQ(kernel_layout_for("Intel(R) OpenCL Graphics", "GPU").intel_vec_len_hint, 0);
  for (int k = 0; k < 3; ++k) {
    KernelLayout again = kernel_layout_for("Portable Computing Language", "CPU");
    EXPECT_EQ(again.work_item_lanes, pocl.work_item_lanes);
    EXPECT_EQ(again.reason, pocl.reason);
  }
  // The test device is PoCL's CPU device (test_main.cpp), without an override.
  unsetenv("BLOBCAST_WORK_ITEM_LANES");
  unsetenv("BLOBCAST_INTEL_VEC_LEN_HINT");
  std::map<std::string, std::string> defines;
  add_layout_defines(intel, defines);
  EXPECT_EQ(defines["BC_WORK_ITEM_LANES"], "8");
  EXPECT_EQ(defines["BC_INTEL_VEC_LEN_HINT"], "1");
  EXPECT_EQ(defines["BC_DOT_BY_COMPONENTS"], "1");
  EXPECT_EQ(defines["BC_GATHER_OUT_OF_LINE"], "1");
  defines.clear();
  add_layout_defines(pocl, defines);
  EXPECT_EQ(defines.count("BC_INTEL_VEC_LEN_HINT"), 0u);
  EXPECT_EQ(defines.count("BC_DOT_BY_COMPONENTS"), 0u);
  EXPECT_EQ(defines.count("BC_GATHER_OUT_OF_LINE"), 0u);
  EXPECT_NE(
      layout_summary(intel).find("8 work-item lanes, intel_vec_len_hint(1), dots by components, gather out of line"),
      std::string::npos)
      << layout_summary(intel);
  EXPECT_EQ(kernel_layout(runtime().device_info()).work_item_lanes, 8);
}

TEST(KernelLayout, EnvironmentOverridesAndBadValuesAreNamed)
{
  {
    LanesOverride force("1");
    KernelLayout k = kernel_layout(runtime().device_info());
    EXPECT_EQ(k.work_item_lanes, 1);
    EXPECT_NE(k.reason.find("BLOBCAST_WORK_ITEM_LANES"), std::string::npos) << k.reason;
  }
  {
    EnvOverride hint("BLOBCAST_INTEL_VEC_LEN_HINT", "1");
    KernelLayout k = kernel_layout(runtime().device_info());
    EXPECT_EQ(k.work_item_lanes, 8);
    EXPECT_EQ(k.intel_vec_len_hint, 1);
  }
  {
    EnvOverride hint("BLOBCAST_INTEL_VEC_LEN_HINT", "16");
    EXPECT_EQ(kernel_layout(runtime().device_info()).intel_vec_len_hint, 16);
  }
  {
    EnvOverride stage("BLOBCAST_TILE_STAGING", "256");
    KernelLayout k = kernel_layout(runtime().device_info());
    EXPECT_EQ(k.tile_stage_capacity, 256);  // PoCL's local memory holds it
    std::map<std::string, std::string> defines;
    add_layout_defines(k, defines);
    EXPECT_EQ(defines.count("BC_TILE_STAGE_CAPACITY"), 0u);  // the renderer's to add
    add_tile_staging_define(k, defines);
    EXPECT_EQ(defines["BC_TILE_STAGE_CAPACITY"], "256");
    EXPECT_NE(layout_summary(k).find("up to 256 nodes staged"), std::string::npos) << layout_summary(k);
  }
  for (const char* bad : {"1", "32", "-1", "all"}) {
    EnvOverride stage("BLOBCAST_TILE_STAGING", bad);
    EXPECT_THROW(kernel_layout(runtime().device_info()), Error) << bad;
  }
  for (const char* bad : {"3", "2", "32", "one"}) {
    EnvOverride hint("BLOBCAST_INTEL_VEC_LEN_HINT", bad);
    EXPECT_THROW(kernel_layout(runtime().device_info()), Error) << bad;
  }
  {
    EnvOverride dots("BLOBCAST_DOT_BY_COMPONENTS", "1");
    KernelLayout k = kernel_layout(runtime().device_info());
    EXPECT_TRUE(k.dot_by_components);
    EXPECT_NE(k.reason.find("BLOBCAST_DOT_BY_COMPONENTS"), std::string::npos) << k.reason;
  }
  {
    EnvOverride gather("BLOBCAST_GATHER_OUT_OF_LINE", "1");
    KernelLayout k = kernel_layout(runtime().device_info());
    EXPECT_TRUE(k.gather_out_of_line);
    EXPECT_NE(k.reason.find("BLOBCAST_GATHER_OUT_OF_LINE"), std::string::npos) << k.reason;
  }
  for (const char* variable : {"BLOBCAST_DOT_BY_COMPONENTS", "BLOBCAST_GATHER_OUT_OF_LINE"})
    for (const char* bad : {"2", "yes", "-1"}) {
      EnvOverride choice(variable, bad);
      try {
        kernel_layout(runtime().device_info());
        ADD_FAILURE() << "accepted $" << variable << "=" << bad;
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(variable), std::string::npos) << e.what();
      }
    }
  for (const char* bad : {"3", "0", "32", "eight", "8x"}) {
    LanesOverride force(bad);
    try {
      kernel_layout(runtime().device_info());
      ADD_FAILURE() << "accepted $BLOBCAST_WORK_ITEM_LANES=" << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("BLOBCAST_WORK_ITEM_LANES"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

// Overlapping nodes, so that rays cache more nodes than the widest layout's lanes and the
// lane loops run full blocks as well as the tail.
Scene crowded_scene(int kernel, int mode)
{
  Scene s = basic_scene(kernel, mode, 0.5, 80, 9.0, 40);
  s.camera.position = {1.0, 1.5, 8.0};
  std::mt19937 rng(77u + 3u * kernel + mode);
  std::uniform_real_distribution<double> pos(-1.6, 1.6), rad(0.7, 1.3), str(0.5, 1.2);
  for (int n = 0; n < 150; ++n) s.nodes.push_back({{pos(rng), pos(rng), pos(rng)}, rad(rng), str(rng)});
  return s;
}

size_t pixels_that_differ(const RenderedImage& a, const RenderedImage& b, double depth_tol)
{
  size_t differ = 0;
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    bool ha = is_hit(a.pixels[k]), hb = is_hit(b.pixels[k]);
    if (ha != hb || (ha && std::fabs(a.pixels[k].normal_depth.w - b.pixels[k].normal_depth.w) > depth_tol)) ++differ;
  }
  return differ;
}

class EveryLayout : public ::testing::TestWithParam<std::tuple<const char*, const char*, int>> {};

TEST_P(EveryLayout, CompilesAndRendersTheHostReference)
{
  auto [lanes, hint, mode] = GetParam();
  LanesOverride force(lanes);
  EnvOverride force_hint("BLOBCAST_INTEL_VEC_LEN_HINT", hint);  // PoCL ignores the Intel attribute
  Scene scene = crowded_scene(BC_KERNEL_POLY6, mode);
  FrameSetup frame = prepare_frame(scene);
  DeviceRenderer renderer(runtime());
  RenderedImage dev = renderer.render(frame);
  EXPECT_NE(renderer.build_options().find(std::string("-DBC_WORK_ITEM_LANES=") + lanes), std::string::npos)
      << renderer.build_options();
  if (std::string(hint) == "0")
    EXPECT_EQ(renderer.build_options().find("BC_INTEL_VEC_LEN_HINT"), std::string::npos) << renderer.build_options();
  else
    EXPECT_NE(renderer.build_options().find(std::string("-DBC_INTEL_VEC_LEN_HINT=") + hint), std::string::npos)
        << renderer.build_options();
  ReferenceImage host = render_reference(frame, Precision::Float, false);
  const size_t pixels = dev.pixels.size();
  ASSERT_GT(dev.stats.hits, pixels / 10) << "the scene must cover the screen";
  ASSERT_GT(dev.stats.mean_evaluations, 2.0);
  EXPECT_EQ(dev.stats.unresolved, 0u);
  EXPECT_EQ(dev.stats.hits, host.image.stats.hits);
  // The layouts differ from the host (8 lanes) only in the order of the sums.
  EXPECT_LE(pixels_that_differ(dev, host.image, 1e-4), 2u) << "lanes " << lanes;
}

INSTANTIATE_TEST_SUITE_P(ForcedOnPoCL, EveryLayout,
                         ::testing::Combine(::testing::Values("1", "2", "4", "8", "16"), ::testing::Values("0", "1", "16"),
                                            ::testing::Values(BC_MODE_SUM, BC_MODE_RATIO)),
                         [](const ::testing::TestParamInfo<std::tuple<const char*, const char*, int>>& info) {
                           return std::string("lanes") + std::get<0>(info.param) + "_hint" + std::get<1>(info.param) +
                                  "_" + mode_name(std::get<2>(info.param));
                         });

// The code generation choices made for Intel's CPU compiler, forced on PoCL: the dots written
// out as products and sums (BC_DOT_BY_COMPONENTS) give the bits of PoCL's dot, and the gather
// out of line (BC_GATHER_OUT_OF_LINE) changes no arithmetic, so every pixel (colour, depth,
// normal, counts) is the one without them, in both modes, through the tile scans, the
// normals and the shading.
struct IntelCodeChoice {
  const char* variable;  // the override
  const char* define;    // what it adds to the kernel variant
  const char* name;      // the test's name
};

class IntelCodeChoices : public ::testing::TestWithParam<std::tuple<IntelCodeChoice, int>> {};

TEST_P(IntelCodeChoices, RenderPoCLsPixelsBitForBit)
{
  auto [choice, mode] = GetParam();
  const std::string define = choice.define;
  Scene scene = crowded_scene(BC_KERNEL_CUBIC, mode);
  FrameSetup frame = prepare_frame(scene);
  RenderedImage without, with;
  std::string options_without, options_with;
  {
    EnvOverride off(choice.variable, "0");
    DeviceRenderer renderer(runtime());
    without = renderer.render(frame);
    options_without = renderer.build_options();
  }
  {
    EnvOverride on(choice.variable, "1");
    DeviceRenderer renderer(runtime());
    with = renderer.render(frame);
    options_with = renderer.build_options();
  }
  EXPECT_EQ(options_without.find(define), std::string::npos) << options_without;
  EXPECT_NE(options_with.find("-D" + define + "=1"), std::string::npos) << options_with;
  ASSERT_GT(without.stats.hits, without.pixels.size() / 10) << "the scene must cover the screen";
  ASSERT_EQ(without.pixels.size(), with.pixels.size());
  size_t differ = 0;
  for (size_t k = 0; k < without.pixels.size(); ++k)
    differ += std::memcmp(&without.pixels[k], &with.pixels[k], sizeof(PixelResult)) != 0;
  EXPECT_EQ(differ, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    ForcedOnPoCL, IntelCodeChoices,
    ::testing::Combine(
        ::testing::Values(IntelCodeChoice{"BLOBCAST_DOT_BY_COMPONENTS", "BC_DOT_BY_COMPONENTS", "dots"},
                          IntelCodeChoice{"BLOBCAST_GATHER_OUT_OF_LINE", "BC_GATHER_OUT_OF_LINE", "gather"}),
        ::testing::Values(BC_MODE_SUM, BC_MODE_RATIO)),
    [](const ::testing::TestParamInfo<std::tuple<IntelCodeChoice, int>>& info) {
      return std::string(std::get<0>(info.param).name) + "_" + mode_name(std::get<1>(info.param));
    });

// The staged tile lists (cl_kernels/tile_stage.h), forced on PoCL: the crowded scene at an
// image size that is no multiple of the tile, so that edge tiles have work-items past the
// image, which must still reach the staging barrier. With capacity 16 the long lists are not
// staged and their tiles read the global list; 1024 stages every tile.
class StagedTiles : public ::testing::TestWithParam<std::tuple<const char*, int, int>> {};

TEST_P(StagedTiles, RenderTheUnstagedPixels)
{
  auto [capacity, kernel, mode] = GetParam();
  Scene scene = crowded_scene(kernel, mode);
  scene.camera.width = 83;
  scene.camera.height = 61;
  FrameSetup frame = prepare_frame(scene);
  ASSERT_NE(frame.params.width % frame.params.tile_size, 0);
  ASSERT_NE(frame.params.height % frame.params.tile_size, 0);
  const int cap = std::atoi(capacity);
  size_t staged_tiles = 0, long_tiles = 0;
  for (size_t t = 0; t + 1 < frame.bins.offset.size(); ++t)
    (frame.bins.offset[t + 1] - frame.bins.offset[t] <= static_cast<uint32_t>(cap) ? staged_tiles : long_tiles)++;
  ASSERT_GT(staged_tiles, 0u);
  if (cap < 1024) {
    ASSERT_GT(long_tiles, 0u) << "some lists must be longer than the stage";
  }

  RenderedImage plain;
  {
    EnvOverride off("BLOBCAST_TILE_STAGING", "0");
    DeviceRenderer renderer(runtime());
    plain = renderer.render(frame);
    EXPECT_EQ(renderer.build_options().find("BC_TILE_STAGE_CAPACITY"), std::string::npos) << renderer.build_options();
  }
  EnvOverride on("BLOBCAST_TILE_STAGING", capacity);
  DeviceRenderer renderer(runtime());
  RenderedImage staged = renderer.render(frame);
  EXPECT_NE(renderer.build_options().find(std::string("-DBC_TILE_STAGE_CAPACITY=") + capacity), std::string::npos)
      << renderer.build_options();
  ASSERT_EQ(staged.pixels.size(), plain.pixels.size());
  ASSERT_GT(plain.stats.hits, plain.pixels.size() / 10) << "the scene must cover the screen";
  size_t differ = 0;
  for (size_t k = 0; k < plain.pixels.size(); ++k) {
    const PixelResult &a = plain.pixels[k], &b = staged.pixels[k];
    float da = a.normal_depth.w, db = b.normal_depth.w;
    // The same nodes in the same order: the staged key is the same expression, so at most
    // its contraction into fmas differs, a few ulp of depth.
    if (a.status != b.status || std::fabs(da - db) > 4 * FLT_EPSILON * std::fabs(da) ||
        std::fabs(a.rgba.x - b.rgba.x) > 1e-5f)
      ++differ;
  }
  EXPECT_EQ(differ, 0u) << "capacity " << capacity;
}

INSTANTIATE_TEST_SUITE_P(ForcedOnPoCL, StagedTiles,
                         ::testing::Combine(::testing::Values("16", "1024"),
                                            ::testing::Values(BC_KERNEL_POLY6, BC_KERNEL_CUBIC),
                                            ::testing::Values(BC_MODE_SUM, BC_MODE_RATIO)),
                         [](const ::testing::TestParamInfo<std::tuple<const char*, int, int>>& info) {
                           return std::string("capacity") + std::get<0>(info.param) + "_kernel" +
                                  std::to_string(std::get<1>(info.param)) + "_" + mode_name(std::get<2>(info.param));
                         });

TEST(KernelLayout, TheRenderLogAndDevicesListShowIt)
{
  unsetenv("BLOBCAST_WORK_ITEM_LANES");
  unsetenv("BLOBCAST_INTEL_VEC_LEN_HINT");
  std::filesystem::path dir = BLOBCAST_TEST_OUTPUT_DIR;
  std::string scene = std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json";
  CliRun render = run_blobcast_logged("render " + scene + " --width 32 --height 24 -o " +
                                          (dir / "kernel_layout.png").string(),
                                      test_log(dir, "layout_render_"));
  ASSERT_EQ(render.exit_code, 0) << render.output;
  EXPECT_NE(render.output.find("-DBC_WORK_ITEM_LANES=8"), std::string::npos) << render.output;
  CliRun forced = run_blobcast_logged("render " + scene + " --width 32 --height 24 -o " +
                                          (dir / "kernel_layout_1.png").string(),
                                      test_log(dir, "layout_forced_"), "BLOBCAST_WORK_ITEM_LANES=1");
  ASSERT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_NE(forced.output.find("-DBC_WORK_ITEM_LANES=1 "), std::string::npos) << forced.output;
  CliRun bad = run_blobcast_logged("render " + scene + " --width 32 --height 24 -o " +
                                       (dir / "kernel_layout_bad.png").string(),
                                   test_log(dir, "layout_bad_"), "BLOBCAST_WORK_ITEM_LANES=5");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("BLOBCAST_WORK_ITEM_LANES"), std::string::npos) << bad.output;
  CliRun devices = run_blobcast_logged("devices", test_log(dir, "layout_devices_"));
  ASSERT_EQ(devices.exit_code, 0) << devices.output;
  EXPECT_NE(devices.output.find("render: 8 work-item lanes (PoCL CPU"), std::string::npos) << devices.output;
}

TEST(BenchDevices, AllMeansEveryListedDeviceElseTheOneGiven)
{
  std::vector<std::string> all = bench_device_selectors("all");
  std::vector<DeviceInfo> devices = list_devices();
  ASSERT_EQ(all.size(), devices.size());
  for (size_t d = 0; d < all.size(); ++d) EXPECT_EQ(all[d], std::to_string(devices[d].index));
  EXPECT_EQ(bench_device_selectors("Portable"), std::vector<std::string>{"Portable"});
  EXPECT_EQ(bench_device_selectors(""), std::vector<std::string>{""});
}

TEST(BenchDevices, ThroughputRunsOnEveryDevice)
{
  std::filesystem::path dir = BLOBCAST_TEST_OUTPUT_DIR;
  CliRun r = run_blobcast_logged("bench throughput --device all --block 4 --evaluations 4 --repeats 1",
                                 test_log(dir, "bench_devices_"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  size_t runs = 0;
  for (size_t at = r.output.find("bench throughput: device: "); at != std::string::npos;
       at = r.output.find("bench throughput: device: ", at + 1))
    ++runs;
  EXPECT_EQ(runs, list_devices().size()) << r.output;
  EXPECT_NE(r.output.find("Portable Computing Language"), std::string::npos) << r.output;
  // With more than one device (Intel's runtime installed, say), the side-by-side table.
  if (list_devices().size() > 1) {
    EXPECT_NE(r.output.find("bench throughput: per device"), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace bc::test
