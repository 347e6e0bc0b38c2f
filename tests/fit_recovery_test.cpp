// The fit end to end on targets with known answers: radii of a blob-generated target,
// a sphere and a capsule against their analytic surfaces, and determinism for a seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "fit/blob_field.h"
#include "fit/fit_metrics.h"
#include "fit/fit_pipeline.h"
#include "fit/fit_problem.h"
#include "fit/mesh_bvh.h"
#include "fit/node_placement.h"
#include "fit_test_meshes.h"
#include "scene/scene_writer.h"

namespace bc::fit {
namespace {

namespace fs = std::filesystem;

std::string write_obj(const TriangleMesh& m, const std::string& name)
{
  fs::path d = fs::path(BLOBCAST_TEST_OUTPUT_DIR) / "fit_recovery";
  fs::create_directories(d);
  fs::path p = d / name;
  std::ofstream(p) << test::obj_text(m);
  return p.string();
}

// Samples of a known field's own iso-surface: points on F = T with normals -grad F / |grad F|,
// and points inside (F > T) and outside.
FitSamples samples_of_field(const BlobField& f, glm::dvec3 lo, glm::dvec3 hi, size_t surface, size_t volume)
{
  FitSamples s;
  s.lo = lo, s.hi = hi, s.diagonal = glm::length(hi - lo);
  IsoSurfacePoints iso = iso_surface_points(f, lo, hi, glm::length(hi - lo) / 60, 2);
  size_t step = std::max<size_t>(1, iso.points.size() / surface);
  for (size_t i = 0; i < iso.points.size(); i += step) {
    glm::dvec3 g;
    f.value_gradient(iso.points[i], g);
    s.surface.push_back({iso.points[i], -glm::normalize(g)});
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  while (s.volume.size() < volume) {
    glm::dvec3 p = lo + glm::dvec3(u(rng), u(rng), u(rng)) * (hi - lo);
    glm::dvec3 g;
    double e = f.value_gradient(p, g) - f.threshold();
    double depth = glm::length(g) > 0 ? std::fabs(e) / glm::length(g) : s.diagonal;
    if (depth < 0.005 * s.diagonal) continue;
    s.volume.push_back({p, e > 0 ? 1 : -1, depth});
  }
  return s;
}

void recover_radii(int kernel, int mode, double threshold)
{
  FieldSettings field;
  field.kernel = kernel;
  field.mode = mode;
  field.threshold = threshold;
  std::vector<SceneNode> truth = {{{0, 0, 0}, 1.0, 1.0},     {{0.9, 0.2, 0}, 0.8, 1.0}, {{-0.8, 0.3, 0.2}, 0.7, 1.0},
                                  {{0.2, 0.8, -0.3}, 0.6, 1.0}, {{0.1, -0.7, 0.4}, 0.9, 1.0}};
  BlobField f(field, truth);
  glm::dvec3 lo = f.support_lo(), hi = f.support_hi();
  FitSamples samples = samples_of_field(f, lo, hi, 1500, 1500);
  std::vector<SceneNode> start = truth;
  const double perturb[] = {1.15, 0.9, 1.1, 0.85, 1.12};
  for (size_t i = 0; i < start.size(); ++i) start[i].radius *= perturb[i];
  FitOptions o;
  o.field = field;
  o.max_iterations = 60;
  o.threads = 2;
  FitResult r = fit_nodes(samples, start, o, nullptr);
  for (size_t i = 0; i < truth.size(); ++i)
    EXPECT_NEAR(r.nodes[i].radius / truth[i].radius, 1.0, 1e-5)
        << kernel_name(kernel) << "/" << mode_name(mode) << " node " << i << " after " << r.iterations << " iterations";
}

TEST(FitRecovery, KnownRadiiOfABlobGeneratedTargetSum) { recover_radii(BC_KERNEL_POLY6, BC_MODE_SUM, 0.5); }
TEST(FitRecovery, KnownRadiiOfABlobGeneratedTargetRatio) { recover_radii(BC_KERNEL_WYVILL, BC_MODE_RATIO, 0.3); }

TEST(FitRecovery, SphereWithinItsTessellationError)
{
  // One node at the sphere's centre has a spherical iso-surface: its radius can be off the
  // analytic 1 by no more than the mesh's chord error (the mesh lies between r - sagitta and r).
  TriangleMesh m = test::icosphere({0, 0, 0}, 1.0, 4);
  MeshSummary summary = prepare_mesh(m);
  MeshBvh bvh(m);
  double sagitta = 0;
  for (const auto& t : m.triangles)
    sagitta = std::max(sagitta, 1 - glm::length((m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0));
  SamplingOptions so;
  so.surface_samples = so.volume_samples = 2000;
  FitSamples samples = sample_target(bvh, summary, so);
  FitOptions o;
  o.field.kernel = BC_KERNEL_BLOB;
  std::vector<SceneNode> nodes = nodes_at_centres(o.field, bvh, {{0, 0, 0}}, 0.7, 0.01);
  FitResult r = fit_nodes(samples, nodes, o, nullptr);
  double solo = r.nodes[0].radius * std::sqrt(1 - std::sqrt(0.5));  // (1 - q)^2 = T = 0.5
  EXPECT_LE(std::fabs(solo - 1), sagitta) << "sagitta " << sagitta;
  FitError e = measure_fit(BlobField(o.field, r.nodes), bvh, summary.lo, summary.hi, MetricOptions{});
  double L = summary.diagonal();
  EXPECT_LE(e.hausdorff, (2 * sagitta + 1e-9) / L);
  EXPECT_LE(e.rms, (2 * sagitta) / L);
}

FitRequest capsule_request(const std::string& target, uint64_t seed)
{
  FitRequest rq;
  rq.target = target;
  rq.nodes = 16;
  rq.seed = seed;
  rq.fit.field.kernel = BC_KERNEL_POLY6;
  rq.fit.fit_centres = true;
  rq.fit.max_iterations = 60;
  rq.sampling.surface_samples = rq.sampling.volume_samples = 3000;
  rq.metrics.target_samples = 5000;
  rq.metrics.grid_resolution = 100;
  return rq;
}

TEST(FitRecovery, CapsuleWithinAnAnalyticBound)
{
  const double half = 1.0, radius = 0.5;
  std::string path = write_obj(test::capsule(half, radius, 64, 16, 32), "capsule.obj");
  FitOutcome o = run_fit(capsule_request(path, 1), nullptr);
  // The fitted surface against the analytic capsule (not the mesh): every grid-edge point of
  // F = T within 1% of the diagonal of |x - segment| = r, and 0.3% RMS.
  double L = o.mesh.diagonal();
  BlobField f(o.scene.field, o.scene.nodes);
  IsoSurfacePoints iso = iso_surface_points(f, f.support_lo(), f.support_hi(), L / 120, 2);
  ASSERT_GT(iso.points.size(), 1000u);
  double worst = 0, sum2 = 0;
  for (const glm::dvec3& p : iso.points) {
    double d = std::fabs(test::capsule_distance(p, half, radius));
    worst = std::max(worst, d);
    sum2 += d * d;
  }
  EXPECT_LE(worst / L, 0.01);
  EXPECT_LE(std::sqrt(sum2 / iso.points.size()) / L, 0.003);
  EXPECT_LE(o.error.hausdorff, 0.01);
}

TEST(FitRecovery, SameSeedSameSceneDifferentSeedDifferentScene)
{
  std::string path = write_obj(test::capsule(1.0, 0.5, 48, 12, 24), "capsule_seed.obj");
  FitRequest rq = capsule_request(path, 7);
  rq.fit.max_iterations = 15;
  rq.sampling.surface_samples = rq.sampling.volume_samples = 1500;
  rq.metrics.target_samples = 1000;
  rq.metrics.grid_resolution = 40;
  std::string a = scene_to_json(run_fit(rq, nullptr).scene);
  std::string b = scene_to_json(run_fit(rq, nullptr).scene);
  EXPECT_EQ(a, b);
  rq.seed = 8;
  EXPECT_NE(scene_to_json(run_fit(rq, nullptr).scene), a);
}

}  // namespace
}  // namespace bc::fit
