// Tile binning on the device (cl_kernels/bin_tiles.cl) against the host's bin_nodes: the same
// lists, entry for entry and in the same depth order, on random scenes, heavy overlap, nodes
// that cover the whole screen, a list past 65536 entries and 10^6 nodes; never a node dropped;
// and the same image as host binning. Also the shared tile bound: its float result contains
// the double one (conservative).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <random>

#include "cli_runner.h"
#include "render/device_binning.h"
#include "test_support.h"

namespace bc::test {
namespace {

// The device's lists for a host-prepared frame: its float nodes uploaded, binned, read back.
TileBins device_lists(const FrameSetup& frame, DeviceTileBins* summary = nullptr)
{
  ClRuntime& rt = runtime();
  size_t total = 0;
  ClBuffer params, nodes;
  make_buffer(rt, params, sizeof(RenderParams), &frame.params, "params", "-", total);
  make_buffer(rt, nodes, frame.nodes.size() * sizeof(Node), frame.nodes.data(), "nodes", "-", total);
  DeviceTileBins bins =
      bin_on_device(rt, frame.params, params.h, nodes.h, static_cast<uint32_t>(frame.nodes.size()), total);
  TileBins out = read_device_bins(rt, bins, frame.params);
  if (summary) {
    summary->total = bins.total;
    summary->longest = bins.longest;
    summary->seconds = bins.seconds;
  }
  return out;
}

void expect_same_lists(const TileBins& host, const TileBins& dev)
{
  ASSERT_EQ(host.offset.size(), dev.offset.size());
  ASSERT_EQ(host.node_index.size(), dev.node_index.size());
  size_t first_offset = 0, first_entry = 0, bad_offsets = 0, bad_entries = 0;
  for (size_t t = 0; t < host.offset.size(); ++t)
    if (host.offset[t] != dev.offset[t] && bad_offsets++ == 0) first_offset = t;
  for (size_t k = 0; k < host.node_index.size(); ++k)
    if (host.node_index[k] != dev.node_index[k] && bad_entries++ == 0) first_entry = k;
  EXPECT_EQ(bad_offsets, 0u) << "first differing tile offset at " << first_offset;
  EXPECT_EQ(bad_entries, 0u) << "first differing entry at " << first_entry;
}

// Random nodes around the origin; `clump` of them at nearly one point (heavy overlap) and
// `near` of them around the camera (each covers the whole screen).
Scene random_binning_scene(unsigned seed, int nodes, int clump, int near, int width, int height, int tile)
{
  Scene s = basic_scene(BC_KERNEL_POLY6, BC_MODE_SUM, 0.5, width, 9.0, 45);
  s.camera.height = height;
  s.camera.position = {1.5, 2.0, 8.5};
  s.render.tile_size = tile;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-4, 4), rad(0.2, 1.5), tiny(-1e-3, 1e-3), u(0, 1);
  for (int n = 0; n < nodes; ++n) s.nodes.push_back({{pos(rng), pos(rng), pos(rng)}, rad(rng), 1.0});
  for (int n = 0; n < clump; ++n) s.nodes.push_back({{0.3 + tiny(rng), -0.2 + tiny(rng), 0.1 + tiny(rng)}, 0.8, 1.0});
  for (int n = 0; n < near; ++n) {
    glm::dvec3 off(tiny(rng) * 300, tiny(rng) * 300, tiny(rng) * 300);
    s.nodes.push_back({s.camera.position + off, 0.5 + u(rng), 1.0});
  }
  return s;
}

struct BinCase {
  unsigned seed;
  int nodes, clump, near, width, height, tile;
};

class DeviceBinningRandom : public ::testing::TestWithParam<BinCase> {};

TEST_P(DeviceBinningRandom, ListsEqualHostLists)
{
  const BinCase c = GetParam();
  FrameSetup frame = prepare_frame(random_binning_scene(c.seed, c.nodes, c.clump, c.near, c.width, c.height, c.tile));
  ASSERT_GT(frame.bins.node_index.size(), 0u);
  DeviceTileBins summary;
  TileBins dev = device_lists(frame, &summary);
  expect_same_lists(frame.bins, dev);
  EXPECT_EQ(summary.total, frame.bins.node_index.size());
  EXPECT_EQ(summary.longest, longest_list(frame.bins));
  if (c.near > 0) {
    EXPECT_GE(longest_list(dev), uint32_t(c.near)) << "the near nodes cover every tile";
  }
  if (c.clump > 0) {
    EXPECT_GE(longest_list(dev), uint32_t(c.clump));
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, DeviceBinningRandom,
                         ::testing::Values(BinCase{1, 300, 0, 0, 96, 96, 16},      // plain
                                           BinCase{2, 200, 500, 0, 75, 61, 8},     // heavy overlap, ragged tiles
                                           BinCase{3, 200, 0, 12, 64, 80, 16},     // whole-screen nodes
                                           BinCase{4, 400, 300, 5, 100, 37, 1},    // one-pixel tiles
                                           BinCase{5, 150, 50, 3, 130, 90, 256}),  // one tile
                         [](const ::testing::TestParamInfo<BinCase>& info) {
                           return "seed" + std::to_string(info.param.seed);
                         });

// Every node a pixel's ray meets is in its tile's device list (the exact per-pixel test,
// in double): device binning never drops a node.
TEST(DeviceBinning, NeverDropsANodeARayMeets)
{
  Scene scene = random_binning_scene(99u, 120, 40, 2, 72, 56, 8);
  FrameSetup frame = prepare_frame(scene);
  TileBins dev = device_lists(frame);
  TileListCheck check = check_tile_lists(scene, frame, dev);
  EXPECT_GT(check.checked, 20000u);
  EXPECT_EQ(check.missing, 0u);
}

// 70 000 nodes around the camera: every one covers the whole (small) screen, so each tile's
// list holds all of them, past any 16-bit count.
TEST(DeviceBinning, ListLongerThan65536)
{
  Scene s = basic_scene(BC_KERNEL_BLOB, BC_MODE_SUM, 0.5, 24, 4.0, 40);
  s.render.tile_size = 16;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> off(-0.05, 0.05);
  for (int n = 0; n < 70000; ++n) s.nodes.push_back({s.camera.position + glm::dvec3(off(rng), off(rng), off(rng)), 0.5, 1e-6});
  FrameSetup frame = prepare_frame(s);
  DeviceTileBins summary;
  TileBins dev = device_lists(frame, &summary);
  EXPECT_EQ(summary.longest, 70000u);
  EXPECT_GT(summary.longest, 65536u);
  EXPECT_EQ(summary.total, 70000u * 4u);  // 24x24 in tiles of 16: 4 tiles
  expect_same_lists(frame.bins, dev);
}

// 10^6 nodes, a moderate image: the device's counts and lists against the host's.
TEST(DeviceBinning, MillionNodesMatchHost)
{
  Scene s = basic_scene(BC_KERNEL_BLOB, BC_MODE_SUM, 0.5, 160, 60.0, 40);
  s.render.tile_size = 16;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-20, 20);
  s.nodes.reserve(1000000);
  for (int n = 0; n < 1000000; ++n) s.nodes.push_back({{pos(rng), pos(rng), pos(rng)}, 0.4, 1.0});
  FrameSetup frame = prepare_frame(s);
  DeviceTileBins summary;
  TileBins dev = device_lists(frame, &summary);
  EXPECT_GT(summary.total, 1000000u);
  std::printf("10^6 nodes, 160x160, tile 16: %llu entries, host binning %.1f ms, device binning %.1f ms\n",
              static_cast<unsigned long long>(summary.total), frame.binning_seconds * 1e3, summary.seconds * 1e3);
  expect_same_lists(frame.bins, dev);
}

// Auto bins on the host up to kHostBinningMaxNodes nodes and leaves larger frames to the device.
TEST(DeviceBinning, AutoBinsOnTheHostUpToTheLimit)
{
  Scene s = basic_scene(BC_KERNEL_BLOB, BC_MODE_SUM, 0.5, 64, 60.0, 40);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-20, 20);
  for (size_t n = 0; n < kHostBinningMaxNodes; ++n) s.nodes.push_back({{pos(rng), pos(rng), pos(rng)}, 0.1, 1.0});
  FrameSetup at_limit = prepare_frame(s, Binning::Auto, NodeHulls::Support);
  EXPECT_EQ(at_limit.binning, Binning::Host);
  EXPECT_FALSE(at_limit.bins.offset.empty()) << "host binning builds the lists in prepare_frame";
  s.nodes.push_back({{0, 0, 0}, 0.1, 1.0});
  FrameSetup beyond = prepare_frame(s, Binning::Auto, NodeHulls::Support);
  EXPECT_EQ(beyond.binning, Binning::Device);
  EXPECT_TRUE(beyond.bins.offset.empty()) << "the device builds them";
  EXPECT_EQ(parse_binning_name("auto", "test"), Binning::Auto);
  EXPECT_STREQ(binning_name(Binning::Auto), "auto");
}

