// Target meshes: parsing (OBJ, PLY), the checks that refuse unusable meshes, and the BVH's
// distances and winding numbers against a sphere's analytic answers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "fit/mesh_bvh.h"
#include "fit/triangle_mesh.h"
#include "fit_test_meshes.h"

namespace bc::fit {
namespace {

std::string error_of(const std::function<void()>& f)
{
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(FitMesh, ParsesObjWithSlashesNegativeIndicesAndPolygons)
{
  TriangleMesh m = parse_obj("# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\nf -4 -2 -1\n", "q.obj");
  ASSERT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.triangles[1], (std::array<uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (std::array<uint32_t, 3>{0, 2, 3}));
}

TEST(FitMesh, ObjErrorsNameTheFileAndLine)
{
  EXPECT_NE(error_of([] { parse_obj("v 0 0 0\nf 1 2 3\n", "bad.obj"); }).find("bad.obj:2: face refers to vertex 2"), std::string::npos);
  EXPECT_NE(error_of([] { parse_obj("v 0 zero 0\n", "bad.obj"); }).find("bad.obj:1: vertex coordinate 'zero'"), std::string::npos);
  EXPECT_NE(error_of([] { load_mesh("/nonexistent/x.obj"); }).find("/nonexistent/x.obj: cannot open the mesh file (no such file)"),
            std::string::npos);
  EXPECT_NE(error_of([] { load_mesh("x.stl"); }).find("x.stl: unsupported mesh format '.stl'"), std::string::npos);
}

TEST(FitMesh, PrepareRefusesEmptyNonFiniteNonManifoldAndFlatMeshes)
{
  auto prepare = [](const std::string& text) {
    TriangleMesh m = parse_obj(text, "m.obj");
    prepare_mesh(m);
  };
  EXPECT_NE(error_of([&] { prepare("v 0 0 0\nv 1 0 0\n"); }).find("m.obj: the mesh is empty"), std::string::npos);
  EXPECT_NE(error_of([&] { prepare("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"); }).find("m.obj: vertex 2 is not finite"),
            std::string::npos);
  // Three triangles on one edge.
  EXPECT_NE(error_of([&] { prepare("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n"); })
                .find("m.obj: non-manifold mesh: the edge between vertices"),
            std::string::npos);
  EXPECT_NE(error_of([&] { prepare("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 1 2 4\n"); })
                .find("inconsistently oriented"),
            std::string::npos);
  EXPECT_NE(error_of([&] { prepare("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"); }).find("encloses no volume"), std::string::npos);
}

TEST(FitMesh, PrepareTurnsInwardMeshesOutward)
{
  TriangleMesh m = test::icosphere({0, 0, 0}, 1, 2);
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  MeshSummary s = prepare_mesh(m);
  EXPECT_TRUE(s.flipped);
  EXPECT_GT(s.volume, 4.0);  // a bit under 4/3 pi
  EXPECT_EQ(s.boundary_edges, 0u);
  MeshBvh bvh(m);
  EXPECT_NEAR(bvh.winding_number({0.1, 0.2, 0.1}), 1.0, 0.02);
}

TEST(FitMesh, PlyAsciiMatchesObj)
{
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  TriangleMesh m = parse_ply_mesh(ply, "tet.ply");
  ASSERT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 4u);
  MeshSummary s = prepare_mesh(m);
  EXPECT_NEAR(s.volume, 1.0 / 6, 1e-12);
  EXPECT_NE(error_of([] {
              parse_ply_mesh("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                             "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n3 0 1 2\n",
                             "bad.ply");
            }).find("bad.ply"),
            std::string::npos);
}

TEST(FitMesh, BvhDistancesAndWindingNumbersMatchTheSphere)
{
  TriangleMesh m = test::icosphere({0.2, -0.1, 0.3}, 0.7, 4);
  prepare_mesh(m);
  MeshBvh bvh(m);
  // The mesh's chord error bounds how far it lies inside the sphere.
  double sagitta = 0;
  for (const auto& t : m.triangles) {
    glm::dvec3 c = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
    sagitta = std::max(sagitta, 0.7 - glm::length(c - glm::dvec3(0.2, -0.1, 0.3)));
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 300; ++i) {
    glm::dvec3 p = glm::dvec3(0.2, -0.1, 0.3) + glm::dvec3(u(rng), u(rng), u(rng));
    double analytic = std::fabs(glm::length(p - glm::dvec3(0.2, -0.1, 0.3)) - 0.7);
    double d = bvh.closest_point(p).distance;
    EXPECT_NEAR(d, analytic, sagitta + 1e-12);
    double r = glm::length(p - glm::dvec3(0.2, -0.1, 0.3));
    // The dipole far field is approximate: a few percent, far from the 0.5 that decides.
    if (std::fabs(r - 0.7) > 0.02) {
      EXPECT_NEAR(bvh.winding_number(p), r < 0.7 ? 1.0 : 0.0, 0.03) << r;
    }
  }
  MeshBvh::RayHit hit;
  ASSERT_TRUE(bvh.intersect({0.2, -0.1, 3}, {0, 0, -1}, hit));
  EXPECT_NEAR(hit.t, 3 - 0.3 - 0.7, sagitta + 1e-12);
}

}  // namespace
}  // namespace bc::fit
