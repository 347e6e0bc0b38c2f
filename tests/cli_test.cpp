// The blobcast binary as a user runs it: exit codes, messages, and outputs left behind.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bench/tradeoff.h"
#include "io/image_output.h"
#include "cli_runner.h"
#include "test_support.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

CliRun run_cli(const std::string& args, const std::string& env = "")
{
  return run_blobcast_logged(args, test_log(BLOBCAST_TEST_OUTPUT_DIR, "cli_"), env);
}

fs::path temp_dir(const std::string& name)
{
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

const std::string kScene = std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json";

TEST(Cli, RenderWritesPngAndExrWithAllChannels)
{
  fs::path d = temp_dir("cli_render");
  CliRun r = run_cli("render " + kScene + " --width 40 --height 30 -o " + (d / "x.png").string() + " -o " + (d / "x.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("device: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Mrays/s"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(d / "x.png"));
  RenderedImage img = read_exr((d / "x.exr").string());  // checks the channel names too
  ASSERT_EQ(img.width, 40);
  ASSERT_EQ(img.height, 30);
  int hits = 0;
  for (const PixelResult& p : img.pixels) {
    if (p.rgba.w == 1.0f) {
      ++hits;
      EXPECT_GT(p.normal_depth.w, 0.0f);
      EXPECT_NEAR(std::sqrt(p.normal_depth.x * p.normal_depth.x + p.normal_depth.y * p.normal_depth.y +
                            p.normal_depth.z * p.normal_depth.z),
                  1.0, 1e-3);
      EXPECT_TRUE(p.status == BC_STATUS_NEWTON || p.status == BC_STATUS_INTERVAL);
    } else {
      EXPECT_EQ(p.status, unsigned(BC_STATUS_MISS));
    }
  }
  EXPECT_GT(hits, 100);
  for (auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

// render --reference draws the independent judge's picture, --double-reference the double
// render's; both agree with the device's EXR on every pixel the judge decides, to the depth.
TEST(Cli, ReferenceRendersAreTheJudgeAndTheDoubleRender)
{
  fs::path d = temp_dir("cli_reference");
  std::string size = " --width 48 --height 36 -o ";
  CliRun device = run_cli("render " + kScene + size + (d / "device.exr").string());
  CliRun judge = run_cli("render " + kScene + " --reference" + size + (d / "judge.exr").string());
  CliRun twin = run_cli("render " + kScene + " --double-reference" + size + (d / "double.exr").string());
  ASSERT_EQ(device.exit_code, 0) << device.output;
  ASSERT_EQ(judge.exit_code, 0) << judge.output;
  ASSERT_EQ(twin.exit_code, 0) << twin.output;
  EXPECT_NE(judge.output.find("device: independent judge"), std::string::npos) << judge.output;
  EXPECT_NE(twin.output.find("device: double render"), std::string::npos) << twin.output;
  RenderedImage a = read_exr((d / "device.exr").string()), j = read_exr((d / "judge.exr").string()),
                t = read_exr((d / "double.exr").string());
  ASSERT_EQ(a.pixels.size(), j.pixels.size());
  ASSERT_EQ(a.pixels.size(), t.pixels.size());
  size_t hits = 0, disagree = 0;
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    const PixelResult &pa = a.pixels[k], &pj = j.pixels[k];
    bool hit = is_hit(pj);
    hits += hit;
    if (hit) EXPECT_EQ(pj.status, unsigned(BC_STATUS_INTERVAL)) << "pixel " << k;
    if (hit != is_hit(pa) || (hit && std::fabs(pa.normal_depth.w - pj.normal_depth.w) > 1e-4)) ++disagree;
    if (hit != is_hit(t.pixels[k])) ++disagree;
  }
  EXPECT_GT(hits, 300u);
  EXPECT_LE(disagree, 2u) << "of " << a.pixels.size() << " pixels (silhouette pixels within the judge's slack)";
}

TEST(Cli, HelpOnEachCommand)
{
  EXPECT_EQ(run_cli("--help").exit_code, 0);
  CliRun r = run_cli("render --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("--method"), std::string::npos);
  EXPECT_NE(run_cli("frobnicate").exit_code, 0);
  CliRun v = run_cli("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.output, std::string("blobcast ") + BLOBCAST_VERSION + "\n");
}

TEST(Cli, DevicesListsPoCL)
{
  CliRun r = run_cli("devices");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Portable Computing Language"), std::string::npos) << r.output;
}

struct BadRun {
  const char* name;
  std::string args;
  std::string env;
  std::vector<std::string> expected;
};

void PrintTo(const BadRun& b, std::ostream* os) { *os << b.name; }

class CliErrors : public ::testing::TestWithParam<BadRun> {};

TEST_P(CliErrors, NonZeroExitClearMessageNoOutput)
{
  fs::path d = temp_dir(std::string("cli_err_") + GetParam().name);
  fs::path bad = d / "bad.json";
  write_file(bad, "{\"camera\": {\"position\": [0,0,5], \"look_at\": [0,0,0]}, \"nodes\": [[0,0,0,1,2,3]]}");
  std::string args = GetParam().args;
  for (auto [key, value] : {std::pair<std::string, std::string>{"@BAD", bad.string()}, {"@OUT", (d / "out.png").string()}, {"@DIR", d.string()}})
    for (size_t pos; (pos = args.find(key)) != std::string::npos;) args.replace(pos, key.size(), value);
  std::string env = GetParam().env;
  for (size_t pos; (pos = env.find("@DIR")) != std::string::npos;) env.replace(pos, 4, d.string());
  CliRun r = run_cli(args, env);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("error:"), std::string::npos) << r.output;
  for (const std::string& s : GetParam().expected) EXPECT_NE(r.output.find(s), std::string::npos) << "'" << s << "' not in:\n" << r.output;
  EXPECT_FALSE(fs::exists(d / "out.png")) << "an output was left behind";
  for (auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, CliErrors,
    ::testing::Values(
        BadRun{"MissingScene", "render @DIR/none.json -o @OUT", "", {"none.json", "cannot open"}},
        BadRun{"BadNode", "render @BAD -o @OUT", "", {"bad.json", "nodes[0]"}},
        BadRun{"NoOutput", "render " + kScene, "", {"no output"}},
        BadRun{"BadExtension", "render " + kScene + " --width 8 --height 8 -o @OUT -o @DIR/out.xyzzy", "",
               {"out.xyzzy", "unsupported output format '.xyzzy'"}},
        BadRun{"NoExtension", "render " + kScene + " --width 8 --height 8 -o @DIR/out", "", {"out: no extension"}},
        BadRun{"UnwritableFolder", "render " + kScene + " --width 8 --height 8 -o /proc/blobcast_cli.png", "",
               {"/proc/blobcast_cli.png: ", "cannot create"}},
        BadRun{"OutputFolderIsAFile", "render " + kScene + " --width 8 --height 8 -o @BAD/out.png", "",
               {"bad.json' is not a folder"}},
        BadRun{"BadExrCompression", "render " + kScene + " --exr-compression lzw -o @OUT", "",
               {"--exr-compression: 'lzw' is not an EXR compression", "zips"}},
        BadRun{"MissingFolder", "render " + kScene + " --width 8 --height 8 -o @DIR/no/such/out.png", "", {"does not exist"}},
        BadRun{"BadWidth", "render " + kScene + " --width -3 -o @OUT", "", {"camera.width", "outside"}},
        BadRun{"TwinsOfPoly6", "bench twins " + kScene + " --out @DIR/twin", "",
               {"POV-Ray's blob matches only kernel blob in mode sum", "poly6"}},
        BadRun{"TwinsWithoutScene", "bench twins --out @DIR/twin", "", {"give either a scene file or --dense N"}},
        BadRun{"TwinsWithoutOut", "bench twins --dense 10", "", {"give --out PREFIX"}},
        BadRun{"BadMethod", "render " + kScene + " --method bisect -o @OUT", "", {"--method", "unknown method"}},
        BadRun{"NotANumber", "render " + kScene + " --tile x -o @OUT", "", {"--tile", "not an integer"}},
        BadRun{"NoSuchDevice", "render " + kScene + " --device 99 -o @OUT", "", {"device selector '99'", "no such device", "on the command line: device selector: --device"}},
        // No OpenCL platform at all: the ICD loader finds no vendor files.
        BadRun{"NoPlatform", "render " + kScene + " -o @OUT", "OCL_ICD_VENDORS=@DIR", {"no OpenCL platform", "pocl-opencl-icd"}},
        // A kernel that does not compile: the full build log is reported.
        BadRun{"KernelBuildFailure", "render " + kScene + " --width 8 --height 8 -o @OUT",
               "BLOBCAST_KERNEL_DIR=" + std::string(BLOBCAST_SOURCE_DIR) + "/tests/data/broken_kernel BLOBCAST_CACHE_DIR=@DIR",
               {"clBuildProgram failed", "CL_BUILD_PROGRAM_FAILURE", "build log", "render_tiles.cl"}}),
    [](const ::testing::TestParamInfo<BadRun>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace bc::test

namespace bc::test {
namespace {

TEST(Cli, BenchTradeoffWritesCsvAndPlot)
{
  fs::path d = temp_dir("cli_bench");
  CliRun r = run_cli("bench tradeoff " + kScene + " --width 24 --height 24 --repeats 1 --csv " + (d / "t.csv").string() +
                     " --plot " + (d / "t.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("cost of certainty"), std::string::npos) << r.output;
  std::ifstream csv(d / "t.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("scene,method,newton_tolerance,max_iterations,tile,hit_tolerance,ms_per_frame", 0), 0u) << header;
  size_t rows = 0, certified_wrong = 0;
  while (std::getline(csv, line)) {
    ++rows;
    // wrong_pixels is column 12; newton+interval rows must have none on the default scene
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 27u) << line;  // ... normal_max_deg, then the ambient grid's 5 columns
    if (cells[1] == "newton+interval") certified_wrong += std::stoul(cells[11]);
  }
  EXPECT_EQ(rows, default_tradeoff_settings().size());
  EXPECT_EQ(certified_wrong, 0u);
  EXPECT_TRUE(fs::exists(d / "t.png"));
}

}  // namespace
}  // namespace bc::test
