// The image writers: PNG through libpng and EXR through OpenEXR directly (io/png_file.h,
// io/exr_file.h), every other format through the on-demand OpenImageIO module, read back with
// independent readers (OpenEXR's header, OpenImageIO). The compression table at the end prints
// write times and sizes (figures, not assertions: the machine may be loaded).
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenImageIO/imageio.h>
#include <zlib.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <functional>
#include <cstdio>
#include <filesystem>

#include "cli_runner.h"
#include "core/srgb_encoding.h"
#include "io/byte_order.h"
#include "io/image_output.h"
#include "io/png_file.h"
#include "scene/scene.h"
#include "test_support.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) { return fresh_output_dir(name); }

// Every channel distinct per pixel and per channel, misses among them (A and Z then 0).
RenderedImage synthetic_image(int w, int h)
{
  RenderedImage img;
  img.width = w;
  img.height = h;
  img.pixels.resize(size_t(w) * h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      PixelResult& p = img.pixels[size_t(j) * w + i];
      p = PixelResult{};
      float u = (i + 0.25f) / w, v = (j + 0.5f) / h;
      p.normal_depth = {u - 0.5f, v - 0.5f, 0.7f, 3.0f + u + 2 * v};
      p.status = (i + j) % 5 == 0 ? BC_STATUS_MISS : ((i + j) % 7 == 0 ? BC_STATUS_INTERVAL : BC_STATUS_NEWTON);
      p.rgba = {u, v, 0.5f * (u + v), is_hit(p) ? 1.0f : 0.0f};  // the shading's alpha: the coverage
      p.newton_iterations = uint32_t(i % 9);
      p.field_evaluations = uint32_t(i * 3 + j);
      p.flags = uint32_t((i * 7 + j) % 8);  // every combination of BC_FLAG_*
    }
  return img;
}

// The fields the EXR holds, as read_exr returns them.
void expect_same_aovs(const RenderedImage& written, const RenderedImage& read, const std::string& what,
                      float miss_depth = kDefaultMissDepth)
{
  ASSERT_EQ(read.width, written.width) << what;
  ASSERT_EQ(read.height, written.height) << what;
  size_t wrong = 0;
  for (size_t k = 0; k < written.pixels.size(); ++k) {
    const PixelResult &a = written.pixels[k], &b = read.pixels[k];
    bool hit = is_hit(a);
    bool same = a.rgba.x == b.rgba.x && a.rgba.y == b.rgba.y && a.rgba.z == b.rgba.z &&
                b.rgba.w == (hit ? 1.0f : 0.0f) && b.normal_depth.w == (hit ? a.normal_depth.w : miss_depth) &&
                a.normal_depth.x == b.normal_depth.x && a.normal_depth.y == b.normal_depth.y &&
                a.normal_depth.z == b.normal_depth.z && a.status == b.status &&
                a.newton_iterations == b.newton_iterations && a.field_evaluations == b.field_evaluations &&
                a.flags == b.flags;
    if (!same && wrong++ == 0) ADD_FAILURE() << what << ": pixel " << k << " differs";
  }
  EXPECT_EQ(wrong, 0u) << what;
}

TEST(ImageFiles, PngHoldsTheShadedBytesOpaque)
{
  fs::path d = temp_dir("image_files_png");
  RenderedImage img = synthetic_image(37, 23);
  write_image((d / "x.png").string(), img);
  PngImage png = read_png_rgba8((d / "x.png").string());
  ASSERT_EQ(png.width, 37);
  ASSERT_EQ(png.height, 23);
  EXPECT_EQ(png.rgba, rgba8_of(img));
  size_t opaque = 0;
  for (size_t k = 3; k < png.rgba.size(); k += 4) opaque += png.rgba[k] == 255;
  EXPECT_EQ(opaque, img.pixels.size()) << "the PNG shows the background: every pixel opaque";
  // An independent reader agrees; opaque, the file is RGB (a quarter less to compress).
  auto in = OIIO::ImageInput::open((d / "x.png").string());
  ASSERT_TRUE(in) << OIIO::geterror();
  ASSERT_EQ(in->spec().nchannels, 3);
  std::vector<uint8_t> bytes(png.rgba.size() / 4 * 3), rgb;
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, bytes.data())) << in->geterror();
  for (size_t k = 0; k < png.rgba.size(); ++k)
    if (k % 4 != 3) rgb.push_back(png.rgba[k]);
  EXPECT_EQ(bytes, rgb);
}