// The renderer's default-for-the-CLI path: device-binned frames give the host-binned image,
// bit for bit (the same lists, the same kernel).
TEST(DeviceBinning, ImageIdenticalToHostBinned)
{
  for (int mode : {BC_MODE_SUM, BC_MODE_RATIO}) {
    Scene scene = random_binning_scene(21u + mode, 60, 20, 0, 80, 64, 16);
    scene.field.mode = mode;
    DeviceRenderer renderer(runtime());
    RenderedImage host = renderer.render(prepare_frame(scene, Binning::Host));
    RenderedImage dev = renderer.render(prepare_frame(scene, Binning::Device));
    EXPECT_FALSE(host.stats.device_binning);
    EXPECT_TRUE(dev.stats.device_binning);
    EXPECT_EQ(dev.stats.tile_entries, host.stats.tile_entries);
    ASSERT_EQ(host.pixels.size(), dev.pixels.size());
    ASSERT_GT(host.stats.hits, host.pixels.size() / 20) << "the scene must show a surface";
    EXPECT_EQ(differing_pixels(host, dev), 0u) << mode_name(mode);
  }
}

// A frame whose lists do not fit fails naming the lists and the setting that shrinks them.
TEST(DeviceBinning, TooManyEntriesNamesTheSetting)
{
  Scene s = random_binning_scene(5u, 10, 0, 40, 64, 64, 4);  // 40 whole-screen nodes x 256 tiles
  FrameSetup frame = prepare_frame(s, Binning::Device);
  setenv("BLOBCAST_FAULT_INJECT", "max-alloc=32768", 1);  // below the lists' 40 960 bytes, above the rest
  DeviceRenderer renderer(runtime());
  try {
    renderer.render(frame);
    ADD_FAILURE() << "expected a failure";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("tile node lists"), std::string::npos) << m;
    EXPECT_NE(m.find("render.tile"), std::string::npos) << m;
  }
  unsetenv("BLOBCAST_FAULT_INJECT");
}

