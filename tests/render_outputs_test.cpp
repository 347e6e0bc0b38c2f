// The display outputs of DeviceRenderer::render: 8-bit sRGB RGBA packed on the device (the
// viewer's pixel-buffer path) must be the PNG's bytes, from image_output and from the CLI;
// the image write (the GL-interop path, tested on a plain CL image: PoCL has no GL sharing)
// must hold the same bytes.
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include "cli_runner.h"
#include "io/image_output.h"
#include "cl/cl_objects.h"
#include "core/srgb_encoding.h"
#include "scene/scene_writer.h"
#include "test_support.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

std::vector<uint8_t> read_png(const std::string& path)
{
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  const OIIO::ImageSpec& spec = in->spec();
  // An opaque render is written as RGB (io/png_file.h): its alpha is 255 throughout.
  const int channels = spec.nchannels;
  std::vector<uint8_t> bytes(size_t(spec.width) * spec.height * channels);
  if ((channels != 3 && channels != 4) ||
      !in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, bytes.data()))
    throw std::runtime_error("cannot read " + path + " as RGB8 or RGBA8");
  if (channels == 4) return bytes;
  std::vector<uint8_t> rgba(size_t(spec.width) * spec.height * 4, 255);
  for (size_t k = 0; k < rgba.size() / 4; ++k)
    for (int c = 0; c < 3; ++c) rgba[4 * k + c] = bytes[3 * k + c];
  return rgba;
}

Scene output_scene()
{
  Scene s = load_scene(std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json");
  s.camera.width = 64;
  s.camera.height = 48;
  return s;
}

size_t count_differences(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b)
{
  if (a.size() != b.size()) return std::max(a.size(), b.size());
  size_t d = 0;
  for (size_t k = 0; k < a.size(); ++k) d += a[k] != b[k];
  return d;
}

TEST(RenderOutputs, Rgba8EqualsThePngBytes)
{
  Scene scene = output_scene();
  DeviceRenderer renderer(runtime());
  std::vector<uint8_t> rgba8;
  RenderOutputs outputs;
  outputs.rgba8 = &rgba8;
  RenderedImage img = renderer.render(prepare_frame(scene, Binning::Device), outputs);
  ASSERT_EQ(rgba8.size(), img.pixels.size() * 4);
  ASSERT_GT(img.stats.hits, img.pixels.size() / 10);
  ASSERT_LT(img.stats.hits, img.pixels.size() - img.pixels.size() / 10);

  fs::path dir = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "render_outputs";
  fs::create_directories(dir);
  write_image((dir / "written.png").string(), img);
  EXPECT_EQ(count_differences(rgba8, read_png((dir / "written.png").string())), 0u) << "image_output's PNG";

  write_scene(scene, (dir / "scene.json").string());
  CliRun run = run_blobcast_logged("render " + (dir / "scene.json").string() + " --binning device -o " +
                                       (dir / "cli.png").string(),
                                   dir / "cli.log");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("binning: device"), std::string::npos) << run.output;
  EXPECT_EQ(count_differences(rgba8, read_png((dir / "cli.png").string())), 0u) << "render -o x.png";

  // Only the bytes: no pixel results read back, the same bytes.
  std::vector<uint8_t> only;
  RenderOutputs bytes_only;
  bytes_only.read_pixels = false;
  bytes_only.rgba8 = &only;
  RenderedImage none = renderer.render(prepare_frame(scene, Binning::Device), bytes_only);
  EXPECT_TRUE(none.pixels.empty());
  EXPECT_EQ(count_differences(rgba8, only), 0u);
}

// Without the pixels the device counts them (pixel_counts.h): the same figures as the host's
// count of the pixels read back, on a frame with every kind of ray.
TEST(RenderOutputs, DeviceCountsEqualTheHostCountOfThePixels)
{
  Scene scene = output_scene();
  scene.camera.width = 96;
  scene.camera.height = 80;  // not a multiple of the 16-pixel tile
  DeviceRenderer renderer(runtime());
  RenderedImage read = renderer.render(prepare_frame(scene, Binning::Device));
  RenderStats host = summarize(read.pixels);
  ASSERT_GT(host.newton_hits, 0u);
  ASSERT_GT(host.interval_hits, 0u);
  ASSERT_GT(host.fell_back, 0u);
  ASSERT_LT(host.hits, host.rays);
  RenderOutputs counted_there;
  counted_there.read_pixels = false;
  RenderStats device = renderer.render(prepare_frame(scene, Binning::Device), counted_there).stats;
  // And the image-only variant (BC_FEATURE_IMAGE_ONLY), which counts its own ray records.
  std::vector<uint8_t> bytes;
  RenderOutputs image_only = counted_there;
  image_only.rgba8 = &bytes;
  RenderStats records = renderer.render(prepare_frame(scene, Binning::Device), image_only).stats;
  EXPECT_NE(renderer.build_options().find("BC_FEATURE_IMAGE_ONLY"), std::string::npos) << renderer.build_options();
  EXPECT_EQ(count_differences(bytes, rgba8_of(read)), 0u) << "the image-only variant's bytes";
  for (const RenderStats* s : {&device, &records}) {
    EXPECT_EQ(s->hits, host.hits);
    EXPECT_EQ(s->fell_back, host.fell_back);
    EXPECT_EQ(s->mean_evaluations, host.mean_evaluations);
    EXPECT_EQ(s->mean_iterations, host.mean_iterations);
    EXPECT_EQ(s->interval_hits, host.interval_hits);
  }
  EXPECT_EQ(device.rays, host.rays);
  EXPECT_EQ(device.hits, host.hits);
  EXPECT_EQ(device.newton_hits, host.newton_hits);
  EXPECT_EQ(device.interval_hits, host.interval_hits);
  EXPECT_EQ(device.unresolved, host.unresolved);
  EXPECT_EQ(device.fell_back, host.fell_back);
  EXPECT_EQ(device.streamed, host.streamed);
  EXPECT_EQ(device.uncertified, host.uncertified);
  EXPECT_EQ(device.mean_evaluations, host.mean_evaluations);
  EXPECT_EQ(device.mean_iterations, host.mean_iterations);
  EXPECT_GT(device.mean_evaluations, 0.0);
}

