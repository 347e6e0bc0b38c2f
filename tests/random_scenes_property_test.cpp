// A randomized property test: many small random scenes, every kernel and mode, rendered on the
// device with the default method and judged by the independent judge: zero wrong pixels.
// The seed is fixed, so `make test` sees the same scenes every run; for longer runs:
//   BLOBCAST_PROPERTY_SEED=7 BLOBCAST_PROPERTY_COUNT=5000 build/bin/blobcast_tests --gtest_filter='RandomScenes*'
// A scene that fails is written to test-output/property-failures/ (a scene file that
// `blobcast render` reads) to be added to the stress corpus.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "judge/independent_judge.h"
#include "judge/reference_compare.h"
#include "scene/scene_writer.h"
#include "test_support.h"

namespace bc::test {
namespace {

namespace fs = std::filesystem;

size_t env_count(const char* name, size_t fallback)
{
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  unsigned long long x = std::strtoull(v, &end, 10);
  if (*end) ADD_FAILURE() << name << "='" << v << "' is not a whole number";
  return static_cast<size_t>(x);
}

#if defined(__SANITIZE_ADDRESS__)
constexpr size_t kDefaultCount = 60;  // the sanitizer build runs the host code ~5x slower
#else
constexpr size_t kDefaultCount = 1000;
#endif

// One random scene: the classes the issue names, drawn per scene.
Scene random_scene(std::mt19937_64& rng, size_t index, std::string& what)
{
  std::uniform_real_distribution<double> u(0, 1);
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<uint64_t>(n)); };
  int kernel = pick(5), mode = pick(2) == 0 ? BC_MODE_SUM : BC_MODE_RATIO;
  double T = 0.15 + 0.7 * u(rng);
  int size = pick(2) == 0 ? 32 : 48;
  Scene s = basic_scene(kernel, mode, T, size, 4, 40);
  s.source = "random scene " + std::to_string(index);
  s.field.sharpness = 2 + 6 * u(rng);

  int count = 1 + pick(pick(4) == 0 ? 300 : 40);
  double scale = std::pow(10.0, -2 + 4 * u(rng));  // the scene's radius scale: four decades
  int layout = pick(4);  // 0 a ball, 1 coincident clusters, 2 a slab, 3 a chain
  std::vector<glm::dvec3> cluster_centres;
  for (int c = 0; c < 1 + pick(4); ++c) cluster_centres.push_back({u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5});
  glm::dvec3 lo(1e300), hi(-1e300);
  for (int k = 0; k < count; ++k) {
    double spread = layout == 1 ? 1e-6 * u(rng) : 1.0;
    glm::dvec3 x;
    if (layout == 1) x = cluster_centres[k % cluster_centres.size()] + spread * glm::dvec3(u(rng), u(rng), u(rng));
    else if (layout == 2) x = {2 * u(rng) - 1, 2 * u(rng) - 1, 0.05 * (u(rng) - 0.5)};
    else if (layout == 3) x = {2.0 * k / count - 1, 0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5)};
    else x = {u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
    double radius = (0.25 + 0.75 * u(rng)) * std::pow(10.0, pick(3) == 0 ? -1 + 2 * u(rng) : 0);  // radii vary 100x in a scene
    double strength = 0.5 + u(rng);
    if (mode == BC_MODE_SUM && pick(4) == 0) strength = -strength;
    s.nodes.push_back({x * scale, radius * scale * (layout == 1 ? 1 : 0.6), strength});
    lo = glm::min(lo, x * scale);
    hi = glm::max(hi, x * scale);
  }
  glm::dvec3 centre = 0.5 * (lo + hi);
  double extent = std::max(glm::length(hi - lo), scale);
  int camera = pick(6);  // 0-2 outside, 3 inside a node, 4 far away, 5 grazing along the slab
  glm::dvec3 dir = glm::normalize(glm::dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) + glm::dvec3(0, 0, 1e-3));
  if (camera == 3) {
    const SceneNode& n = s.nodes[rng() % s.nodes.size()];
    s.camera.position = n.centre + 0.1 * n.radius * dir;
    s.camera.look_at = n.centre + n.radius * glm::dvec3(1, 0.3, 0.1);
  } else if (camera == 4) {
    // 10 to 1000 extents away (up to ~10^5 radii for the small ones): rebased rays
    // (docs/scene-format.md, "Certified in float, and precision far from the camera").
    double distance = extent * std::pow(10.0, 1 + 2 * u(rng));
    s.camera.position = centre + distance * dir;
    s.camera.look_at = centre;
    s.camera.fov_y = std::max(0.5, 2 * std::atan(0.7 * extent / distance) * 180 / M_PI);
  } else if (camera == 5 && layout == 2) {
    s.camera.position = centre + glm::dvec3(2.5 * extent, 0.2 * extent, 0.02 * scale);
    s.camera.look_at = centre;
    s.camera.fov_y = 30;
  } else {
    s.camera.position = centre + 1.8 * extent * dir;
    s.camera.look_at = centre;
  }
  s.camera.up = std::fabs(glm::dot(glm::normalize(s.camera.look_at - s.camera.position), glm::dvec3(0, 1, 0))) > 0.99
                    ? glm::dvec3(1, 0, 0)
                    : glm::dvec3(0, 1, 0);
  const char* layouts[] = {"ball", "coincident clusters", "slab", "chain"};
  const char* cameras[] = {"outside", "outside", "outside", "inside", "far", "grazing"};
  what = std::string(kernel_name(kernel)) + "/" + mode_name(mode) + ", " + std::to_string(count) + " nodes, " +
         layouts[layout] + ", camera " + cameras[camera] + ", scale " + std::to_string(scale);
  return s;
}

