// The one render job (app/render_job.h): sources, the settings patch validated once, one
// session reused across jobs, the stats every front end reports, and `render --stats-json`.
#include <filesystem>
#include <algorithm>
#include <cmath>
#include <limits>
#include <fstream>

#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/antialiasing.h"
#include "app/render_job.h"
#include "cli_runner.h"
#include "core/error.h"
#include "io/exr_file.h"
#include "io/particle_reader.h"
#include "test_support.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

const std::string kScene = std::string(BLOBCAST_SOURCE_DIR) + "/data/default.json";

fs::path fresh_dir(const std::string& name) { return fresh_output_dir(name); }

RenderRequest small_request(int width, int height)
{
  RenderRequest q;
  q.source.scene_path = kScene;
  q.patch.width = width;
  q.patch.height = height;
  return q;
}

TEST(RenderJob, PatchAppliesBeforeTheOneValidationAndNamesTheSetting)
{
  RenderSession session;
  RenderResult r = run_render_job(session, small_request(40, 24), nullptr);
  EXPECT_EQ(r.image.width, 40);
  EXPECT_EQ(r.image.height, 24);
  EXPECT_EQ(r.image.pixels.size(), 40u * 24u);
  EXPECT_GT(r.image.stats.hits, 0u);
  EXPECT_EQ(r.scene.camera.width, 40);

  RenderRequest bad = small_request(0, 24);
  try {
    run_render_job(session, bad, nullptr);
    FAIL() << "width 0 rendered";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera.width"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("default.json"), std::string::npos) << e.what();
  }
  RenderRequest bad_threshold = small_request(8, 8);
  bad_threshold.patch.threshold = -1;
  EXPECT_THROW(run_render_job(session, bad_threshold, nullptr), Error);
}

// A loop of jobs pays for the context and the kernel build once: the same runtime and renderer,
// and the same pixels each time.
TEST(RenderJob, SessionIsReusedAcrossJobs)
{
  RenderSession session;
  RenderResult first = run_render_job(session, small_request(32, 32), nullptr);
  ClRuntime* runtime = &session.runtime();
  DeviceRenderer* renderer = &session.renderer();
  for (int i = 0; i < 3; ++i) {
    RenderResult next = run_render_job(session, small_request(32, 32), nullptr);
    EXPECT_EQ(&session.runtime(), runtime);
    EXPECT_EQ(&session.renderer(), renderer);
    ASSERT_EQ(next.image.pixels.size(), first.image.pixels.size());
    for (size_t p = 0; p < next.image.pixels.size(); ++p) {
      ASSERT_EQ(next.image.pixels[p].normal_depth.w, first.image.pixels[p].normal_depth.w) << p;
      ASSERT_EQ(next.image.pixels[p].rgba.x, first.image.pixels[p].rgba.x) << p;
    }
  }
}

// The device starts on its own thread while the job reads its scene (start_runtime): a bad
// scene is still the error a job reports, a bad device selector the error of the first job
// that needs the device, and a started session is the one the jobs use.
TEST(RenderJob, DeviceStartsBesideTheSceneReadAndItsErrorsReachTheJob)
{
  {
    RenderSession bad_device("no such device");
    RenderRequest missing = small_request(8, 8);
    missing.source.scene_path = "/nonexistent/scene.json";
    try {
      run_render_job(bad_device, missing, nullptr);
      FAIL() << "a missing scene rendered";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.json"), std::string::npos) << e.what();
    }
    try {
      run_render_job(bad_device, small_request(8, 8), nullptr);
      FAIL() << "rendered on a device that does not exist";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("device selector 'no such device': no device or platform name"),
                std::string::npos)
          << e.what();
    }
  }
  RenderSession session;
  session.start_runtime();
  EXPECT_TRUE(session.has_runtime());
  ClRuntime* started = &session.runtime();
  RenderResult r = run_render_job(session, small_request(16, 16), nullptr);
  EXPECT_EQ(&session.runtime(), started);
  EXPECT_GT(r.image.stats.hits, 0u);
  EXPECT_EQ(r.device, started->description());
}