TEST(ImageFiles, PngKeepsAlphaWhereSomePixelIsNotOpaque)
{
  fs::path d = temp_dir("image_files_png_alpha");
  const int w = 5, h = 3;
  std::vector<uint8_t> rgba(w * h * 4);
  for (size_t k = 0; k < rgba.size(); ++k) rgba[k] = static_cast<uint8_t>(17 * k + 3);
  for (size_t k = 3; k < rgba.size(); k += 4) rgba[k] = 255;
  rgba[4 * 7 + 3] = 128;  // one pixel half transparent: the file keeps every alpha
  write_png_rgba8((d / "a.png").string(), w, h, rgba.data());
  auto in = OIIO::ImageInput::open((d / "a.png").string());
  ASSERT_TRUE(in) << OIIO::geterror();
  EXPECT_EQ(in->spec().nchannels, 4);
  EXPECT_EQ(read_png_rgba8((d / "a.png").string()).rgba, rgba);
}

// A PNG file checked as zlib sees it, which libpng does not (it stops inflating once it has the
// rows, before the stream's Adler-32): every chunk's CRC, and the IDAT data one zlib stream that
// inflates to its end (Z_STREAM_END: the Adler-32 matched) to `raw_bytes`. "" when it does.
std::string png_container_problem(const std::string& path, size_t raw_bytes)
{
  std::string f = file_bytes(path), idat;
  auto be32 = [&](size_t at) { return load_bytes<uint32_t>(f.data() + at, true); };
  size_t at = 8;
  bool ended = false;
  while (at + 12 <= f.size() && !ended) {
    uint32_t n = be32(at);
    if (at + 12 + n > f.size()) return "a chunk runs past the end of the file";
    const auto* type = reinterpret_cast<const Bytef*>(f.data() + at + 4);
    if (crc32(0, type, 4 + n) != be32(at + 8 + n)) return "CRC mismatch in chunk " + f.substr(at + 4, 4);
    if (f.compare(at + 4, 4, "IDAT") == 0) idat += f.substr(at + 8, n);
    ended = f.compare(at + 4, 4, "IEND") == 0;
    at += 12 + n;
  }
  if (!ended || at != f.size()) return "no IEND at the end";
  std::vector<uint8_t> raw(raw_bytes + 1);
  z_stream z{};
  inflateInit(&z);
  z.next_in = reinterpret_cast<Bytef*>(idat.data());
  z.avail_in = static_cast<uInt>(idat.size());
  z.next_out = raw.data();
  z.avail_out = static_cast<uInt>(raw.size());
  int rc = inflate(&z, Z_FINISH);
  size_t out = z.total_out;
  inflateEnd(&z);
  if (rc != Z_STREAM_END) return "the image data is not one complete zlib stream (inflate: " + std::to_string(rc) + ")";
  if (out != raw_bytes) return "inflates to " + std::to_string(out) + " bytes, not " + std::to_string(raw_bytes);
  return "";
}

// The rows deflated in several parts (threads), each its own deflate run: one zlib stream that
// libpng and OpenImageIO both decode to the same bytes, opaque (RGB) and not (RGBA), with parts
// of one row and of uneven sizes.
TEST(ImageFiles, PngDeflatedInPartsReadsBackWhole)
{
  fs::path d = temp_dir("image_files_png_parts");
  const int w = 37, h = 23;
  for (bool opaque : {true, false}) {
    std::vector<uint8_t> rgba(w * h * 4);
    for (size_t k = 0; k < rgba.size(); ++k) rgba[k] = static_cast<uint8_t>((k * k) % 251 + (k / 97));
    for (size_t k = 3; k < rgba.size(); k += 4) rgba[k] = opaque ? 255 : static_cast<uint8_t>(k % 256);
    for (int threads : {1, 2, 3, 5, h}) {
      std::string path = (d / ("p" + std::to_string(threads) + (opaque ? "rgb" : "rgba") + ".png")).string();
      write_png_rgba8(path, w, h, rgba.data(), kPngZlibLevel, true, threads);
      EXPECT_EQ(png_container_problem(path, static_cast<size_t>(h) * (1 + w * (opaque ? 3 : 4))), "")
          << threads << " parts";
      std::vector<uint8_t> back = read_png_rgba8(path).rgba;
      EXPECT_EQ(back, rgba) << threads << " parts, " << (opaque ? "RGB" : "RGBA");
      OIIO::ImageSpec config;  // the file's alpha as it is: OpenImageIO would premultiply by it
      config.attribute("oiio:UnassociatedAlpha", 1);
      auto in = OIIO::ImageInput::open(path, &config);
      ASSERT_TRUE(in) << OIIO::geterror();
      EXPECT_EQ(in->spec().nchannels, opaque ? 3 : 4);
      std::vector<uint8_t> oiio(static_cast<size_t>(w) * h * in->spec().nchannels);
      ASSERT_TRUE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::UINT8, oiio.data())) << in->geterror();
      size_t differ = 0;
      for (size_t p = 0; p < static_cast<size_t>(w) * h; ++p)
        for (int c = 0; c < in->spec().nchannels; ++c) differ += oiio[p * in->spec().nchannels + c] != rgba[p * 4 + c];
      EXPECT_EQ(differ, 0u) << threads << " parts through OpenImageIO";
    }
  }
}

