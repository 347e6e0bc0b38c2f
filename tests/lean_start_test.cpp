// Lean start: the `blobcast` executable links only what render, devices and sim use; fit, view,
// bench and the image formats besides PNG come from modules loaded on demand
// (core/module_loader.h). Checked on the real binary: its shared-library closure (ldd), the
// libraries a run actually loads (LD_DEBUG=files), and the error when a module is missing.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cli_runner.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

const std::string kScene = std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json";
const fs::path kBinFolder = fs::path(BLOBCAST_BINARY).parent_path();
// Libraries of the heavy dependencies, as their file names begin.
// (Debian's Ceres is a static library: its shared dependencies, glog and SuiteSparse, stand for it.)
const char* kHeavy[] = {"libOpenImageIO", "libceres", "libglog", "libcholmod", "libglfw", "libGL.", "libGLX",
                        "libopencv", "libavcodec"};

fs::path temp_dir(const std::string& name)
{
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> heavy_libraries_in(const std::string& text)
{
  std::vector<std::string> found;
  for (const char* h : kHeavy)
    if (text.find(h) != std::string::npos) found.push_back(h);
  return found;
}

TEST(LeanStart, ExecutableLinksNoHeavyLibrary)
{
  fs::path d = temp_dir("lean_start_ldd");
  CliRun exe = run_logged("ldd " + std::string(BLOBCAST_BINARY), d / "blobcast.ldd");
  ASSERT_EQ(exe.exit_code, 0) << exe.output;
  ASSERT_NE(exe.output.find("libOpenCL"), std::string::npos) << exe.output;
  EXPECT_EQ(heavy_libraries_in(exe.output), std::vector<std::string>{}) << exe.output;
  EXPECT_EQ(exe.output.find("libOpenEXR"), std::string::npos) << "OpenEXR belongs to blobcast-exr.so:\n" << exe.output;
  size_t libraries = 0;
  for (char c : exe.output) libraries += c == '\n';
  std::printf("blobcast links %zu shared libraries (ldd lines)\n", libraries);
  // The same search finds them in the modules that hold them.
  struct Module {
    const char* file;
    const char* library;
  };
  for (Module m : {Module{"blobcast-oiio.so", "libOpenImageIO"}, Module{"blobcast-bench.so", "libOpenImageIO"},
                   Module{"blobcast-fit.so", "libcholmod"}, Module{"blobcast-view.so", "libglfw"},
                   Module{"blobcast-exr.so", "libOpenEXR"}}) {
    CliRun r = run_logged("ldd " + (kBinFolder / m.file).string(), d / (std::string(m.file) + ".ldd"));
    ASSERT_EQ(r.exit_code, 0) << m.file << ": " << r.output;
    EXPECT_NE(r.output.find(m.library), std::string::npos) << m.file << ":\n" << r.output;
  }
}

// What a run loads, dlopen included: a PNG + EXR render none of the heavy libraries; a TIFF output
// OpenImageIO, then and only then.
TEST(LeanStart, RenderLoadsOpenImageIOOnlyForOtherFormats)
{
  fs::path d = temp_dir("lean_start_loads");
  std::string render = "render " + kScene + " --width 16 --height 16 -o " + (d / "x.png").string() + " -o " +
                       (d / "x.exr").string();
  CliRun lean = run_blobcast_logged(render, d / "lean.log", "LD_DEBUG=files");
  ASSERT_EQ(lean.exit_code, 0) << lean.output;
  ASSERT_NE(lean.output.find("libpng16"), std::string::npos) << "LD_DEBUG=files lists no loads:\n" << lean.output;
  EXPECT_EQ(heavy_libraries_in(lean.output), std::vector<std::string>{});
  CliRun tiff = run_blobcast_logged(render + " -o " + (d / "x.tif").string(), d / "tiff.log", "LD_DEBUG=files");
  ASSERT_EQ(tiff.exit_code, 0) << tiff.output;
  EXPECT_NE(tiff.output.find("blobcast-oiio.so"), std::string::npos);
  EXPECT_NE(tiff.output.find("libOpenImageIO"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "x.tif"));
  CliRun devices = run_blobcast_logged("devices", d / "devices.log", "LD_DEBUG=files");
  ASSERT_EQ(devices.exit_code, 0) << devices.output;
  EXPECT_EQ(heavy_libraries_in(devices.output), std::vector<std::string>{});
}

// OpenEXR's four libraries cost every start 3 ms: a PNG render never loads them, an EXR render
// loads them through blobcast-exr.so.
TEST(LeanStart, RenderLoadsOpenExrOnlyForExr)
{
  fs::path d = temp_dir("lean_start_exr");
  std::string render = "render " + kScene + " --width 16 --height 16 -o ";
  CliRun png = run_blobcast_logged(render + (d / "x.png").string(), d / "png.log", "LD_DEBUG=files");
  ASSERT_EQ(png.exit_code, 0) << png.output;
  ASSERT_NE(png.output.find("libpng16"), std::string::npos) << "LD_DEBUG=files lists no loads:\n" << png.output;
  EXPECT_EQ(png.output.find("libOpenEXR"), std::string::npos) << png.output;
  EXPECT_EQ(png.output.find("blobcast-exr.so"), std::string::npos) << png.output;
  CliRun exr = run_blobcast_logged(render + (d / "x.exr").string(), d / "exr.log", "LD_DEBUG=files");
  ASSERT_EQ(exr.exit_code, 0) << exr.output;
  EXPECT_NE(exr.output.find("blobcast-exr.so"), std::string::npos) << exr.output;
  EXPECT_NE(exr.output.find("libOpenEXR"), std::string::npos) << exr.output;
  EXPECT_TRUE(fs::exists(d / "x.exr"));
}

TEST(LeanStart, EachModuleCommandStarts)
{
  fs::path d = temp_dir("lean_start_modules");
  for (const char* command : {"fit", "view", "bench"}) {
    CliRun r = run_blobcast_logged(std::string(command) + " --help", d / (std::string(command) + ".log"));
    EXPECT_EQ(r.exit_code, 0) << command << ": " << r.output;
    EXPECT_NE(r.output.find(std::string("usage: blobcast ") + command), std::string::npos) << r.output;
  }
}

// The executable alone in a folder: the commands and outputs that need a module say which, where
// it was looked for, and exit non-zero; render to PNG and devices work without any.
TEST(LeanStart, MissingModuleIsAClearError)
{
  fs::path d = temp_dir("lean_start_alone");
  fs::copy_file(BLOBCAST_BINARY, d / "blobcast");
  const std::string exe = (d / "blobcast").string();
  CliRun fit = run_logged(exe + " fit --help", d / "fit.log");
  EXPECT_NE(fit.exit_code, 0) << fit.output;
  EXPECT_NE(fit.output.find("blobcast fit: the module blobcast-fit.so is missing (looked for " + (d / "blobcast-fit.so").string()),
            std::string::npos) << fit.output;
  EXPECT_NE(fit.output.find("lib/blobcast/blobcast-fit.so"), std::string::npos) << fit.output;
  CliRun tif = run_logged(exe + " render " + kScene + " --width 8 --height 8 -o " + (d / "x.tif").string(), d / "tif.log");
  EXPECT_NE(tif.exit_code, 0) << tif.output;
  EXPECT_NE(tif.output.find("the module blobcast-oiio.so is missing"), std::string::npos) << tif.output;
  EXPECT_EQ(tif.output.find("rendered in"), std::string::npos) << "the output was checked only after the render";
  EXPECT_FALSE(fs::exists(d / "x.tif"));
  CliRun exr = run_logged(exe + " render " + kScene + " --width 8 --height 8 -o " + (d / "x.exr").string(), d / "exr.log");
  EXPECT_NE(exr.exit_code, 0) << exr.output;
  EXPECT_NE(exr.output.find("EXR images (OpenEXR): the module blobcast-exr.so is missing"), std::string::npos)
      << exr.output;
  EXPECT_EQ(exr.output.find("rendered in"), std::string::npos) << "the output was checked only after the render";
  EXPECT_FALSE(fs::exists(d / "x.exr"));
  CliRun png = run_logged(exe + " render " + kScene + " --width 8 --height 8 -o " + (d / "x.png").string(), d / "png.log");
  EXPECT_EQ(png.exit_code, 0) << png.output;
  EXPECT_TRUE(fs::exists(d / "x.png"));
  // A file that is not a loadable module: dlopen's own message.
  std::ofstream(d / "blobcast-view.so") << "not an ELF file";
  CliRun view = run_logged(exe + " view --help", d / "view.log");
  EXPECT_NE(view.exit_code, 0) << view.output;
  EXPECT_NE(view.output.find("cannot load the module " + (d / "blobcast-view.so").string()), std::string::npos)
      << view.output;
}

}  // namespace
}  // namespace bc::test