// The variant a job expects before its frame is prepared (expected_variant_defines) is the one
// the frame gets: a small scene with a short list and no masks (tile 16), a fluid whose volumes
// turn `sph` into `sum` with masks (tile 8), per-particle colours in ratio mode, device binning.
TEST(RenderJob, ExpectedVariantIsTheVariantOfThePreparedFrame)
{
  Scene def = load_patched_scene({kScene, {}, {}, {}, {}}, {});
  EXPECT_EQ(expected_variant_defines(def, Binning::Auto), variant_defines(prepare_frame(def)));
  EXPECT_EQ(variant_defines(prepare_frame(def)).at("BC_RAY_CAPACITY"), "4");

  ParticleSet fluid;
  fluid.source = "generated fluid block";
  for (int x = 0; x < 12; ++x)
    for (int y = 0; y < 12; ++y)
      for (int z = 0; z < 12; ++z) {
        fluid.positions.push_back({0.05 * x, 0.05 * y, 0.05 * z});
        fluid.velocity.push_back({0.1 * x, 0, 0});
      }
  Scene sph = particle_scene(fluid, 0.1, 1.0);
  sph.field.kernel = BC_KERNEL_CUBIC;
  sph.field.mode = BC_MODE_SPH;
  sph.field.threshold = 0.6;
  sph.render.tile_size = 8;
  sph.camera.width = sph.camera.height = 48;
  std::map<std::string, std::string> expected = expected_variant_defines(sph, Binning::Auto);
  FrameSetup sph_frame = prepare_frame(resolve_job_scene(sph, nullptr));
  EXPECT_EQ(expected, variant_defines(sph_frame));
  EXPECT_EQ(expected.at("BC_MODE"), std::to_string(BC_MODE_SUM));
  EXPECT_EQ(expected.count("BC_FEATURE_PIXEL_MASKS"), 1u);

  Scene coloured = sph;
  coloured.field.mode = BC_MODE_RATIO;
  coloured.material.color_by = "velocity";
  EXPECT_EQ(expected_variant_defines(coloured, Binning::Auto), variant_defines(prepare_frame(coloured)));
  EXPECT_EQ(expected_variant_defines(coloured, Binning::Auto).count("BC_FEATURE_NODE_COLOR"), 1u);
  // Device binning: the render takes the longest list from the device's lists, the host's same.
  EXPECT_EQ(expected_variant_defines(coloured, Binning::Device),
            variant_defines(prepare_frame(coloured, Binning::Device), longest_list(prepare_frame(coloured).bins)));
  EXPECT_EQ(expected_variant_defines(coloured, Binning::Device).count("BC_FEATURE_PIXEL_MASKS"), 0u);
}

// The device's thread loads the expected variant from the program cache while the job reads its
// scene: the render then finds it in memory and makes no program of its own; a wrong expectation
// costs a second program only, and one not in the cache none. The pixels are the same each way.
TEST(RenderJob, VariantLoadsFromTheCacheBesideTheSceneRead)
{
  fs::path dir = fresh_dir("variant_ahead");
  auto png_job = [&](const std::string& name) {
    RenderRequest q = small_request(40, 32);
    q.outputs = {(dir / name).string()};
    q.keep_pixels = false;  // the PNG-only variant
    return q;
  };
  std::string reference;
  {
    RenderSession warm;  // both variants in the on-disk cache
    RenderResult png = run_render_job(warm, png_job("warm.png"), nullptr);
    run_render_job(warm, small_request(40, 32), nullptr);
    reference = file_bytes(dir / "warm.png");
    ASSERT_FALSE(reference.empty());
    EXPECT_NE(png.build_options.find("BC_FEATURE_IMAGE_ONLY"), std::string::npos) << png.build_options;
  }
  {
    RenderSession session;
    RenderResult r = run_render_job(session, png_job("ahead.png"), nullptr);
    EXPECT_TRUE(r.build_loaded_ahead);
    EXPECT_TRUE(r.build_cached);
    EXPECT_EQ(r.session_programs_made, 1u);
    EXPECT_EQ(file_bytes(dir / "ahead.png"), reference);
    RenderResult again = run_render_job(session, png_job("again.png"), nullptr);
    EXPECT_FALSE(again.build_loaded_ahead);  // the second job's variant was in memory already
    EXPECT_EQ(again.session_programs_made, 1u);
  }
  {
    RenderSession session;
    session.start_runtime();
    RenderRequest full = small_request(40, 32);
    Scene scene = load_patched_scene(full.source, full.patch);
    session.expect_variant({expected_variant_defines(scene, Binning::Auto), scene.render.tile_size, false});
    RenderResult r = run_render_job(session, png_job("wrong.png"), nullptr);  // its own expectation comes second
    EXPECT_FALSE(r.build_loaded_ahead);
    EXPECT_EQ(r.session_programs_made, 2u);
    EXPECT_EQ(file_bytes(dir / "wrong.png"), reference);
  }
  {
    RenderSession session;
    session.start_runtime();
    std::map<std::string, std::string> uncached = {{"BC_KERNEL", "0"}, {"BC_MODE", "0"}, {"BC_METHOD", "1"},
                                                   {"BC_RAY_CAPACITY", "4"}, {"BC_TEST_NEVER_BUILT", "1"}};
    session.expect_variant({uncached, 16, true});
    RenderResult r = run_render_job(session, png_job("uncached.png"), nullptr);
    EXPECT_FALSE(r.build_loaded_ahead);
    EXPECT_EQ(r.session_programs_made, 1u);
    EXPECT_EQ(file_bytes(dir / "uncached.png"), reference);
  }
}