TEST(RenderOutputs, ImageWriteMatchesRgba8)
{
  Scene scene = output_scene();
  FrameSetup frame = prepare_frame(scene, Binning::Device);
  ClRuntime& rt = runtime();
  cl_image_format format = {CL_RGBA, CL_UNORM_INT8};
  cl_image_desc desc{};
  desc.image_type = CL_MEM_OBJECT_IMAGE2D;
  desc.image_width = size_t(scene.camera.width);
  desc.image_height = size_t(scene.camera.height);
  cl_int err = CL_SUCCESS;
  ClBuffer image;  // clReleaseMemObject releases images too
  image.h = clCreateImage(rt.context(), CL_MEM_READ_WRITE, &format, &desc, nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS) << cl_error_name(err);

  DeviceRenderer renderer(rt);
  std::vector<uint8_t> rgba8;
  RenderOutputs outputs;
  outputs.read_pixels = false;
  outputs.rgba8 = &rgba8;
  outputs.gl_image = image.h;
  renderer.render(frame, outputs);
  std::vector<uint8_t> texels(rgba8.size(), 0);
  size_t origin[3] = {0, 0, 0}, region[3] = {desc.image_width, desc.image_height, 1};
  ASSERT_EQ(clEnqueueReadImage(rt.queue(), image.h, CL_TRUE, origin, region, 0, 0, texels.data(), 0, nullptr, nullptr),
            CL_SUCCESS);
  ASSERT_FALSE(rgba8.empty());
  EXPECT_EQ(count_differences(rgba8, texels), 0u);
}

// The boundaries reproduce round(255 * sRGB(x)) of the formula in double, away from the
// rounding points themselves (where float and double may fall either side).
TEST(SrgbEncoding, MatchesTheFormula)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.1f, 1.1f);
  int checked = 0, wrong = 0;
  for (int n = 0; n < 200000; ++n) {
    float x = n < 1000 ? float(n) / 999 : u(rng);
    double c = std::clamp(double(x), 0.0, 1.0);
    double s = 255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055);
    if (std::fabs(s - std::floor(s) - 0.5) < 1e-4) continue;
    ++checked;
    wrong += srgb8(x) != static_cast<uint8_t>(std::lround(s));
  }
  EXPECT_GT(checked, 190000);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(srgb8(-1.0f), 0);
  EXPECT_EQ(srgb8(0.0f), 0);
  EXPECT_EQ(srgb8(1.0f), 255);
  EXPECT_EQ(srgb8(7.0f), 255);
  EXPECT_EQ(srgb8(std::nanf("")), 0);
}

// The table's codes are the device's binary search's (cl_kernels/color_encoding.h), on every
// 61st float bit pattern from 0 to 1.0 and around each boundary, and on the special values.
TEST(SrgbEncoding, TableEqualsTheBinarySearch)
{
  const float* boundary = srgb8_boundaries().data();
  size_t checked = 0, wrong = 0;
  auto check = [&](float x) {
    ++checked;
    uint32_t expected = cpu32::srgb8_code(x, boundary);
    if (srgb8(x) != expected && wrong++ < 5) ADD_FAILURE() << x << ": table " << int(srgb8(x)) << ", search " << expected;
  };
  for (uint32_t bits = 0; bits <= 0x3f800000u; bits += 61) {
    float x;
    std::memcpy(&x, &bits, sizeof x);
    check(x);
  }
  for (int k = 0; k < BC_SRGB8_BOUNDARIES; ++k)
    for (float x : {std::nextafter(boundary[k], 0.0f), boundary[k], std::nextafter(boundary[k], 2.0f)}) check(x);
  for (float x : {-0.0f, -1e-30f, -INFINITY, INFINITY, std::nanf(""), -std::nanf(""), 1.0f, std::nextafter(1.0f, 0.0f),
                  1e30f, 1e-45f})
    check(x);
  EXPECT_GT(checked, 17000000u);
  EXPECT_EQ(wrong, 0u);
}

}  // namespace
}  // namespace bc::test