// tile_bounds.h in float contains the same bound in double: the device's rectangle is never
// narrower than the exact one.
TEST(TileBounds, FloatRectContainsDoubleRect)
{
  Scene s = basic_scene(BC_KERNEL_POLY6, BC_MODE_SUM, 0.5, 301, 5.0, 50);
  s.camera.height = 173;
  s.camera.position = {3.1, -1.7, 4.9};
  RenderParams p = prepare_frame(s).params;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-30, 30), lr(-6, 1.5);
  int wider = 0, visible = 0;
  for (int n = 0; n < 200000; ++n) {
    glm::dvec3 c(pos(rng), pos(rng), pos(rng));
    double r = std::pow(10.0, lr(rng));
    int rd[4], rf[4];
    bool in_d = cpu64::sphere_pixel_rect(&p, c.x, c.y, c.z, r, rd);
    bool in_f = cpu32::sphere_pixel_rect(&p, float(c.x), float(c.y), float(c.z), float(r), rf);
    if (!in_d) continue;
    ++visible;
    ASSERT_TRUE(in_f) << "node " << n;
    ASSERT_TRUE(rf[0] <= rd[0] && rf[1] >= rd[1] && rf[2] <= rd[2] && rf[3] >= rd[3]) << "node " << n;
    wider += rf[0] < rd[0] || rf[1] > rd[1] || rf[2] < rd[2] || rf[3] > rd[3];
  }
  EXPECT_GT(visible, 10000);
  EXPECT_LT(wider, visible / 2) << "the float margin should only rarely widen the rectangle";
}

}  // namespace
}  // namespace bc::test

