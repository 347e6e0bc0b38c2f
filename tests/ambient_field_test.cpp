// render.k_largest, the poster's approximation (cl_kernels/ambient_field.h): the K largest
// terms per grid cell exactly plus the ambient grid for the rest, built on the PoCL device.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "judge/reference_compare.h"
#include "bench/scale_bench.h"
#include "render/ambient_render.h"
#include "scene/scene_writer.h"
#include "cli_runner.h"
#include "test_support.h"

namespace bc {
namespace {

// bench scale's dense SPH-like block: a node centre lies in ~25 supports.
Scene dense_block(size_t n, int size)
{
  Scene s = scale_scene(ScaleLayout::Dense, n, size);
  s.source = "dense-block";
  return s;
}

// Deterministic points inside the nodes' supports: node centres pushed by up to 0.9 R.
std::vector<glm::dvec3> sample_points(const FrameSetup& f, size_t count)
{
  std::vector<glm::dvec3> pts;
  uint64_t s = 12345;
  auto uniform = [&]() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return double(s >> 11) * 0x1.0p-53 * 2 - 1;
  };
  for (size_t i = 0; i < count; ++i) {
    const cpu64::NodeT& n = f.nodes64[(i * 7919) % f.nodes64.size()];
    glm::dvec3 c(n.centre_radius.x, n.centre_radius.y, n.centre_radius.z);
    pts.push_back(c + 0.9 * n.centre_radius.w / std::sqrt(3.0) * glm::dvec3(uniform(), uniform(), uniform()));
  }
  return pts;
}

double mean_field_error(const FrameSetup& f, const AmbientGrid& g, const std::vector<glm::dvec3>& pts)
{
  FieldProbe exact(f);
  double sum = 0;
  for (const glm::dvec3& x : pts) sum += std::fabs(ambient_field_at(f, g, x) - exact.value(x));
  return sum / double(pts.size());
}

TEST(AmbientField, SceneWithoutOverlapOverKBuildsNoGridAndRendersExactly)
{
  Scene s = test::basic_scene(BC_KERNEL_POLY6, BC_MODE_SUM, 0.35, 48);
  s.nodes = {{{-0.85, -0.25, 0}, 1.45, 1}, {{0.9, -0.15, 0.2}, 1.3, 1}, {{0.05, 0.75, -0.25}, 1.2, 0.9}};
  RenderedImage exact = test::render_device(s);
  s.render.k_largest = 3;  // three nodes: no cell can hold more
  FrameSetup frame = prepare_frame(s);
  RenderedImage approx = DeviceRenderer(test::runtime()).render(frame);
  EXPECT_NE(approx.stats.ambient_summary.find("not needed (max overlap 3 <= K = 3"), std::string::npos)
      << approx.stats.ambient_summary;
  ASSERT_EQ(approx.pixels.size(), exact.pixels.size());
  EXPECT_EQ(std::memcmp(approx.pixels.data(), exact.pixels.data(), exact.pixels.size() * sizeof(PixelResult)), 0);
  EXPECT_GT(exact.stats.hits, 100u);
}

TEST(AmbientField, DeviceGridEqualsTheHostComputation)
{
  Scene s = dense_block(1000, 32);
  s.render.k_largest = 8;
  s.render.ambient_resolution = 16;
  FrameSetup frame = prepare_frame(s);
  AmbientOptions o = ambient_options(frame);
  DeviceAmbientGrid device(test::runtime(), frame, o);
  ASSERT_TRUE(device.built()) << device.summary();
  AmbientGrid d = device.download(), h = build_ambient_grid_host(frame, o);
  ASSERT_TRUE(h.built);
  EXPECT_EQ(d.max_overlap, h.max_overlap);
  EXPECT_GT(h.max_overlap, 8u);
  EXPECT_EQ(d.cells_over_k, h.cells_over_k);
  EXPECT_GT(h.cells_over_k, 0u);
  EXPECT_EQ(d.cell_offset, h.cell_offset);
  EXPECT_EQ(d.cell_nodes, h.cell_nodes);
  EXPECT_EQ(d.cell_slot, h.cell_slot);
  ASSERT_EQ(d.corners.size(), h.corners.size());
  size_t off = 0;
  for (size_t k = 0; k < h.corners.size(); ++k) off += std::fabs(d.corners[k] - h.corners[k]) > 1e-5f * (1 + std::fabs(h.corners[k]));
  EXPECT_EQ(off, 0u);
}

TEST(AmbientField, ExactListsHoldingEveryNodeGiveTheExactFieldAndImage)
{
  // A 3x3x3 cluster: at most 27 nodes meet a cell, K = 32 keeps every one exact.
  Scene s = test::basic_scene(BC_KERNEL_BLOB, BC_MODE_SUM, 0.5, 48, 6);
  for (int z = -1; z <= 1; ++z)
    for (int y = -1; y <= 1; ++y)
      for (int x = -1; x <= 1; ++x) s.nodes.push_back({{0.6 * x, 0.6 * y + 0.05 * z, 0.6 * z}, 0.8, 1});
  RenderedImage exact = test::render_device(s);
  s.render.k_largest = 32;
  s.render.ambient_resolution = 12;
  FrameSetup frame = prepare_frame(s);
  AmbientGrid host = build_ambient_grid_host(frame, ambient_options(frame, true));
  ASSERT_TRUE(host.built);
  EXPECT_EQ(host.cells_over_k, 0u);
  FieldProbe probe(frame);
  for (const glm::dvec3& x : sample_points(frame, 500))
    ASSERT_NEAR(ambient_field_at(frame, host, x), probe.value(x), 1e-5) << x.x << " " << x.y << " " << x.z;
  AmbientRender forced = render_with_ambient_grid(test::runtime(), frame, true);
  ASSERT_TRUE(forced.used);
  size_t mask = 0, depth = 0;
  for (size_t k = 0; k < exact.pixels.size(); ++k) {
    const PixelResult &a = forced.image.pixels[k], &e = exact.pixels[k];
    if (test::is_hit(a) != test::is_hit(e)) ++mask;
    else if (test::is_hit(a) && std::fabs(a.normal_depth.w - e.normal_depth.w) > 1e-3 * frame.median_radius) ++depth;
  }
  EXPECT_GT(exact.stats.hits, 300u);
  EXPECT_LE(mask, 2u);  // tangent rays only
  EXPECT_EQ(depth, 0u);
}

// The ambient part interpolates the field of the nodes outside each cell's K largest; its error
// falls with the cell side (as h^2). It does not fall with K in general: taking the nearest nodes
// out of a nearly flat sum leaves a dip inside the cell that corners cannot see, so at a fixed
// resolution the error first grows with K and vanishes only as K reaches the cells' counts
// (measured: docs/scene-format.md). Asserted: monotone in resolution for two K, and a large K
// beating a small one only once K covers nearly every node of a cell.
TEST(AmbientField, ErrorAgainstTheExactFieldShrinksWithResolution)
{
  Scene s = dense_block(1000, 16);
  FrameSetup frame = prepare_frame(s);
  std::vector<glm::dvec3> pts = sample_points(frame, 2000);
  auto error_at = [&](int k, int res) {
    frame.k_largest = k;
    frame.ambient_resolution = res;
    AmbientGrid g = build_ambient_grid_host(frame, ambient_options(frame));
    EXPECT_TRUE(g.built) << "K " << k << " res " << res;
    return mean_field_error(frame, g, pts);
  };
  for (int k : {2, 8}) {
    double e16 = error_at(k, 16), e32 = error_at(k, 32), e64 = error_at(k, 64);
    EXPECT_LT(e32, e16) << "K " << k;
    EXPECT_LT(e64, e32) << "K " << k;
    EXPECT_LT(e64, 0.25 * e16) << "K " << k << ": about h^2";
    EXPECT_GT(e64, 0) << "K " << k << ": the approximation is not exact";
  }
  // At 64 cells a cell meets at most ~41 nodes: K = 32 leaves few to the grid.
  EXPECT_LT(error_at(32, 64), 0.1 * error_at(2, 64));
}

TEST(AmbientField, DeviceRenderMatchesTheHostReferenceOfTheApproximateField)
{
  Scene s = dense_block(1000, 40);
  s.render.k_largest = 8;
  s.render.ambient_resolution = 24;
  FrameSetup frame = prepare_frame(s);
  DeviceAmbientGrid grid(test::runtime(), frame, ambient_options(frame));
  ASSERT_TRUE(grid.built());
  RenderedImage device = render_on_ambient_grid(test::runtime(), frame, grid);
  ReferenceImage host = render_ambient_reference(frame, grid.download());
  size_t mask = 0, depth = 0;
  for (size_t k = 0; k < device.pixels.size(); ++k) {
    const PixelResult &a = device.pixels[k], &e = host.image.pixels[k];
    if (test::is_hit(a) != test::is_hit(e)) ++mask;
    else if (test::is_hit(a) && std::fabs(a.normal_depth.w - e.normal_depth.w) > 1e-3 * frame.median_radius) ++depth;
  }
  EXPECT_GT(device.stats.hits, 400u);
  EXPECT_EQ(device.stats.unresolved, 0u);
  EXPECT_LE(mask, 3u);
  EXPECT_LE(depth, 3u);
  // Through DeviceRenderer: the same image, and the log line names the grid.
  RenderedImage via = DeviceRenderer(test::runtime()).render(frame);
  EXPECT_NE(via.stats.ambient_summary.find("cells over K"), std::string::npos) << via.stats.ambient_summary;
  EXPECT_EQ(std::memcmp(via.pixels.data(), device.pixels.data(), device.pixels.size() * sizeof(PixelResult)), 0);
}

TEST(AmbientField, BadOptionsNameTheKey)
{
  auto error_of = [](const std::string& render, const std::string& mode = "sum") {
    std::string text = R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "field": {"mode": ")" + mode +
                       R"("}, "nodes": [[0, 0, 0, 1]], "render": )" + render + "}";
    try {
      validate_scene(parse_scene(text, "bad.json"));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of(R"({"k_largest": -1})").find("bad.json: render.k_largest"), std::string::npos);
  EXPECT_NE(error_of(R"({"k_largest": 65})").find("render.k_largest"), std::string::npos);
  EXPECT_NE(error_of(R"({"ambient_resolution": 0})").find("render.ambient_resolution"), std::string::npos);
  EXPECT_NE(error_of(R"({"ambient_resolution": 100000})").find("render.ambient_resolution"), std::string::npos);
  EXPECT_NE(error_of(R"({"k_largest": 8})", "ratio").find("not field.mode ratio"), std::string::npos);
  EXPECT_EQ(error_of(R"({"k_largest": 8, "ambient_resolution": 32})"), "no error");
  // A resolution the scene accepts but whose grid is too large for the limits names the key too.
  Scene s = dense_block(8, 8);
  s.render.k_largest = 1;
  s.render.ambient_resolution = 1024;
  FrameSetup frame = prepare_frame(s);
  try {
    ambient_grid_geometry(frame, ambient_options(frame));
    ADD_FAILURE() << "no error for a 1024-cell grid";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("render.ambient_resolution"), std::string::npos) << e.what();
  }
}

