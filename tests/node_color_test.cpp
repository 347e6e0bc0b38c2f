// Per-node colour (BC_FEATURE_NODE_COLOR; issue 5's colouring by velocity): the surface colour
// is the field-weighted blend of the nodes' colours, the same on the device and the host
// reference; speeds go through the colormap; a particle file without velocity is an error
// naming it.
#include <filesystem>
#include <fstream>
#include <random>

#include "cli_runner.h"
#include "render/node_colors.h"
#include "test_support.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

float4 rgb(double r, double g, double b) { return {float(r), float(g), float(b), 1.0f}; }

// Two equal nodes either side of the view axis: on the mid-plane their kernels are equal, so
// the surface there has the mean colour, and it shades exactly like a material of that colour.
TEST(NodeColor, TwoNodesBlendAtTheMidPlane)
{
  Scene s = basic_scene(BC_KERNEL_BLOB, BC_MODE_SUM, 0.5, 65, 4.0, 40);
  s.nodes = {{{-0.45, 0, 0}, 1, 1}, {{0.45, 0, 0}, 1, 1}};
  FrameSetup coloured = prepare_frame(s, Binning::Device);
  coloured.node_colors = {rgb(1, 0, 0), rgb(0, 0, 1)};
  s.material.color = {0.5, 0, 0.5};
  FrameSetup plain = prepare_frame(s, Binning::Device);
  DeviceRenderer renderer(runtime());
  RenderedImage c = renderer.render(coloured);
  EXPECT_NE(renderer.build_options().find("BC_FEATURE_NODE_COLOR"), std::string::npos);
  RenderedImage m = renderer.render(plain);
  EXPECT_EQ(renderer.build_options().find("BC_FEATURE_NODE_COLOR"), std::string::npos) << "only in the coloured variant";
  const size_t centre = 32 * 65 + 32;
  ASSERT_TRUE(is_hit(c.pixels[centre]));
  const float4 &a = c.pixels[centre].rgba, &b = m.pixels[centre].rgba;
  EXPECT_NEAR(a.x, b.x, 1e-5);
  EXPECT_NEAR(a.y, b.y, 1e-5);
  EXPECT_NEAR(a.z, b.z, 1e-5);
  EXPECT_GT(a.x, 0.05f) << "the blend is lit";
  // Off the mid-plane the nearer node dominates: red to the left, blue to the right.
  const float4 &left = c.pixels[32 * 65 + 12].rgba, &right = c.pixels[32 * 65 + 52].rgba;
  ASSERT_TRUE(is_hit(c.pixels[32 * 65 + 12]) && is_hit(c.pixels[32 * 65 + 52]));
  EXPECT_GT(left.x, 3 * left.z);
  EXPECT_GT(right.z, 3 * right.x);
  // The host reference (double) gives the same blend at the centre.
  ReferenceImage ref = render_reference(coloured, Precision::Double, false);
  EXPECT_NEAR(ref.image.pixels[centre].rgba.x, a.x, 1e-4);
  EXPECT_NEAR(ref.image.pixels[centre].rgba.z, a.z, 1e-4);
}

TEST(NodeColor, DeviceMatchesHostReference)
{
  for (int mode : {BC_MODE_SUM, BC_MODE_RATIO}) {
    Scene s = basic_scene(BC_KERNEL_CUBIC, mode, 0.5, 80, 9.0, 40);
    s.camera.position = {1.5, 2.0, 8.5};
    std::mt19937 rng(77u + mode);
    std::uniform_real_distribution<double> pos(-2.2, 2.2), rad(0.5, 1.1), u(0, 1);
    for (int n = 0; n < 40; ++n) {
      s.nodes.push_back({{pos(rng), pos(rng), pos(rng)}, rad(rng), 1.0});
      s.node_velocity.push_back({u(rng), u(rng), u(rng)});
    }
    s.material.color_by = "velocity";
    FrameSetup frame = prepare_frame(s);
    ASSERT_EQ(frame.node_colors.size(), s.nodes.size());
    RenderedImage dev = DeviceRenderer(runtime()).render(frame);
    ReferenceImage host = render_reference(frame, Precision::Float, false);
    ASSERT_GT(dev.stats.hits, dev.pixels.size() / 10);
    int far = 0;
    double worst = 0;
    for (size_t k = 0; k < dev.pixels.size(); ++k) {
      if (is_hit(dev.pixels[k]) != is_hit(host.image.pixels[k])) {
        ++far;
        continue;
      }
      const float4 &a = dev.pixels[k].rgba, &b = host.image.pixels[k].rgba;
      double d = std::max({std::fabs(a.x - b.x), std::fabs(a.y - b.y), std::fabs(a.z - b.z)});
      worst = std::max(worst, d);
      far += d > 1e-4;
    }
    EXPECT_LE(far, 2) << mode_name(mode) << ": worst colour difference " << worst;
  }
}