TEST(ImageFiles, ExrKeepsEveryChannelUnderEveryLosslessCompression)
{
  fs::path d = temp_dir("image_files_exr");
  RenderedImage img = synthetic_image(41, 29);
  const std::vector<std::string> expected_names = {"A",   "B",   "G",          "N.X",   "N.Y",        "N.Z",
                                                   "R",   "Z",   "evaluations", "flags", "iterations", "status"};
  for (const char* name : {"none", "rle", "zips", "zip", "piz", "b44", "b44a"}) {
    ExrCompression c = parse_exr_compression(name, "test");
    EXPECT_STREQ(exr_compression_name(c), name);
    std::string path = (d / (std::string(name) + ".exr")).string();
    ImageWriteOptions options;
    options.exr_compression = c;
    write_image(path, img, options);
    expect_same_aovs(img, read_exr(path), name);
    // The layout as OpenEXR itself sees it: these names, all 32-bit float, nothing else.
    Imf::InputFile file(path.c_str());
    std::vector<std::string> names;
    for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
      names.push_back(it.name());
      EXPECT_EQ(it.channel().type, Imf::FLOAT) << name << " " << it.name();
    }
    EXPECT_EQ(names, expected_names) << name;
  }
  // The lossy ones: pxr24 rounds each float to 24 bits, dwaa / dwab quantise the colour. Close,
  // and the counts and statuses exact.
  for (const char* name : {"pxr24", "dwaa", "dwab"}) {
    ImageWriteOptions lossy;
    lossy.exr_compression = parse_exr_compression(name, "test");
    std::string path = (d / (std::string(name) + ".exr")).string();
    write_image(path, img, lossy);
    RenderedImage r = read_exr(path);
    ASSERT_EQ(r.pixels.size(), img.pixels.size()) << name;
    size_t wrong = 0;
    for (size_t k = 0; k < img.pixels.size(); ++k) {
      const PixelResult &a = img.pixels[k], &b = r.pixels[k];
      bool close = std::abs(a.rgba.x - b.rgba.x) < 0.02f && std::abs(a.rgba.z - b.rgba.z) < 0.02f &&
                   (is_hit(a) ? std::abs(a.normal_depth.w - b.normal_depth.w) < 1e-3f
                              : b.normal_depth.w == kDefaultMissDepth) &&
                   a.status == b.status && a.field_evaluations == b.field_evaluations;
      wrong += !close;
    }
    EXPECT_EQ(wrong, 0u) << name;
  }
}

TEST(ImageFiles, UnknownCompressionNamesTheChoices)
{
  try {
    parse_exr_compression("lzma", "--exr-compression");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("--exr-compression: 'lzma' is not an EXR compression"), std::string::npos) << m;
    EXPECT_NE(m.find("zips"), std::string::npos) << m;
  }
}

TEST(ImageFiles, ReadExrNamesAMissingChannel)
{
  fs::path d = temp_dir("image_files_bad_exr");
  // An EXR of OpenImageIO's making with only R G B.
  std::string path = (d / "rgb.exr").string();
  std::vector<float> rgb(4 * 3 * 3, 0.5f);
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  OIIO::ImageSpec spec(4, 3, 3, OIIO::TypeDesc::FLOAT);
  ASSERT_TRUE(out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, rgb.data()) && out->close());
  try {
    read_exr(path);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rgb.exr: no channel 'A'"), std::string::npos) << e.what();
  }
  try {
    read_exr((d / "none.exr").string());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("none.exr: cannot read the EXR"), std::string::npos) << e.what();
  }
}

