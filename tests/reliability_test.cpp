// Reliability (docs/reliability.md): the fuzz regressions and seeds replayed in every build,
// bit-identical renders, the OpenCL fault paths (a failed allocation, device memory limits),
// and the banded kernel dispatch.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_runner.h"
#include "fuzz/fuzz_targets.h"
#include "test_support.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = BLOBCAST_SOURCE_DIR;

std::string read_bytes(const fs::path& p)
{
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path fresh_dir(const std::string& name)
{
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "reliability" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using CliOutcome = CliRun;

CliOutcome run_blobcast(const fs::path& dir, const std::string& args, const std::string& env = "")
{
  return run_blobcast_logged(args, dir / "blobcast.log", env);
}

// ---- fuzzing: every regression input and every seed, through the same entry as libFuzzer ----

TEST(FuzzRegressions, EveryRegressionAndSeedInputPasses)
{
  size_t inputs = 0, regressions = 0;
  for (const fuzz::Target& t : fuzz::targets()) {
    for (const char* folder : {"regressions", "corpus"}) {
      fs::path dir = kSource / "tests" / "fuzz" / folder / t.name;
      if (!fs::is_directory(dir)) {
        EXPECT_STRNE(folder, "corpus") << "no seed corpus for " << t.name << ": " << dir;
        continue;
      }
      for (const auto& e : fs::directory_iterator(dir)) {
        if (!e.is_regular_file() || e.path().filename().string().rfind("README", 0) == 0) continue;
        SCOPED_TRACE(e.path().string());
        std::string finding;
        try {
          finding = fuzz::run_one(t, read_bytes(e.path()));
        } catch (const std::exception& ex) {
          finding = std::string("an exception that is not bc::Error escaped: ") + ex.what();
        }
        EXPECT_EQ(finding, "") << t.name << ": " << e.path();
        ++inputs;
        regressions += std::string(folder) == "regressions";
      }
    }
  }
  std::printf("replayed %zu inputs, %zu of them regressions\n", inputs, regressions);
  EXPECT_GE(inputs, fuzz::targets().size());
}

// The seeds are valid files: each parses (a seed that fails teaches the fuzzer little).
TEST(FuzzRegressions, SeedCorpusParses)
{
  for (const fuzz::Target& t : fuzz::targets()) {
    fs::path dir = kSource / "tests" / "fuzz" / "corpus" / t.name;
    for (const auto& e : fs::directory_iterator(dir)) {
      std::string message;
      EXPECT_EQ(fuzz::run_one(t, read_bytes(e.path()), &message), "") << e.path();
      if (std::string(t.name) == "scene" && e.path().filename() == "nodes_file.json") continue;  // no lattice.csv here
      EXPECT_EQ(message, "") << e.path() << " is a seed but does not parse";
    }
  }
}

// ---- determinism ------------------------------------------------------------------------------

// The same scene rendered twice on the device, through the command line, gives the same bytes.
TEST(Determinism, SameSceneTwiceGivesBitIdenticalExr)
{
  fs::path d = fresh_dir("determinism");
  for (const char* scene : {"default.json", "cluster_1000.json"}) {
    SCOPED_TRACE(scene);
    std::string files[2];
    for (int k = 0; k < 2; ++k) {
      fs::path exr = d / (std::string(scene) + "." + std::to_string(k) + ".exr");
      CliOutcome r = run_blobcast(d, "render " + (kSource / "data" / scene).string() + " --width 96 --height 80 --tile 8 -o " +
                                  exr.string());
      ASSERT_EQ(r.exit_code, 0) << r.output;
      EXPECT_NE(r.output.find("device: "), std::string::npos) << r.output;
      EXPECT_EQ(r.output.find("host reference"), std::string::npos) << "must render on the device:\n" << r.output;
      files[k] = read_bytes(exr);
    }
    ASSERT_GT(files[0].size(), 96u * 80u);
    EXPECT_TRUE(files[0] == files[1]) << "two renders of " << scene << " differ (" << files[0].size() << " and "
                                      << files[1].size() << " bytes)";
  }
}

// ---- OpenCL fault paths -----------------------------------------------------------------------
// (No platform and a failed kernel build: tests/cli_test.cpp, NoPlatform and KernelBuildFailure.)

struct Fault {
  const char* name;
  std::string scene_args;  // after "render"
  std::string env;         // BLOBCAST_FAULT_INJECT=...
  std::vector<std::string> expected;
};

void PrintTo(const Fault& f, std::ostream* os) { *os << f.name; }

class FaultPaths : public ::testing::TestWithParam<Fault> {};

// 64 nodes that each cover the whole 64 x 64 image: 64 tiles of 8 x 8 with 64 nodes in each list.
std::string covering_scene()
{
  std::string nodes;
  for (int i = 0; i < 64; ++i) nodes += std::string(i ? ", " : "") + "[" + std::to_string(0.01 * i) + ", 0, 0, 4]";
  return R"({"camera": {"position": [0, 0, 6], "look_at": [0, 0, 0], "width": 64, "height": 64}, "render": {"tile": 8},
             "nodes": [)" + nodes + "]}";
}

TEST_P(FaultPaths, CleanExitNamingTheCallOrLimit)
{
  const Fault& f = GetParam();
  fs::path d = fresh_dir(std::string("fault_") + f.name);
  std::ofstream(d / "covering.json") << covering_scene();
  std::string args = f.scene_args;
  for (size_t pos; (pos = args.find("@DIR")) != std::string::npos;) args.replace(pos, 4, d.string());
  fs::path out = d / "out.png";
  CliOutcome r = run_blobcast(d, "render " + args + " -o " + out.string(), f.env);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("blobcast: error: "), std::string::npos) << r.output;
  for (const std::string& s : f.expected) EXPECT_NE(r.output.find(s), std::string::npos) << "'" << s << "' not in:\n" << r.output;
  EXPECT_FALSE(fs::exists(out)) << "an output was left behind";
  for (const char* report : {"AddressSanitizer", "LeakSanitizer", "runtime error:", "terminate called"})
    EXPECT_EQ(r.output.find(report), std::string::npos) << r.output;
}

