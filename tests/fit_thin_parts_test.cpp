// Targets with thin parts (legs, a thin tube, a thin bar, ears and a tail; docs/fitting.md):
// the procedural meshes are closed and as thin as promised, and a 300-node radii-only fit
// keeps every part: as many solid components as the target, and no target point far from
// the fitted surface.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "fit/blob_field.h"
#include "fit/fit_pipeline.h"
#include "fit/mesh_bvh.h"
#include "fit/procedural_meshes.h"

namespace bc::fit {
namespace {

class ProceduralTargetTest : public ::testing::TestWithParam<std::string> {};
class ProceduralFitTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ProceduralTargetTest, MeshIsClosedOrientedAndAsThinAsDeclared)
{
  ProceduralTarget t = procedural_target(GetParam());
  TriangleMesh mesh = procedural_mesh(t);
  MeshSummary s = prepare_mesh(mesh);
  EXPECT_EQ(s.boundary_edges, 0u) << "marching tetrahedra leave no holes";
  EXPECT_FALSE(s.flipped) << "the triangles already face outward";
  EXPECT_EQ(s.components, static_cast<size_t>(t.components));
  EXPECT_NEAR(t.thinnest / s.diagonal(), 0.02, 0.001) << t.description;
  // The declared thinnest point is inside, about half the thin diameter from the surface
  // (the mesh's chords cut within a cell of it).
  MeshBvh bvh(mesh);
  EXPECT_GT(bvh.winding_number(t.thinnest_at), 0.5);
  EXPECT_NEAR(bvh.closest_point(t.thinnest_at).distance, t.thinnest / 2, t.thinnest / 4);
  // The box the shape declares is the mesh's, to within a cell.
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(s.lo[a], t.lo[a], t.thinnest / 4) << "axis " << a;
    EXPECT_NEAR(s.hi[a], t.hi[a], t.thinnest / 4) << "axis " << a;
  }
}

TEST_P(ProceduralFitTest, RadiiOnlyFitWith300NodesKeepsEveryPart)
{
  FitRequest rq;
  rq.target = "procedural:" + GetParam();
  rq.nodes = 300;
  rq.fit.field.kernel = BC_KERNEL_POLY6;
  FitOutcome o = run_fit(rq, nullptr);
  const FitError& e = o.error;
  std::string where;
  for (const glm::dvec3& p : e.component_at) where += " (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + ")";
  EXPECT_EQ(e.components, o.mesh.components) << "fitted solid components, one point in each:" << where;
  // The bounds: no part of the target far from the fit.
  EXPECT_LE(e.target_to_fit.p99, 0.01) << "target->fit 99th percentile, x diagonal";
  EXPECT_LE(e.target_to_fit.max, 0.03) << "target->fit maximum at (" << e.target_to_fit.max_at.x << ", "
                                       << e.target_to_fit.max_at.y << ", " << e.target_to_fit.max_at.z << ")";
  EXPECT_EQ(e.unreached, 0u);
  EXPECT_TRUE(o.warnings.empty()) << o.warnings.front();
  EXPECT_LE(o.nodes_for_thin_parts, 300u);
}

INSTANTIATE_TEST_SUITE_P(FitThinParts, ProceduralTargetTest, ::testing::ValuesIn(procedural_target_names()),
                         [](const auto& info) { return info.param; });
INSTANTIATE_TEST_SUITE_P(FitThinParts, ProceduralFitTest, ::testing::Values("table", "chair", "torus", "dumbbell", "quadruped"),
                         [](const auto& info) { return info.param; });

TEST(FitThinParts, TooFewNodesForTheThinPartsWarnsWithThePlaceAndTheNodesNeeded)
{
  FitRequest rq;
  rq.target = "procedural:quadruped";
  rq.nodes = 30;
  rq.fit.max_iterations = 0;  // the warning comes from the placement
  std::ostringstream warnings;
  FitOutcome o = run_fit(rq, nullptr, &warnings);
  ASSERT_EQ(o.warnings.size(), 1u);
  EXPECT_GT(o.nodes_for_thin_parts, 30u);
  const std::string& w = o.warnings[0];
  EXPECT_NE(w.find("procedural:quadruped: the thinnest part (near "), std::string::npos) << w;
  EXPECT_NE(w.find("needs about " + std::to_string(o.nodes_for_thin_parts) + " nodes"), std::string::npos) << w;
  EXPECT_NE(warnings.str().find("blobcast: warning: " + w), std::string::npos) << warnings.str();
  // The place named is inside the target, on one of its thin parts (legs, ears, tail: at
  // most 0.022 across the radius).
  double x, y, z;
  ASSERT_EQ(std::sscanf(w.c_str() + w.find("(near ") + 6, "%lf, %lf, %lf", &x, &y, &z), 3) << w;
  ProceduralTarget t = procedural_target("quadruped");
  EXPECT_LT(t.sdf({x, y, z}), 0) << w;
  EXPECT_GT(t.sdf({x, y, z}), -0.03) << w;
}