TEST(ImageFiles, WriterErrorsNameThePathAndLeaveNothing)
{
  fs::path d = temp_dir("image_files_errors");
  RenderedImage img = synthetic_image(8, 8);
  auto error_of = [&](const std::string& path) -> std::string {
    try {
      write_image(path, img);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  std::ofstream(d / "file") << "not a folder";
  std::string m = error_of((d / "file" / "x.png").string());
  EXPECT_NE(m.find("is not a folder"), std::string::npos) << m;
  m = error_of((d / "x.unknownformat").string());
  EXPECT_NE(m.find("x.unknownformat: unsupported output format '.unknownformat'"), std::string::npos) << m;
  // /proc takes no new files, not even from root (a chmod'ed folder would not stop root).
  m = error_of("/proc/blobcast_test.exr");
  EXPECT_NE(m.find("/proc/blobcast_test.exr: "), std::string::npos) << m;
  EXPECT_NE(m.find("Cannot open image file"), std::string::npos) << m;  // OpenEXR's words
  m = error_of("/proc/blobcast_test.png");
  EXPECT_NE(m.find("/proc/blobcast_test.png: "), std::string::npos) << m;
  EXPECT_NE(m.find("cannot create"), std::string::npos) << m;
  std::vector<std::string> left;
  for (auto& e : fs::directory_iterator(d)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"file"});
}

// `render -o x.tif -o x.png`: the TIFF comes through the OpenImageIO module, the same bytes as the PNG.
TEST(ImageFiles, OtherFormatsThroughTheOpenImageIOModule)
{
  fs::path d = temp_dir("image_files_oiio");
  CliRun r = run_blobcast_logged("render " + std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json --width 48 "
                                 "--height 32 -o " + (d / "x.png").string() + " -o " + (d / "x.tif").string() +
                                 " -o " + (d / "x.hdr").string(), d / "render.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  PngImage png = read_png_rgba8((d / "x.png").string());
  auto tif = OIIO::ImageInput::open((d / "x.tif").string());
  ASSERT_TRUE(tif) << OIIO::geterror();
  EXPECT_STREQ(tif->format_name(), "tiff");
  ASSERT_EQ(tif->spec().width, 48);
  ASSERT_EQ(tif->spec().height, 32);
  ASSERT_EQ(tif->spec().nchannels, 4);
  EXPECT_EQ(tif->spec().format, OIIO::TypeDesc::UINT8);
  std::vector<uint8_t> bytes(png.rgba.size());
  ASSERT_TRUE(tif->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, bytes.data())) << tif->geterror();
  EXPECT_EQ(bytes, png.rgba) << "the TIFF holds the PNG's bytes";
  // .hdr holds floats only: the linear colour, brighter pixels where the PNG is brighter.
  auto hdr = OIIO::ImageInput::open((d / "x.hdr").string());
  ASSERT_TRUE(hdr) << OIIO::geterror();
  ASSERT_EQ(hdr->spec().nchannels, 3);
  std::vector<float> linear(size_t(48) * 32 * 3);
  ASSERT_TRUE(hdr->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, linear.data())) << hdr->geterror();
  size_t darkest = 0, brightest = 0;
  for (size_t k = 0; k < linear.size() / 3; ++k) {
    if (png.rgba[4 * k] < png.rgba[4 * darkest]) darkest = k;
    if (png.rgba[4 * k] > png.rgba[4 * brightest]) brightest = k;
  }
  ASSERT_LT(png.rgba[4 * darkest], png.rgba[4 * brightest]);
  EXPECT_LT(linear[3 * darkest], linear[3 * brightest]);
}

// --exr-compression reaches the file (OpenEXR's header says which), the default is kDefaultExrCompression,
// and the pixels are the same either way.
TEST(ImageFiles, ExrCompressionOptionReachesTheFile)
{
  fs::path d = temp_dir("image_files_exr_option");
  std::string render = "render " + std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json --width 40 --height 30";
  CliRun by_default = run_blobcast_logged(render + " -o " + (d / "default.exr").string(), d / "default.log");
  ASSERT_EQ(by_default.exit_code, 0) << by_default.output;
  CliRun zip = run_blobcast_logged(render + " --exr-compression zip -o " + (d / "zip.exr").string(), d / "zip.log");
  ASSERT_EQ(zip.exit_code, 0) << zip.output;
  auto compression_of = [](const fs::path& p) { return Imf::InputFile(p.c_str()).header().compression(); };
  EXPECT_EQ(compression_of(d / "zip.exr"), Imf::ZIP_COMPRESSION);
  EXPECT_EQ(compression_of(d / "default.exr"), kDefaultExrCompression == ExrCompression::None ? Imf::NO_COMPRESSION
                                                                                               : Imf::NUM_COMPRESSION_METHODS)
      << "update this test with the default";
  RenderedImage a = read_exr((d / "default.exr").string()), b = read_exr((d / "zip.exr").string());
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  expect_same_aovs(a, b, "zip against the default");
}