TEST(RandomScenes, DefaultMethodHasNoWrongPixelsAgainstTheIndependentJudge)
{
  uint64_t seed = env_count("BLOBCAST_PROPERTY_SEED", 20261216);
  size_t count = env_count("BLOBCAST_PROPERTY_COUNT", kDefaultCount);
  std::mt19937_64 rng(seed);
  fs::path failures = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "property-failures";
  size_t failed = 0, pixels = 0, hits = 0, ambiguous = 0, fell_back = 0;
  for (size_t i = 0; i < count; ++i) {
    std::string what;
    Scene s = random_scene(rng, i, what);
    validate_scene(s);
    ReferenceHits ref = independent_reference(s);
    RenderedImage img = render_device(s);
    ErrorReport e = compare_to_reference(s, img, ref);
    pixels += img.pixels.size();
    hits += ref.exact.hits;
    ambiguous += e.ambiguous;
    fell_back += img.stats.fell_back;
    if (e.wrong || e.unresolved) {
      ++failed;
      fs::create_directories(failures);
      std::string path = (failures / ("seed_" + std::to_string(seed) + "_scene_" + std::to_string(i) + ".json")).string();
      write_scene(s, path);
      ADD_FAILURE() << "scene " << i << " (" << what << "): wrong " << e.wrong << " (hit/miss " << e.wrong_hit_miss
                    << ", later layer " << e.later_layer << ", off surface " << e.off_surface << "), unresolved "
                    << e.unresolved << "; first: pixel " << e.first_wrong % img.width << "," << e.first_wrong / img.width
                    << " " << e.first_wrong_kind << " (" << e.first_wrong_distance << " local radii from F = T), t "
                    << e.first_wrong_t << " against " << e.first_wrong_reference_t
                    << " (median radius " << prepare_frame(s).median_radius << "); written to " << path
                    << " (copy it to tests/data/property_failures/ to keep it in the stress corpus)";
      if (failed >= 20) break;
    }
  }
  std::printf("[ measured ] %zu random scenes (seed %llu): %zu pixels, %zu judge hits, %zu ambiguous, %zu fell back, %zu "
              "scenes with wrong pixels\n",
              count, static_cast<unsigned long long>(seed), pixels, hits, ambiguous, fell_back, failed);
  EXPECT_GT(hits, pixels / 20) << "the scenes must show surfaces";
  EXPECT_LT(ambiguous, pixels / 20) << "pixels the judge leaves undecided";
}

}  // namespace
}  // namespace bc::test
