// `blobcast view` as a user runs it without a desktop: the real binary under xvfb-run (a
// virtual X server) with Mesa's llvmpipe for OpenGL and PoCL for the kernels. Small windows
// and few frames keep each run short. Skipped, with a message, only when xvfb-run is absent
// (scripts/install-deps.sh installs it, so CI runs these).

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "cli_runner.h"
#include "io/png_file.h"
#include "scene/scene.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

const std::string kScene = std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json";
// A 24-bit screen: GLX needs a true-colour visual (xvfb-run's default is 8-bit in old versions).
// An auth file of our own (-f): without one xvfb-run makes a temporary folder and, when the
// command exits within a fraction of a second, sometimes fails to remove it and exits 5 in place
// of the command's status. One file serves: the tests hold one X server at a time (RESOURCE_LOCK).
const std::string kXvfb =
    "xvfb-run -a -f '" + std::string(BLOBCAST_TEST_OUTPUT_DIR) + "/xvfb-auth' -s '-screen 0 640x480x24'";

bool have_xvfb() { return std::system("command -v xvfb-run > /dev/null 2>&1") == 0; }

#define REQUIRE_XVFB()                                                                                    \
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed (apt-get install xvfb xauth, or "          \
                                    "scripts/install-deps.sh): the window tests need a virtual X server"

fs::path temp_dir(const std::string& name)
{
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

CliRun run_view(const std::string& args) { return run_blobcast_logged("view " + args, test_log(BLOBCAST_TEST_OUTPUT_DIR, "view_"), kXvfb); }

CliRun run_plain(const std::string& args, const std::string& env = "")
{
  return run_blobcast_logged(args, test_log(BLOBCAST_TEST_OUTPUT_DIR, "view_plain_"), env);
}

struct Rgba8 {
  int width = 0, height = 0;
  std::vector<unsigned char> px;
  const unsigned char* at(int i, int j) const { return &px[(static_cast<size_t>(j) * width + i) * 4]; }
};

Rgba8 read_png(const fs::path& path)
{
  PngImage png = read_png_rgba8(path.string());  // RGB (opaque) or RGBA, as RGBA
  return {png.width, png.height, std::move(png.rgba)};
}

struct Difference {
  size_t pixels = 0, beyond_one = 0;  // pixels with a channel more than 1/255 off
  int max_channel = 0;
};

Difference compare(const Rgba8& a, const Rgba8& b)
{
  Difference d;
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  if (a.px.size() != b.px.size()) return d;
  d.pixels = a.px.size() / 4;
  for (size_t k = 0; k < d.pixels; ++k) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a.px[4 * k + c] - b.px[4 * k + c]));
    d.max_channel = std::max(d.max_channel, worst);
    d.beyond_one += worst > 1;
  }
  return d;
}

// The stated tolerance of window against `render`: at most 1/255 per channel on at least
// 99.9% of the pixels (measured: identical bytes, the texture holds the PNG's bytes and is
// drawn texel for pixel).
void expect_matches_render(const Rgba8& window, const Rgba8& render, const std::string& what)
{
  Difference d = compare(window, render);
  ASSERT_GT(d.pixels, 0u) << what;
  EXPECT_LE(static_cast<double>(d.beyond_one), 0.001 * d.pixels)
      << what << ": " << d.beyond_one << " of " << d.pixels << " pixels differ by more than 1/255 (max "
      << d.max_channel << "/255)";
  std::printf("[ measured ] %s: max channel difference %d/255, %zu of %zu pixels beyond 1/255\n", what.c_str(),
              d.max_channel, d.beyond_one, d.pixels);
}

// Blob pixels are the orange material (red well above blue), the background blue-grey.
size_t blob_pixels(const Rgba8& img)
{
  size_t n = 0;
  for (size_t k = 0; k < img.px.size(); k += 4) n += img.px[k] > img.px[k + 2] + 20;
  return n;
}

glm::dvec3 right_of(const Camera& c) { return glm::normalize(glm::cross(c.look_at - c.position, c.up)); }