TEST(AmbientField, SceneWriterKeepsTheOptions)
{
  Scene s = dense_block(8, 8);
  s.render.k_largest = 12;
  s.render.ambient_resolution = 48;
  Scene back = parse_scene(scene_to_json(s), "round-trip.json");
  EXPECT_EQ(back.render.k_largest, 12);
  EXPECT_EQ(back.render.ambient_resolution, 48);
}

TEST(AmbientField, CommandLineOptionsReachTheRenderAndItsLog)
{
  namespace fs = std::filesystem;
  fs::path dir = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "ambient";
  fs::create_directories(dir);
  Scene s = dense_block(1000, 24);
  write_scene(s, (dir / "dense.json").string());
  std::string base = "render " + (dir / "dense.json").string() + " -o " + (dir / "dense.png").string();
  test::CliRun on = test::run_blobcast_logged(base + " --k-largest 8 --ambient-resolution 16", dir / "on.log");
  EXPECT_EQ(on.exit_code, 0) << on.output;
  EXPECT_NE(on.output.find("ambient grid: 16x"), std::string::npos) << on.output;
  EXPECT_NE(on.output.find("cells over K"), std::string::npos) << on.output;
  test::CliRun off = test::run_blobcast_logged(base + " --k-largest 64", dir / "off.log");
  EXPECT_EQ(off.exit_code, 0) << off.output;
  EXPECT_NE(off.output.find("ambient grid: not needed"), std::string::npos) << off.output;
  test::CliRun bad = test::run_blobcast_logged(base + " --k-largest -2", dir / "bad.log");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("render.k_largest"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace bc