// The seeds that broke a leg off the table before the medial-axis repair (the cover spaces a
// faceted leg's balls unevenly, and the solve accepts a gap few samples see): every part
// stays at these too.
TEST(FitThinParts, TableKeepsEveryLegAtOtherSeeds)
{
  for (uint64_t seed : {3u, 5u, 7u}) {
    FitRequest rq;
    rq.target = "procedural:table";
    rq.nodes = 300;
    rq.seed = seed;
    rq.fit.field.kernel = BC_KERNEL_POLY6;
    FitOutcome o = run_fit(rq, nullptr);
    EXPECT_EQ(o.error.components, o.mesh.components) << "seed " << seed;
    EXPECT_LE(o.error.target_to_fit.p99, 0.01) << "seed " << seed;
    EXPECT_LE(o.error.target_to_fit.max, 0.03) << "seed " << seed;
    EXPECT_EQ(o.join_repair.low_after, 0u) << "seed " << seed;
  }
}

// Two nodes at the ends of a capsule's axis whose fields do not meet in the middle: the
// repair grows them until F >= margin x T along the axis and half-way out to the capsule's
// side, and radii only grow.
TEST(FitThinParts, AxisRepairJoinsABrokenChainAndLeavesAnEndAlone)
{
  FieldSettings field;
  field.kernel = BC_KERNEL_POLY6;
  field.mode = BC_MODE_SUM;
  field.threshold = 0.5;
  const double r = 0.3;  // the capsule's radius: every axis ball's
  std::vector<MedialBall> balls;
  for (int i = 0; i <= 4; ++i) balls.push_back({{0.25 * i, 0, 0}, r, 0});
  std::vector<AxisLink> chain = {{0, 1}, {1, 2}, {2, 3}, {3, 4}};
  const std::vector<SceneNode> before = {{{0, 0, 0}, 0.6, 1}, {{1, 0, 0}, 0.6, 1}};
  ASSERT_LT(BlobField(field, before).value({0.5, 0, 0}), field.threshold) << "the chain starts broken";

  std::vector<SceneNode> nodes = before;
  JoinRepair j = repair_axis_joins(field, nodes, balls, chain, 1.05, 10.0);
  EXPECT_GE(j.broken_links, 1u);
  EXPECT_GT(j.low_before, 0u);
  EXPECT_EQ(j.low_after, 0u);
  EXPECT_GE(j.nodes_grown, 1u);
  BlobField after(field, nodes);
  for (int k = 0; k <= 40; ++k) {
    double x = k / 40.0;
    EXPECT_GE(after.value({x, 0, 0}), 1.05 * field.threshold * (1 - 1e-9)) << "on the axis at x = " << x;
    EXPECT_GE(after.value({x, 0.5 * r, 0}), field.threshold) << "half-way to the side at x = " << x;
  }
  for (size_t i = 0; i < nodes.size(); ++i) {
    EXPECT_GE(nodes[i].radius, before[i].radius);
    EXPECT_EQ(nodes[i].centre, before[i].centre);
  }

  // The same chain ending at the middle ball: nothing good lies beyond the break (an end of
  // the axis the fit rounds off), so nothing grows.
  std::vector<SceneNode> end_nodes = {before[0]};
  std::vector<AxisLink> to_middle = {{0, 1}, {1, 2}};
  JoinRepair none = repair_axis_joins(field, end_nodes, balls, to_middle, 1.05, 10.0);
  EXPECT_EQ(none.broken_links, 0u);
  EXPECT_EQ(none.nodes_grown, 0u);
  EXPECT_EQ(end_nodes[0].radius, before[0].radius);
}

// The torus placed (no solve) with `nodes` nodes from `surface_samples` surface samples.
FitRequest torus_placement(int nodes, int surface_samples)
{
  FitRequest rq;
  rq.target = "procedural:torus";
  rq.nodes = nodes;
  rq.sampling.surface_samples = surface_samples;
  rq.fit.max_iterations = 0;
  return rq;
}

TEST(FitThinParts, MoreNodesThanInscribedBallsRaiseTheSurfaceSamples)
{
  // The thin torus's 300 surface samples give fewer inscribed balls than 500 nodes: the
  // pipeline samples more surface instead of refusing.
  FitRequest rq = torus_placement(500, 300);
  std::ostringstream progress;
  FitOutcome o = run_fit(rq, &progress);
  EXPECT_EQ(o.surface_samples_raised_from, 300u);
  EXPECT_GT(o.surface_samples, 500u);
  EXPECT_GE(o.candidates, 500u);
  EXPECT_EQ(o.result.nodes.size(), 500u);
  EXPECT_NE(progress.str().find("--nodes 500 needs more than the "), std::string::npos) << progress.str();
  EXPECT_NE(fit_report_json(rq, o).find("\"surface_raised_from\": 300"), std::string::npos);
}

TEST(FitThinParts, NodesBeyondWhatRaisedSamplesGiveAreRefused)
{
  try {
    run_fit(torus_placement(5000, 200), nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("procedural:torus: --nodes 5000 exceeds the "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("raise --samples"), std::string::npos) << e.what();
  }
}

TEST(FitThinParts, UnknownProceduralTargetNamesTheKnownOnes)
{
  try {
    procedural_target("octopus");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("procedural:octopus: unknown procedural target (known: table, chair"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace bc::fit