const std::string kCluster = (kSource / "data" / "cluster_1000.json").string();

INSTANTIATE_TEST_SUITE_P(
    Device, FaultPaths,
    ::testing::Values(
        // clCreateBuffer itself fails (asked for more than CL_DEVICE_MAX_MEM_ALLOC_SIZE).
        Fault{"AllocationFails", kCluster + " --width 32 --height 32", "BLOBCAST_FAULT_INJECT=alloc",
              {"OpenCL: clCreateBuffer for render parameters", "failed with CL_INVALID_BUFFER_SIZE (-61)"}},
        // 1000 nodes of 32 bytes on a device that allows 16 kB per buffer.
        Fault{"NodesExceedMaxAlloc", kCluster + " --width 32 --height 32", "BLOBCAST_FAULT_INJECT=max-alloc=16384",
              {"OpenCL: nodes: 32000 bytes exceed the device's CL_DEVICE_MAX_MEM_ALLOC_SIZE of 16384 bytes",
               "use fewer nodes"}},
        // 64 tiles x 64 nodes x 4 bytes of tile lists on a device that allows 8 kB per buffer.
        Fault{"TileListsExceedMaxAlloc", "@DIR/covering.json", "BLOBCAST_FAULT_INJECT=max-alloc=8192",
              {"OpenCL: tile node lists: 16384 bytes exceed the device's CL_DEVICE_MAX_MEM_ALLOC_SIZE of 8192 bytes",
               "use a larger tile (render.tile)", "render.tile: --tile)"}},
        // Each buffer fits, but not all of them: CL_DEVICE_GLOBAL_MEM_SIZE.
        Fault{"FrameExceedsGlobalMemory", "@DIR/covering.json", "BLOBCAST_FAULT_INJECT=global-mem=12000",
              {"OpenCL: tile node lists: this frame's buffers need", "CL_DEVICE_GLOBAL_MEM_SIZE of 12000 bytes",
               "use a larger tile"}},
        // With an EXR among the outputs the render keeps its 48-byte PixelResults.
        Fault{"PixelsExceedMaxAlloc", kCluster + " --width 600 --height 500 -o @DIR/out.exr",
              "BLOBCAST_FAULT_INJECT=max-alloc=1000000",
              {"OpenCL: pixel results:", "CL_DEVICE_MAX_MEM_ALLOC_SIZE of 1000000 bytes", "render a smaller image"}},
        // PNG only: the image-only variant's buffers, the 8-bit image first.
        Fault{"ImageExceedsMaxAlloc", kCluster + " --width 600 --height 500", "BLOBCAST_FAULT_INJECT=max-alloc=1000000",
              {"OpenCL: 8-bit RGBA image: 1200000 bytes exceed", "CL_DEVICE_MAX_MEM_ALLOC_SIZE of 1000000 bytes",
               "render a smaller image"}},
        Fault{"RayRecordsExceedMaxAlloc", kCluster + " --width 600 --height 500", "BLOBCAST_FAULT_INJECT=max-alloc=2000000",
              {"OpenCL: ray records: 4800000 bytes exceed", "render a smaller image"}},
        Fault{"UnknownFault", kCluster + " --width 8 --height 8", "BLOBCAST_FAULT_INJECT=disk", {"BLOBCAST_FAULT_INJECT: unknown fault 'disk'"}}),
    [](const ::testing::TestParamInfo<Fault>& info) { return std::string(info.param.name); });

// ---- banded dispatch ----------------------------------------------------------------------------

// The renderer launches the kernel in bands of kTileRowsPerDispatch (8) tile rows, each band a
// short launch (GPU watchdogs). 75 tile rows of 2 pixels: 10 bands, the last one 3 tile rows.
// Every band must be rendered: the device image matches the reference in every band.
TEST(BandedDispatch, EveryBandOfTileRowsIsRendered)
{
  Scene s = basic_scene(BC_KERNEL_POLY6, BC_MODE_SUM, 0.5, 64, 8, 40);
  s.camera.width = 40;
  s.camera.height = 150;
  s.camera.fov_y = 60;
  s.render.tile_size = 2;
  for (int k = 0; k < 24; ++k) s.nodes.push_back({{0.4 * std::sin(k), -4.6 + 0.4 * k, 0}, 0.7, 1});
  FrameSetup fs = prepare_frame(s);
  ASSERT_EQ(fs.params.tiles_y, 75);
  RenderedImage dev = render_device(s);
  ReferenceImage ref = render_reference(fs, Precision::Float, false);
  const int band_rows = 8 * 2;  // pixel rows per band
  for (int band = 0; band * band_rows < s.camera.height; ++band) {
    size_t hits = 0, same = 0, pixels = 0;
    for (int j = band * band_rows; j < std::min(s.camera.height, (band + 1) * band_rows); ++j)
      for (int i = 0; i < s.camera.width; ++i) {
        const PixelResult &a = dev.pixels[j * s.camera.width + i], &b = ref.image.pixels[j * s.camera.width + i];
        hits += is_hit(a);
        same += a.status == b.status;
        ++pixels;
      }
    EXPECT_GT(hits, 0u) << "band " << band << " has no hits";
    EXPECT_LT(hits, pixels) << "band " << band << " has only hits";
    EXPECT_GE(same, pixels * 98 / 100) << "band " << band << ": " << same << " of " << pixels << " statuses match the reference";
  }
}

}  // namespace
}  // namespace bc::test
