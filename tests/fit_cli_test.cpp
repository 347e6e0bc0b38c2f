// `blobcast fit` as a user runs it: bad inputs fail with a message naming the file and the
// cause and a non-zero exit; a good run writes a scene that `blobcast render` renders as it
// is, a report and a side-by-side image.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "fit_test_meshes.h"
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

TEST(FitCli, MoreNodesThanInteriorSamples)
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
           image = test_dir() / "capsule_side_by_side.png";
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

}  // namespace
}  // namespace bc::fit