TEST(NodeColor, SpeedsGoThroughTheColormap)
{
  Scene s = basic_scene(BC_KERNEL_BLOB, BC_MODE_SUM, 0.5, 16);
  s.nodes = {{{0, 0, 0}, 1, 1}, {{1, 0, 0}, 1, 1}, {{2, 0, 0}, 1, 1}};
  s.node_velocity = {{0, 1, 0}, {0, 0, 3}, {4, 0, 3}};  // speeds 1, 3, 5
  s.material.color_by = "velocity";
  PageAlignedVector<float4> c = node_colors(s);
  ASSERT_EQ(c.size(), 3u);
  glm::dvec3 lo = colormap_linear("viridis", 0), mid = colormap_linear("viridis", 0.5), hi = colormap_linear("viridis", 1);
  EXPECT_NEAR(c[0].x, lo.x, 1e-6);
  EXPECT_NEAR(c[1].y, mid.y, 1e-6);
  EXPECT_NEAR(c[2].z, hi.z, 1e-6);
  EXPECT_GT(hi.x, 10 * lo.x) << "viridis ends yellow";
  s.material.color_range = std::make_pair(0.0, 10.0);
  s.material.colormap = "gray";
  c = node_colors(s);
  glm::dvec3 g = colormap_linear("gray", 0.3);
  EXPECT_NEAR(c[1].x, g.x, 1e-6);
  s.material.color_by.clear();
  EXPECT_TRUE(node_colors(s).empty()) << "a scene that does not ask pays nothing";
}

void write_text(const fs::path& p, const std::string& text)
{
  std::ofstream out(p, std::ios::binary);
  out << text;
}

TEST(NodeColor, CliColoursByVelocityAndNamesAFileWithout)
{
  fs::path dir = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "node_color";
  fs::create_directories(dir);
  fs::path with = dir / "with_velocity.csv", without = dir / "without_velocity.csv";
  write_text(with, "x,y,z,vx,vy,vz\n0,0,0,0,0,0\n0.6,0,0,1,0,0\n0,0.6,0,0,2,0\n");
  write_text(without, "x,y,z\n0,0,0\n0.6,0,0\n");
  CliRun bad = run_blobcast_logged("render --particles " + without.string() +
                                       " --radius 0.5 --width 24 --height 24 --color-by velocity -o " +
                                       (dir / "bad.png").string(),
                                   dir / "bad.log");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find(without.string()), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("velocity"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad.png"));

  CliRun good = run_blobcast_logged("render --particles " + with.string() +
                                        " --radius 0.5 --width 24 --height 24 --color-by velocity --color-range 0,2 -o " +
                                        (dir / "good.png").string(),
                                    dir / "good.log");
  EXPECT_EQ(good.exit_code, 0) << good.output;
  EXPECT_NE(good.output.find("BC_FEATURE_NODE_COLOR"), std::string::npos) << good.output;
  EXPECT_TRUE(fs::exists(dir / "good.png"));

  CliRun range = run_blobcast_logged("render --particles " + with.string() + " --radius 0.5 --color-range 2,1 -o " +
                                         (dir / "range.png").string(),
                                     dir / "range.log");
  EXPECT_EQ(range.exit_code, 2);  // a usage error
  EXPECT_NE(range.output.find("--color-range"), std::string::npos) << range.output;
}

TEST(NodeColor, SceneKeysAreChecked)
{
  auto parse = [](const std::string& material) {
    return parse_scene(R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "nodes": [[0, 0, 0, 1, 1]], "material": )" + material + "}",
                       "colour.json");
  };
  Scene ok = parse(R"({"color_by": "velocity", "color_range": [0, 2], "colormap": "gray"})");
  EXPECT_EQ(ok.material.color_by, "velocity");
  ASSERT_TRUE(ok.material.color_range.has_value());
  EXPECT_EQ(ok.material.color_range->second, 2.0);
  try {
    prepare_frame(ok);
    ADD_FAILURE() << "inline nodes have no velocity";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("colour.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse(R"({"color_by": "speed"})"), Error);
  EXPECT_THROW(parse(R"({"color_range": [2, 1]})"), Error);
  EXPECT_THROW(parse(R"({"colormap": "jet"})"), Error);
}

}  // namespace
}  // namespace bc::test