namespace bc::test {
namespace {

// Nodes that already live on the device (DeviceNodes: world-space Node records) render the
// same pixels as the same nodes handed over in host vectors with the same hulls (the device
// does not count overlaps: NodeHulls::Support). The world positions and the camera are floats,
// so the host's double subtraction rounds to the device's float one.
TEST(DeviceNodes, SamePixelsAsHostNodes)
{
  for (int mode : {BC_MODE_SUM, BC_MODE_RATIO}) {
    Scene scene = basic_scene(BC_KERNEL_BLOB, mode, 0.5, 72, 9.0, 40);
    scene.camera.height = 56;
    scene.camera.position = {1.5, 2.0, 8.5};
    std::mt19937 rng(31u + mode);
    std::uniform_real_distribution<float> pos(-2.2f, 2.2f), rad(0.5f, 1.1f), str(0.7f, 1.5f);
    std::vector<Node> world;
    for (int n = 0; n < 50; ++n) {
      Node w{{pos(rng), pos(rng), pos(rng), rad(rng)}, {str(rng), 0, 0, 0}};
      world.push_back(w);
      scene.nodes.push_back({{w.centre_radius.x, w.centre_radius.y, w.centre_radius.z}, w.centre_radius.w,
                             w.strength_hull.x});
    }
    FrameSetup host_frame = prepare_frame(scene, Binning::Host, NodeHulls::Support);

    ClRuntime& rt = runtime();
    size_t total = 0;
    ClBuffer buffer;
    make_buffer(rt, buffer, world.size() * sizeof(Node), world.data(), "world nodes", "-", total);
    Scene empty = scene;
    empty.nodes.clear();
    DeviceNodes dn;
    dn.world_nodes = buffer.h;
    dn.count = static_cast<uint32_t>(world.size());
    dn.median_radius = host_frame.median_radius;
    FrameSetup dev_frame = prepare_frame(empty, dn);
    EXPECT_TRUE(dev_frame.nodes.empty());
    EXPECT_THROW(render_reference(dev_frame, Precision::Float), Error);

    DeviceRenderer renderer(rt);
    RenderedImage a = renderer.render(host_frame), b = renderer.render(dev_frame);
    EXPECT_TRUE(b.stats.device_binning);
    EXPECT_EQ(a.stats.tile_entries, b.stats.tile_entries);
    ASSERT_GT(a.stats.hits, a.pixels.size() / 10);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    EXPECT_EQ(differing_pixels(a, b), 0u) << mode_name(mode);
  }
}

TEST(DeviceNodes, SceneWithNodesOrNoScaleIsRefused)
{
  Scene scene = basic_scene(BC_KERNEL_BLOB, BC_MODE_SUM, 0.5, 16);
  DeviceNodes dn;
  dn.median_radius = 0;
  EXPECT_THROW(prepare_frame(scene, dn), Error) << "median_radius 0";
  dn.median_radius = 1;
  scene.nodes.push_back({{0, 0, 0}, 1, 1});
  EXPECT_THROW(prepare_frame(scene, dn), Error) << "a scene with nodes of its own";
}

}  // namespace
}  // namespace bc::test

namespace bc::test {
namespace {


// `render --binning device` bins on the device and prints its time; --binning host gives the
// same PNG; the default (auto) bins 10^3 nodes on the host and the image is the same again.
TEST(DeviceBinning, CliDeviceAndHostAndAutoGiveTheSameImage)
{
  namespace fs = std::filesystem;
  fs::path dir = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "device_binning_cli";
  fs::create_directories(dir);
  std::string scene = std::string(BLOBCAST_SOURCE_DIR) + "/data/cluster_1000.json --width 48 --height 40";
  CliRun dev = run_blobcast_logged("render " + scene + " --binning device -o " + (dir / "device.png").string(),
                                   dir / "device.log");
  CliRun autom = run_blobcast_logged("render " + scene + " -o " + (dir / "auto.png").string(), dir / "auto.log");
  CliRun host = run_blobcast_logged("render " + scene + " --binning host -o " + (dir / "host.png").string(),
                                    dir / "host.log");
  ASSERT_EQ(dev.exit_code, 0) << dev.output;
  ASSERT_EQ(host.exit_code, 0) << host.output;
  EXPECT_NE(dev.output.find("binning: device, "), std::string::npos) << dev.output;
  EXPECT_NE(host.output.find("binning: host, "), std::string::npos) << host.output;
  ASSERT_EQ(autom.exit_code, 0) << autom.output;
  EXPECT_NE(autom.output.find("binning: host, "), std::string::npos) << "1000 nodes: " << autom.output;
  std::string a = file_bytes(dir / "device.png"), b = file_bytes(dir / "host.png");
  EXPECT_GT(a.size(), 100u);
  EXPECT_TRUE(a == b) << "the PNGs differ";
  EXPECT_TRUE(file_bytes(dir / "auto.png") == a) << "auto's PNG differs";
  CliRun bad = run_blobcast_logged("render " + scene + " --binning gpu -o " + (dir / "bad.png").string(), dir / "bad.log");
  EXPECT_EQ(bad.exit_code, 2);  // a usage error
  EXPECT_NE(bad.output.find("--binning: unknown binning 'gpu'"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace bc::test