// Figures for README's table: a 512x512 render of data/default.json written with each EXR
// compression (fastest of 5) and as PNG; each file read back and compared.
TEST(ImageFiles, CompressionTableOfARender)
{
  Scene scene = load_scene(std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json");
  scene.camera.width = scene.camera.height = 512;
  RenderedImage img = render_device(scene);
  ASSERT_GT(img.stats.hits, 1000u);
  fs::path d = temp_dir("image_files_table");
  // Wall time and the process's CPU time (all threads), each the least of 5 writes.
  struct Times {
    double wall_ms = 1e30, cpu_ms = 1e30;
  };
  auto fastest = [](const std::function<void()>& write) {
    Times t;
    for (int r = 0; r < 5; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      std::clock_t c0 = std::clock();
      write();
      t.cpu_ms = std::min(t.cpu_ms, 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC);
      t.wall_ms = std::min(t.wall_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    return t;
  };
  std::printf("512x512 data/default.json, all 12 AOVs (raw %zu bytes), fastest of 5, wall and CPU time:\n",
              img.pixels.size() * 12 * sizeof(float));
  for (const char* name : {"none", "rle", "zips", "zip", "piz", "dwaa", "dwab"}) {
    ImageWriteOptions options;
    options.exr_compression = parse_exr_compression(name, "test");
    std::string path = (d / (std::string(name) + ".exr")).string();
    Times t = fastest([&] { write_image(path, img, options); });
    std::printf("  exr %-5s %7.2f ms (CPU %7.2f ms) %9ju bytes%s\n", name, t.wall_ms, t.cpu_ms,
                uintmax_t(fs::file_size(path)), options.exr_compression == kDefaultExrCompression ? "  (default)" : "");
    if (std::string(name) != "dwaa" && std::string(name) != "dwab") expect_same_aovs(img, read_exr(path), name);
  }
  // The writer before this one, for comparison: OpenImageIO, zip, the same 11 float channels.
  {
    std::string path = (d / "oiio_zip.exr").string();
    std::vector<float> floats(img.pixels.size() * 11);
    for (size_t k = 0; k < img.pixels.size(); ++k) {
      const PixelResult& p = img.pixels[k];
      float h = is_hit(p) ? 1.0f : 0.0f;
      float v[11] = {p.rgba.x, p.rgba.y, p.rgba.z, h, h * p.normal_depth.w, p.normal_depth.x, p.normal_depth.y,
                     p.normal_depth.z, float(p.newton_iterations), float(p.status), float(p.field_evaluations)};
      std::copy(v, v + 11, &floats[11 * k]);
    }
    OIIO::ImageSpec spec(img.width, img.height, 11, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "iterations", "status", "evaluations"};
    spec.attribute("compression", "zip");
    Times t = fastest([&] {
      auto out = OIIO::ImageOutput::create(path);
      ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, floats.data()) && out->close());
    });
    std::printf("  exr zip through OpenImageIO (the writer before) %7.2f ms (CPU %7.2f ms) %9ju bytes\n", t.wall_ms,
                t.cpu_ms, uintmax_t(fs::file_size(path)));
    // A file from before the flags channel existed reads with flags 0.
    RenderedImage unflagged = img;
    for (PixelResult& p : unflagged.pixels) p.flags = 0;
    expect_same_aovs(unflagged, read_exr(path), "OpenImageIO zip, no flags channel", 0.0f);
  }
  std::vector<uint8_t> bytes = rgba8_of(img);
  struct PngSetting {
    const char* name;
    int level;
    bool run_length;
  };
  for (PngSetting s : {PngSetting{"zlib level 1, run-length (default)", kPngZlibLevel, true},
                       PngSetting{"zlib level 1, hash chains", 1, false}, PngSetting{"zlib level 6, hash chains", 6, false}}) {
    std::string path = (d / (std::to_string(s.level) + (s.run_length ? "rle" : "") + ".png")).string();
    Times t = fastest([&] { write_png_rgba8(path, img.width, img.height, bytes.data(), s.level, s.run_length); });
    std::printf("  png %-36s %7.2f ms (CPU %7.2f ms) %9ju bytes\n", s.name, t.wall_ms, t.cpu_ms,
                uintmax_t(fs::file_size(path)));
    EXPECT_EQ(read_png_rgba8(path).rgba, bytes) << s.name;
  }
}

}  // namespace
}  // namespace bc::test