// A scene in memory renders as the same scene read from its file.
TEST(RenderJob, SceneInMemoryEqualsSceneFile)
{
  RenderSession session;
  RenderRequest from_file = small_request(24, 24);
  RenderRequest in_memory = small_request(24, 24);
  in_memory.source.scene_path.clear();
  in_memory.source.scene = load_scene(kScene);
  RenderResult a = run_render_job(session, from_file, nullptr), b = run_render_job(session, in_memory, nullptr);
  ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size());
  for (size_t p = 0; p < a.image.pixels.size(); ++p)
    ASSERT_EQ(a.image.pixels[p].normal_depth.w, b.image.pixels[p].normal_depth.w) << p;
  EXPECT_EQ(a.image.stats.hits, b.image.stats.hits);
}

TEST(RenderJob, StatsJsonCarriesTheLogsFigures)
{
  RenderSession session;
  RenderResult r = run_render_job(session, small_request(30, 20), nullptr);
  nlohmann::json j = render_stats_json(r);
  EXPECT_EQ(j["hits"].get<size_t>(), r.image.stats.hits);
  EXPECT_EQ(j["unresolved"].get<size_t>(), r.image.stats.unresolved);
  EXPECT_EQ(j["fell_back"].get<size_t>(), r.image.stats.fell_back);
  EXPECT_EQ(j["rays"].get<size_t>(), 600u);
  EXPECT_DOUBLE_EQ(j["evaluations_per_ray"].get<double>(), r.image.stats.mean_evaluations);
  EXPECT_GT(j["mrays_per_second"].get<double>(), 0);
  EXPECT_EQ(j["camera"]["width"].get<int>(), 30);
  EXPECT_EQ(j["camera"]["position"].size(), 3u);
  EXPECT_EQ(j["scene"]["nodes"].get<size_t>(), r.scene.nodes.size());
  EXPECT_EQ(j["device"].get<std::string>(), session.runtime().description());
  EXPECT_GE(j["seconds"]["job"].get<double>(), j["seconds"]["kernel"].get<double>());
}

TEST(RenderJob, CliStatsJsonMatchesTheExrAndFailsEarlyOnAMissingFolder)
{
  fs::path d = fresh_dir("render_job_stats");
  CliRun ok = run_blobcast_logged("render " + kScene + " --width 36 --height 28 -o " + (d / "x.exr").string() +
                                      " --stats-json " + (d / "stats.json").string(),
                                  test_log(BLOBCAST_TEST_OUTPUT_DIR, "stats_json_"));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  std::ifstream in(d / "stats.json");
  nlohmann::json j = nlohmann::json::parse(in);
  RenderedImage img = read_exr((d / "x.exr").string());
  size_t hits = 0;
  for (const PixelResult& p : img.pixels) hits += p.rgba.w == 1.0f;
  EXPECT_EQ(j["hits"].get<size_t>(), hits);
  EXPECT_EQ(j["scene"]["width"].get<int>(), 36);
  EXPECT_EQ(j["outputs"][0].get<std::string>(), (d / "x.exr").string());

  CliRun missing = run_blobcast_logged("render " + kScene + " --width 8 --height 8 -o " + (d / "y.png").string() +
                                           " --stats-json " + (d / "no" / "stats.json").string(),
                                       test_log(BLOBCAST_TEST_OUTPUT_DIR, "stats_json_"));
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("output folder"), std::string::npos) << missing.output;
  EXPECT_EQ(missing.output.find("rendered in"), std::string::npos) << "failed only after the render";
  EXPECT_FALSE(fs::exists(d / "y.png"));
}

