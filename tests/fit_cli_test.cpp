// `blobcast fit` as a user runs it: bad inputs fail with a message naming the file and the
// cause and a non-zero exit; a good run writes a scene that `blobcast render` renders as it
// is, a report and a comparison image (target | fit | error, labelled).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/png_file.h"
#include "cli_runner.h"
#include "fit/comparison_image.h"
#include "fit_test_meshes.h"
#include "core/error.h"
#include "scene/scene.h"

namespace bc::fit {
namespace {

namespace fs = std::filesystem;

using bc::test::CliRun;

fs::path test_dir()
{
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "fit_cli";
  fs::create_directories(d);
  return d;
}

CliRun run_cli(const std::string& args) { return bc::test::run_blobcast_logged(args, bc::test::test_log(test_dir(), "")); }

std::string write_file(const std::string& name, const std::string& text)
{
  fs::path p = test_dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

void expect_failure(const CliRun& r, const std::string& file, const std::string& cause)
{
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("blobcast: error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(file), std::string::npos) << "the message should name " << file << ":\n" << r.output;
  EXPECT_NE(r.output.find(cause), std::string::npos) << "the message should say '" << cause << "':\n" << r.output;
}

std::string sphere_obj() { return write_file("sphere.obj", test::obj_text(test::icosphere({0, 0, 0}, 1, 3))); }

TEST(FitCli, EmptyMesh)
{
  std::string p = write_file("empty.obj", "# nothing but vertices\nv 0 0 0\nv 1 0 0\n");
  expect_failure(run_cli("fit " + p + " -o " + (test_dir() / "x.json").string() + " --nodes 4"), p, "the mesh is empty");
}

TEST(FitCli, NonManifoldMesh)
{
  std::string p = write_file("fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  expect_failure(run_cli("fit " + p + " -o " + (test_dir() / "x.json").string() + " --nodes 4"), p, "non-manifold mesh");
}

TEST(FitCli, NanVertex)
{
  std::string text = test::obj_text(test::icosphere({0, 0, 0}, 1, 1));
  text.replace(text.find("v ") + 2, 1, "nan ");  // the first vertex's x
  std::string p = write_file("nan.obj", text);
  expect_failure(run_cli("fit " + p + " -o " + (test_dir() / "x.json").string() + " --nodes 4"), p, "vertex 1 is not finite");
}

TEST(FitCli, ZeroNodes)
{
  std::string p = sphere_obj();
  expect_failure(run_cli("fit " + p + " -o " + (test_dir() / "x.json").string() + " --nodes 0"), p, "at least one node");
}

TEST(FitCli, MoreNodesThanEvenRaisedSamplesGive)
{
  std::string p = sphere_obj();
  expect_failure(run_cli("fit " + p + " -o " + (test_dir() / "x.json").string() + " --nodes 5000 --samples 200"), p,
                 "exceeds the");
}

TEST(FitCli, ModeThatCannotBeFitted)
{
  std::string p = sphere_obj();
  expect_failure(run_cli("fit " + p + " -o " + (test_dir() / "x.json").string() + " --nodes 4 --mode sph"), p,
                 "cannot be fitted");
}

TEST(FitCli, MissingFile)
{
  std::string p = (test_dir() / "no_such_mesh.obj").string();
  expect_failure(run_cli("fit " + p + " -o " + (test_dir() / "x.json").string() + " --nodes 4"), p, "no such file");
  EXPECT_FALSE(fs::exists(test_dir() / "x.json"));
}

TEST(FitCli, MissingCentresFile)
{
  std::string p = (test_dir() / "no_such_scene.json").string();
  expect_failure(run_cli("fit " + sphere_obj() + " -o " + (test_dir() / "x.json").string() + " --centres " + p), p,
                 "cannot open");
}

TEST(FitCli, FitWritesSceneReportAndImageAndTheSceneRenders)
{
  std::string p = write_file("capsule.obj", test::obj_text(test::capsule(1.0, 0.4, 32, 8, 16)));
  fs::path scene = test_dir() / "capsule_fit.json", report = test_dir() / "capsule_report.json",
           image = test_dir() / "capsule_comparison.png";
  fs::remove(scene), fs::remove(report), fs::remove(image);
  CliRun r = run_cli("fit " + p + " -o " + scene.string() + " --nodes 8 --samples 1500 --iterations 30 --size 48 --report " +
                     report.string() + " --image " + image.string() + " --metric-grid 60");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("iteration"), std::string::npos) << "progress is printed each iteration:\n" << r.output;
  ASSERT_TRUE(fs::exists(scene));
  ASSERT_TRUE(fs::exists(image));
  nlohmann::json j = nlohmann::json::parse(std::ifstream(report));
  EXPECT_EQ(j["nodes"], 8);
  EXPECT_GT(j["solver"]["iterations"].get<int>(), 0);
  EXPECT_LT(j["error"]["rms_percent_of_diagonal"].get<double>(), 2.0);
  EXPECT_GT(j["error"]["hausdorff_percent_of_diagonal"].get<double>(), 0.0);
  EXPECT_TRUE(j["seconds"].contains("total"));
  Scene s = load_scene(scene.string());
  EXPECT_EQ(s.nodes.size(), 8u);
  CliRun render = run_cli("render " + scene.string() + " -o " + (test_dir() / "capsule_fit.png").string());
  EXPECT_EQ(render.exit_code, 0) << render.output;
  EXPECT_NE(render.output.find("hits"), std::string::npos) << render.output;

  // The written centres seed another fit (--centres), here of the same target.
  CliRun again = run_cli("fit " + p + " -o " + (test_dir() / "capsule_refit.json").string() + " --centres " +
                         scene.string() + " --samples 1500 --iterations 10 --quiet --metric-grid 60");
  EXPECT_EQ(again.exit_code, 0) << again.output;
}

struct Rgb8Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
};

Rgb8Image read_png(const fs::path& path)
{
  PngImage png = read_png_rgba8(path.string());
  Rgb8Image img;
  img.width = png.width;
  img.height = png.height;
  img.rgb.reserve(static_cast<size_t>(img.width) * img.height * 3);
  for (size_t k = 0; k < png.rgba.size(); k += 4) img.rgb.insert(img.rgb.end(), &png.rgba[k], &png.rgba[k + 3]);
  return img;
}

// The error panel's hit pixels (where it differs from the target panel: the same render,
// recoloured): how many, and their mean red minus blue.
struct ErrorPanelColours {
  size_t pixels = 0;
  double red_minus_blue = 0;
};
ErrorPanelColours error_panel_colours(const Rgb8Image& img, const ComparisonLayout& l)
{
  ErrorPanelColours c;
  for (int y = l.panel_y(); y < l.panel_y() + l.panel; ++y)
    for (int x = 0; x < l.panel; ++x) {
      const unsigned char* t = img.at(l.panel_x(0) + x, y);
      const unsigned char* e = img.at(l.panel_x(2) + x, y);
      if (t[0] == e[0] && t[1] == e[1] && t[2] == e[2]) continue;
      ++c.pixels;
      c.red_minus_blue += e[0] - e[2];
    }
  if (c.pixels) c.red_minus_blue /= c.pixels;
  return c;
}

size_t white_pixels(const Rgb8Image& img, int x0, int y0, int w, int h)
{
  size_t n = 0;
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x) n += img.at(x, y)[0] == 255 && img.at(x, y)[1] == 255 && img.at(x, y)[2] == 255;
  return n;
}

TEST(FitCli, ComparisonImageHasLabelledPanelsAndAnErrorPanelThatShowsTheError)
{
  std::string p = write_file("capsule_image.obj", test::obj_text(test::capsule(1.0, 0.4, 32, 8, 16)));
  const int size = 96;
  ComparisonLayout l = comparison_layout(size);
  auto fit_image = [&](const std::string& name, const std::string& options) {
    fs::path image = test_dir() / (name + ".png");
    fs::remove(image);
    CliRun r = run_cli("fit " + p + " -o " + (test_dir() / (name + ".json")).string() + " --samples 1500 --size " +
                       std::to_string(size) + " --metric-grid 60 --quiet --image " + image.string() + " " + options);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read_png(image);
  };
  // Good: 8 nodes, fitted. Poor: 2 nodes, radii as placed, no calibration, no solve.
  Rgb8Image good = fit_image("capsule_good", "--nodes 8 --iterations 40");
  Rgb8Image poor = fit_image("capsule_poor", "--nodes 2 --iterations 0 --calibration-sweeps 0 --radius-scale 0.5");
  for (const Rgb8Image* img : {&good, &poor}) {
    ASSERT_EQ(img->width, 3 * size);
    ASSERT_EQ(img->height, l.height);
    // A title above each panel, the numbers below them.
    for (int k = 0; k < 3; ++k) EXPECT_GT(white_pixels(*img, l.panel_x(k), 0, l.panel, l.title_height), 10u) << "panel " << k;
    EXPECT_GT(white_pixels(*img, 0, l.panel_y() + l.panel, 2 * l.panel, l.footer_height), 100u);
    // The legend runs from blue (no error) to red (the full scale).
    const unsigned char* cold = img->at(l.legend_x + 1, l.legend_y + l.legend_height / 2);
    const unsigned char* hot = img->at(l.legend_x + l.legend_width - 2, l.legend_y + l.legend_height / 2);
    EXPECT_GT(cold[2], cold[0] + 50);
    EXPECT_GT(hot[0], hot[2] + 50);
  }
  ErrorPanelColours g = error_panel_colours(good, l), q = error_panel_colours(poor, l);
  EXPECT_GT(g.pixels, static_cast<size_t>(size * size / 20)) << "the target covers part of the error panel";
  EXPECT_GT(q.pixels, static_cast<size_t>(size * size / 20));
  EXPECT_LT(g.red_minus_blue, 0) << "a good fit is mostly blue";
  EXPECT_GT(q.red_minus_blue, g.red_minus_blue + 60) << "the poor fit's error panel is redder";
}

TEST(FitComparisonImage, ErrorColoursRunFromBlueToRedAndRefuseMismatchedPanels)
{
  glm::vec3 zero = error_colour(0), full = error_colour(1), over = error_colour(5);
  EXPECT_GT(zero.z, zero.x);
  EXPECT_GT(full.x, full.z);
  EXPECT_EQ(over, full) << "clamped at the full scale";
  for (int i = 0; i < 4; ++i) {
    glm::vec3 d = glm::abs(error_colour((i + 1) / 4.0) - error_colour(i / 4.0));
    EXPECT_GT(std::max({d.x, d.y, d.z}), 0.3f) << "each quarter of the scale has a colour of its own, at " << i / 4.0;
  }
  RenderedImage a, b;
  a.width = a.height = 4;
  a.pixels.resize(16);
  b.width = b.height = 5;
  b.pixels.resize(25);
  EXPECT_THROW(comparison_image(a, b, a, {}), Error);
  EXPECT_THROW(error_panel(a, std::vector<double>(3, 0.0), 0.01), Error);
}

}  // namespace
}  // namespace bc::fit