TEST(View, WindowOpensAndShowsTheBlob)
{
  REQUIRE_XVFB();
  fs::path d = temp_dir("view_opens");
  CliRun r = run_view(kScene + " --width 64 --height 48 --exit-after 2 --no-overlay --screenshot " + (d / "shot.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("display: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("view: 2 frames in"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fps"), std::string::npos) << r.output;
  Rgba8 shot = read_png(d / "shot.png");
  ASSERT_EQ(shot.width, 64);
  ASSERT_EQ(shot.height, 48);
  size_t blob = blob_pixels(shot), total = shot.px.size() / 4;
  EXPECT_GT(blob, total / 10) << "the blob covers too little of the window";
  EXPECT_LT(blob, total * 9 / 10) << "no background around the blob";
  const unsigned char* centre = shot.at(32, 24);
  EXPECT_GT(centre[0], centre[2] + 20) << "the centre pixel is not on the blob";
  for (auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

TEST(View, PoclUsesThePixelBufferPathAndSaysWhy)
{
  REQUIRE_XVFB();
  fs::path d = temp_dir("view_path");
  CliRun r = run_view(kScene + " --width 32 --height 24 --exit-after 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // PoCL has no cl_khr_gl_sharing: the upload path, with the reason.
  EXPECT_NE(r.output.find("display: pixel-buffer (Portable Computing Language: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("offers no cl_khr_gl_sharing)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("llvmpipe"), std::string::npos) << r.output;
}

TEST(View, ForcedInteropWithoutSharingFallsBackToThePixelBuffer)
{
  REQUIRE_XVFB();
  // --display gl-interop tries the shared context although PoCL lists no cl_khr_gl_sharing:
  // either the context or the first frame's clCreateFromGLTexture fails, and the window
  // carries on through the pixel buffer with the same image.
  fs::path d = temp_dir("view_forced_interop");
  CliRun v = run_view(kScene + " --width 64 --height 48 --exit-after 2 --no-overlay --display gl-interop --screenshot " +
                      (d / "window.png").string());
  ASSERT_EQ(v.exit_code, 0) << v.output;
  bool context_refused = v.output.find("display: pixel-buffer (no OpenCL context shared with the GL context") !=
                         std::string::npos;
  bool first_frame_failed = v.output.find("display: gl-interop\n") != std::string::npos &&
                            v.output.find("display: pixel-buffer (gl-interop failed on the first frame: OpenCL: "
                                          "clCreateFromGLTexture") != std::string::npos;
  EXPECT_TRUE(context_refused || first_frame_failed) << v.output;
  ASSERT_EQ(run_plain("render " + kScene + " --width 64 --height 48 -o " + (d / "render.png").string()).exit_code, 0);
  expect_matches_render(read_png(d / "window.png"), read_png(d / "render.png"), "forced interop fallback vs render");
}

TEST(View, FramebufferMatchesRenderOfTheSameScene)
{
  REQUIRE_XVFB();
  fs::path d = temp_dir("view_match");
  CliRun v = run_view(kScene + " --width 96 --height 72 --exit-after 2 --no-overlay --screenshot " + (d / "window.png").string());
  ASSERT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("frame 1: final 96x72 newton+interval"), std::string::npos) << v.output;
  CliRun r = run_plain("render " + kScene + " --width 96 --height 72 -o " + (d / "render.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_matches_render(read_png(d / "window.png"), read_png(d / "render.png"), "window vs render, 96x72");
}

TEST(View, OverlayIsDrawnInTheWindow)
{
  REQUIRE_XVFB();
  fs::path d = temp_dir("view_overlay");
  ASSERT_EQ(run_view(kScene + " --width 200 --height 160 --exit-after 1 --screenshot " + (d / "on.png").string()).exit_code, 0);
  CliRun off = run_view(kScene + " --width 200 --height 160 --exit-after 2 --events 'frame 1 key H' --screenshot " +
                        (d / "off.png").string());
  ASSERT_EQ(off.exit_code, 0) << off.output;
  Rgba8 on_img = read_png(d / "on.png"), off_img = read_png(d / "off.png");
  ASSERT_EQ(on_img.px.size(), off_img.px.size());
  // The text sits in the top-left corner (8 lines of 9 px at most, at this width single
  // size); the bottom rows show the frame alone in both.
  size_t top = 0, middle = 0, bottom = 0;
  for (int j = 0; j < on_img.height; ++j)
    for (int i = 0; i < on_img.width; ++i) {
      bool differs = std::memcmp(on_img.at(i, j), off_img.at(i, j), 3) != 0;
      (j < 20 ? top : j >= 90 ? bottom : middle) += differs;
    }
  EXPECT_GT(top, 200u) << "no overlay text in the top rows";
  EXPECT_EQ(bottom, 0u);
  (void)middle;
}

TEST(View, DragOrbitsTheCameraAndSaveWritesAScene)
{
  REQUIRE_XVFB();
  fs::path d = temp_dir("view_drag");
  CliRun v = run_view(kScene + " --width 64 --height 48 --exit-after 4 --no-overlay --save-dir " + d.string() +
                      " --events 'frame 1 drag left 20 20 50 20; frame 2 key S' --screenshot " +
                      (d / "after.png").string());
  ASSERT_EQ(v.exit_code, 0) << v.output;
  // The frame of the drag is a fast preview; the next one refines.
  EXPECT_NE(v.output.find("frame 1: preview 32x24 newton"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("frame 2: final 64x48 newton+interval"), std::string::npos) << v.output;
  ASSERT_TRUE(fs::exists(d / "view_0001.json")) << v.output;
  ASSERT_TRUE(fs::exists(d / "view_0001.png")) << v.output;

  Scene original = load_scene(kScene), saved = load_scene((d / "view_0001.json").string());
  // Dragging right by 30 px turns the scene right: the camera moved to its left around
  // look_at, at the same distance and height.
  glm::dvec3 moved = saved.camera.position - original.camera.position;
  EXPECT_LT(glm::dot(moved, right_of(original.camera)), -0.01 * glm::length(original.camera.position - original.camera.look_at));
  EXPECT_NEAR(glm::length(saved.camera.position - saved.camera.look_at),
              glm::length(original.camera.position - original.camera.look_at), 1e-9);
  EXPECT_EQ(saved.camera.width, 64);
  EXPECT_EQ(saved.nodes.size(), original.nodes.size());

  // The saved scene renders what the window showed.
  CliRun r = run_plain("render " + (d / "view_0001.json").string() + " -o " + (d / "saved_render.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_matches_render(read_png(d / "view_0001.png"), read_png(d / "saved_render.png"), "S screenshot vs render of S scene");

  // And the view did change: the unmoved camera's image differs.
  ASSERT_EQ(run_plain("render " + kScene + " --width 64 --height 48 -o " + (d / "unmoved.png").string()).exit_code, 0);
  Difference moved_vs_original = compare(read_png(d / "after.png"), read_png(d / "unmoved.png"));
  EXPECT_GT(moved_vs_original.beyond_one, moved_vs_original.pixels / 50) << "the drag left the image unchanged";
}

TEST(View, KeysTurnTheQualityDial)
{
  REQUIRE_XVFB();
  fs::path d = temp_dir("view_keys");
  CliRun v = run_view(kScene + " --width 64 --height 48 --exit-after 4 --no-overlay --save-dir " + d.string() +
                      " --events 'frame 1 key M; frame 2 key minus; frame 2 key T; frame 3 key S'");
  ASSERT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("settings: interval, scale 1, newton tolerance 0.0001"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("settings: interval, scale 1/2, newton tolerance 0.001"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("frame 1: final 64x48 interval"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("frame 2: final 32x24 interval"), std::string::npos) << v.output;
  Scene saved = load_scene((d / "view_0001.json").string());
  EXPECT_EQ(saved.render.method, 2);  // interval
  EXPECT_EQ(saved.camera.width, 32);
  EXPECT_EQ(saved.camera.height, 24);
  EXPECT_NEAR(saved.render.newton_tolerance, 1e-3, 1e-12);
}

TEST(View, ReloadOfABrokenFileKeepsTheOldSceneAndRuns)
{
  REQUIRE_XVFB();
  fs::path d = temp_dir("view_reload");
  fs::path scene = d / "scene.json", go = d / "broken.flag";
  fs::copy_file(kScene, scene);
  fs::path log = test_log(BLOBCAST_TEST_OUTPUT_DIR, "view_");
  std::string args = "view " + scene.string() + " --width 64 --height 48 --exit-after 4 --no-overlay --save-dir " +
                     d.string() + " --events 'frame 1 wait " + go.string() + "; frame 1 key R; frame 2 key S'";
  fs::remove(log);  // a previous run's log must not pass for this one's
  CliRun result{-1, ""};
  std::thread viewer([&] { result = run_blobcast_logged(args, log, kXvfb); });
  // Break the file once the window waits at frame 1 (it has loaded the good scene).
  bool waiting = false;
  for (auto t0 = std::chrono::steady_clock::now(); std::chrono::steady_clock::now() - t0 < std::chrono::seconds(90);) {
    std::ifstream in(log);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("waiting for") != std::string::npos) {
      waiting = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::ofstream(scene) << "{ \"nodes\": [ [0, 0, 0, 1, 1] ";  // truncated JSON
  std::ofstream(go) << "go\n";
  viewer.join();
  ASSERT_TRUE(waiting) << result.output;
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("reload failed, keeping the previous scene"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("scene.json"), std::string::npos) << result.output;
  // It went on rendering the old scene, and saved it.
  ASSERT_TRUE(fs::exists(d / "view_0001.png")) << result.output;
  EXPECT_GT(blob_pixels(read_png(d / "view_0001.png")), 64u * 48 / 10);
  EXPECT_EQ(load_scene((d / "view_0001.json").string()).nodes.size(), load_scene(kScene).nodes.size());
}

TEST(View, SimulationKeysPauseStepAndReset)
{
  REQUIRE_XVFB();
  // The blend demo: 1/60 s per step. Paused at frame 1, one step at frame 2, reset at frame 3.
  CliRun v = run_view("--sim blend --width 64 --height 48 --exit-after 4 --no-overlay "
                      "--events 'frame 1 key P; frame 2 key N; frame 3 key backspace'");
  ASSERT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("simulation paused"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("simulation reset"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("frame 0: final 64x48 newton+interval"), std::string::npos) << v.output;
  auto frame_line = [&](int f) {
    size_t at = v.output.find("frame " + std::to_string(f) + ": ");
    return at == std::string::npos ? std::string() : v.output.substr(at, v.output.find('\n', at) - at);
  };
  EXPECT_NE(frame_line(0).find("blend: 3 particles, t = 0.017 s"), std::string::npos) << frame_line(0);
  EXPECT_NE(frame_line(1).find("t = 0.017 s"), std::string::npos) << frame_line(1);  // paused
  EXPECT_NE(frame_line(2).find("t = 0.033 s"), std::string::npos) << frame_line(2);  // N: one step
  EXPECT_NE(frame_line(3).find("t = 0.000 s"), std::string::npos) << frame_line(3);  // reset
}

TEST(View, AFailedRenderIsReportedAndFailsAHeadlessRun)
{
  REQUIRE_XVFB();
  // Every device buffer fails (docs/reliability.md): the window reports it, does not crash,
  // and a --exit-after run exits 1 rather than pass a black frame for a good one.
  CliRun v = run_blobcast_logged("view " + kScene + " --width 32 --height 24 --exit-after 2",
                                 test_log(BLOBCAST_TEST_OUTPUT_DIR, "view_"), "BLOBCAST_FAULT_INJECT=alloc " + kXvfb);
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_NE(v.output.find("render failed: OpenCL: clCreateBuffer"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("frames failed to render"), std::string::npos) << v.output;
}

TEST(View, WithoutADisplayFailsWithAHint)
{
  // No X server needed: this is the path of a machine without one.
  CliRun r = run_plain("view " + kScene + " --exit-after 1", "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no display"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("xvfb-run -a"), std::string::npos) << r.output;
  // A display that is named but not there: GLFW cannot start, and says why.
  r = run_plain("view " + kScene + " --exit-after 1", "env -u WAYLAND_DISPLAY DISPLAY=:987");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("GLFW cannot start"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(":987"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("xvfb-run -a"), std::string::npos) << r.output;
}

TEST(View, BadOptionsAndScriptsFailBeforeAWindowOpens)
{
  // Exit status 2: the command line is wrong; 1: an input is (app/command_line.h).
  struct Case {
    std::string args, message;
    int exit_code;
  } cases[] = {
      {"view " + kScene + " --events 'frame 1 key F13'", "unknown key 'F13'", 1},
      {"view " + kScene + " --screenshot x.png", "--screenshot needs --exit-after", 2},
      {"view " + kScene + " --exit-after 0", "--exit-after: 0 is outside 1..", 2},
      {"view " + kScene + " --exit-after=x", "--exit-after: 'x' is not an integer", 2},
      {"view " + kScene + " --frames 3", "use --exit-after N", 2},
      {"view " + kScene + " --display fancy", "is not auto, pixel-buffer or gl-interop", 2},
      {"view /nonexistent/scene.json --exit-after 1", "/nonexistent/scene.json", 1},
      {"view", "no input given", 2},
  };
  for (const Case& c : cases) {
    CliRun r = run_plain(c.args, "env -u DISPLAY");
    EXPECT_EQ(r.exit_code, c.exit_code) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
  }
}

}  // namespace
}  // namespace bc::test