// Misses are Z = inf unless --miss-depth says otherwise; the camera travels with the EXR as
// worldToCamera / worldToNDC, which take every hit point back to its pixel's centre.
TEST(RenderJob, ExrCarriesTheCameraAndInfiniteMissDepth)
{
  fs::path d = fresh_dir("render_job_exr_camera");
  const int w = 40, h = 30;
  std::string size = " --width " + std::to_string(w) + " --height " + std::to_string(h);
  CliRun ok = run_blobcast_logged("render " + kScene + size + " -o " + (d / "inf.exr").string(),
                                  test_log(BLOBCAST_TEST_OUTPUT_DIR, "exr_camera_"));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  CliRun zero = run_blobcast_logged("render " + kScene + size + " --miss-depth 0 -o " + (d / "zero.exr").string(),
                                    test_log(BLOBCAST_TEST_OUTPUT_DIR, "exr_camera_"));
  ASSERT_EQ(zero.exit_code, 0) << zero.output;
  RenderedImage inf = read_exr((d / "inf.exr").string()), z0 = read_exr((d / "zero.exr").string());
  Scene scene = load_scene(kScene);
  const Camera& cam = scene.camera;
  glm::dvec3 f = glm::normalize(cam.look_at - cam.position), r = glm::normalize(glm::cross(f, cam.up)),
             u = glm::cross(r, f);
  double ty = std::tan(cam.fov_y * M_PI / 360.0);

  Imf::InputFile file((d / "inf.exr").string().c_str());
  ASSERT_TRUE(Imf::hasWorldToCamera(file.header()));
  ASSERT_TRUE(Imf::hasWorldToNDC(file.header()));
  const Imath::M44f& to_camera = Imf::worldToCamera(file.header());
  const Imath::M44f& to_ndc = Imf::worldToNDC(file.header());
  size_t hits = 0, misses = 0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const PixelResult& p = inf.pixels[j * w + i];
      if (p.rgba.w != 1.0f) {
        ++misses;
        EXPECT_TRUE(std::isinf(p.normal_depth.w) && p.normal_depth.w > 0) << i << "," << j;
        EXPECT_EQ(z0.pixels[j * w + i].normal_depth.w, 0.0f);
        continue;
      }
      ++hits;
      EXPECT_EQ(z0.pixels[j * w + i].normal_depth.w, p.normal_depth.w);
      // The ray of cl_kernels/ray_math.h's camera: through the pixel's centre.
      double x = (2 * (i + 0.5) / w - 1) * ty * w / h, y = (1 - 2 * (j + 0.5) / h) * ty;
      glm::dvec3 point = cam.position + double(p.normal_depth.w) * glm::normalize(f + x * r + y * u);
      Imath::V3f world(float(point.x), float(point.y), float(point.z)), in_camera, ndc;
      to_camera.multVecMatrix(world, in_camera);
      to_ndc.multVecMatrix(world, ndc);
      EXPECT_NEAR(in_camera.length(), p.normal_depth.w, 1e-4 * p.normal_depth.w) << "the camera at the origin";
      EXPECT_GT(in_camera.z, 0) << "looking down +z";
      EXPECT_NEAR(ndc.x, (i + 0.5) / w, 1e-4) << i << "," << j;
      EXPECT_NEAR(ndc.y, (j + 0.5) / h, 1e-4) << i << "," << j;
    }
  EXPECT_GT(hits, 50u);
  EXPECT_GT(misses, 50u);

  CliRun bad = run_blobcast_logged("render " + kScene + size + " --miss-depth far -o " + (d / "bad.exr").string(),
                                   test_log(BLOBCAST_TEST_OUTPUT_DIR, "exr_camera_"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--miss-depth"), std::string::npos) << bad.output;
}

// resolve_samples on a hand-made 4x2 image of two 2x2 blocks.
TEST(Antialiasing, BlocksAverageColourAndTakeTheNearestHit)
{
  RenderedImage fine;
  fine.width = 4;
  fine.height = 2;
  fine.pixels.resize(8);
  auto set = [&](int i, int j, uint32_t status, float t, float red) {
    PixelResult& p = fine.pixels[j * 4 + i];
    p = PixelResult{};
    p.status = status;
    p.rgba = {red, 0, 0, status == BC_STATUS_NEWTON || status == BC_STATUS_INTERVAL ? 1.0f : 0.0f};
    p.normal_depth = {0, 0, t, t};  // the normal tells which sample was taken
    p.field_evaluations = 4;
    p.flags = status == BC_STATUS_INTERVAL ? BC_FLAG_FELL_BACK : 0;
  };
  // left block: a miss, hits at t 3 and 2 (interval), another miss
  set(0, 0, BC_STATUS_MISS, 0, 0.2f);
  set(1, 0, BC_STATUS_NEWTON, 3, 0.6f);
  set(0, 1, BC_STATUS_INTERVAL, 2, 1.0f);
  set(1, 1, BC_STATUS_MISS, 0, 0.2f);
  // right block: a hit, and an unresolved ray, which the pixel must report
  set(2, 0, BC_STATUS_NEWTON, 1, 1.0f);
  set(3, 0, BC_STATUS_UNRESOLVED, 0, 0.0f);
  set(2, 1, BC_STATUS_NEWTON, 5, 1.0f);
  set(3, 1, BC_STATUS_MISS, 0, 0.0f);
  RenderedImage out = resolve_samples(fine, 2);
  ASSERT_EQ(out.width, 2);
  ASSERT_EQ(out.height, 1);
  const PixelResult &a = out.pixels[0], &b = out.pixels[1];
  EXPECT_FLOAT_EQ(a.rgba.x, 0.5f);
  EXPECT_FLOAT_EQ(a.rgba.w, 0.5f) << "coverage: 2 of 4 rays hit";
  EXPECT_EQ(a.status, unsigned(BC_STATUS_INTERVAL));
  EXPECT_FLOAT_EQ(a.normal_depth.w, 2.0f) << "the nearest hit";
  EXPECT_EQ(a.flags, unsigned(BC_FLAG_FELL_BACK));
  EXPECT_EQ(a.field_evaluations, 4u);
  EXPECT_EQ(b.status, unsigned(BC_STATUS_UNRESOLVED));
  EXPECT_FLOAT_EQ(b.rgba.w, 0.5f);
  EXPECT_THROW(resolve_samples(fine, 3), Error);
  EXPECT_EQ(samples_per_side(16), 4);
  EXPECT_THROW(samples_per_side(8), Error);
  EXPECT_THROW(samples_per_side(0), Error);
  EXPECT_THROW(samples_per_side(81), Error);
}

// --samples 4 at 32x24 is the 64x48 render resolved: the EXR's A the block's hit fraction, Z its
// nearest hit; the silhouette gets fractional coverage.
TEST(Antialiasing, SamplesResolveTheFineRender)
{
  RenderSession session;
  RenderRequest fine_request = small_request(64, 48), aa_request = small_request(32, 24);
  aa_request.samples = 4;
  RenderResult fine = run_render_job(session, fine_request, nullptr), aa = run_render_job(session, aa_request, nullptr);
  ASSERT_EQ(aa.image.width, 32);
  ASSERT_EQ(aa.image.height, 24);
  EXPECT_EQ(aa.image.stats.rays, 64u * 48u);
  EXPECT_EQ(aa.scene.camera.width, 32);
  size_t partial = 0, full = 0;
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 32; ++i) {
      float coverage = 0, nearest = std::numeric_limits<float>::infinity();
      for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
          const PixelResult& p = fine.image.pixels[(2 * j + b) * 64 + 2 * i + a];
          coverage += p.rgba.w / 4;
          if (is_hit(p)) nearest = std::min(nearest, p.normal_depth.w);
        }
      const PixelResult& p = aa.image.pixels[j * 32 + i];
      ASSERT_FLOAT_EQ(p.rgba.w, coverage) << i << "," << j;
      if (std::isfinite(nearest)) ASSERT_EQ(p.normal_depth.w, nearest) << i << "," << j;
      else ASSERT_FALSE(is_hit(p)) << i << "," << j;
      partial += coverage > 0 && coverage < 1;
      full += coverage == 1;
    }
  EXPECT_GT(partial, 10u) << "the silhouette is anti-aliased";
  EXPECT_GT(full, 50u);
}

}  // namespace
}  // namespace bc::test
