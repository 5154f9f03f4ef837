// CheckClosedMesh (voxel/distance/closed_mesh.h): a valid closed mesh's summary against counts known
// in closed form, and each defect named in the error.
#include "voxel/distance/closed_mesh.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "tests/voxel/distance/distance_reference.h"

namespace jointsynth {
namespace {

using distance_test::BoxMesh;
using distance_test::IcoSphere;

std::string ErrorOf(const TriangleMesh& mesh) {
  const Expected<ClosedMeshSummary> r = CheckClosedMesh(mesh);
  return r.ok() ? std::string("ok") : r.error().ToString();
}

TEST(ClosedMesh, BoxSummary) {
  const Expected<ClosedMeshSummary> r = CheckClosedMesh(BoxMesh(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(5, 4, 3)));
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->vertices, 8);
  EXPECT_EQ(r->triangles, 12);
  EXPECT_EQ(r->edges, 18);  // 3F/2 on a closed triangle mesh
  EXPECT_EQ(r->components, 1);
  EXPECT_EQ(r->zero_area_triangles, 0);
  EXPECT_NEAR(r->volume_mm3, 10.0 * 8.0 * 6.0, 1e-9);
}

TEST(ClosedMesh, TwoSpheresAreTwoComponents) {
  TriangleMesh a = IcoSphere(2, 3.0, Eigen::Vector3d::Zero());
  const TriangleMesh b = IcoSphere(2, 2.0, Eigen::Vector3d(10, 0, 0));
  const int32_t offset = static_cast<int32_t>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  const Expected<ClosedMeshSummary> r = CheckClosedMesh(a);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->components, 2);
  EXPECT_EQ(r->triangles, 2 * 320);
  // Euler: V − E + F = 2 per sphere.
  EXPECT_EQ(r->vertices - r->edges + r->triangles, 4);
  // Inscribed polyhedra: a little below 4/3 π (27 + 8).
  EXPECT_LT(r->volume_mm3, 4.0 / 3.0 * std::numbers::pi * 35.0);
  EXPECT_GT(r->volume_mm3, 0.95 * 4.0 / 3.0 * std::numbers::pi * 35.0);
}

TEST(ClosedMesh, Defects) {
  const TriangleMesh box = BoxMesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  EXPECT_EQ(ErrorOf(TriangleMesh{}), "mesh: has no triangles; a signed distance needs a closed surface");

  TriangleMesh bad_index = box;
  bad_index.triangles[3][1] = 8;
  EXPECT_EQ(ErrorOf(bad_index), "mesh: triangle 3 has vertex index 8, expected one in [0, 8)");

  TriangleMesh nan = box;
  nan.vertices[5].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ErrorOf(nan), "mesh: vertex 5 is not finite");

  TriangleMesh repeated = box;
  repeated.triangles[2] = {4, 4, 7};
  EXPECT_EQ(ErrorOf(repeated), "mesh: triangle 2 repeats a vertex (4, 4, 7)");

  TriangleMesh open = box;
  open.triangles.pop_back();
  EXPECT_NE(ErrorOf(open).find("mesh: is open: 3 edges belong to one triangle only (first: edge ("), std::string::npos)
      << ErrorOf(open);

  TriangleMesh flipped_one = box;
  std::swap(flipped_one.triangles[0][1], flipped_one.triangles[0][2]);
  EXPECT_NE(ErrorOf(flipped_one).find("mesh: is inconsistently oriented: 3 edges are run in the same direction by both its triangles"),
            std::string::npos)
      << ErrorOf(flipped_one);

  TriangleMesh inside_out = box;
  for (auto& t : inside_out.triangles) std::swap(t[1], t[2]);
  EXPECT_NE(ErrorOf(inside_out).find("mesh: is inside out: its enclosed volume is -8 mm^3"), std::string::npos)
      << ErrorOf(inside_out);

  // A fin: a third triangle on one of the box's edges (0–1) closed into a thin tetrahedron-like
  // flap makes that edge shared by more than two triangles.
  TriangleMesh fin = box;
  fin.vertices.push_back(Eigen::Vector3d(0.0, -3.0, -3.0));
  fin.triangles.push_back({0, 1, 8});
  fin.triangles.push_back({1, 0, 8});
  EXPECT_NE(ErrorOf(fin).find("mesh: is non-manifold: 1 edge is shared by more than two triangles (first: edge (0, 1), "
                              "shared by 4 triangles)"),
            std::string::npos)
      << ErrorOf(fin);
}

TEST(ClosedMesh, TwoBoxesTouchingAtACornerAreNonManifold) {
  // Two cubes sharing vertex 7 of the first (its + + + corner) and nothing else.
  TriangleMesh a = BoxMesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  const TriangleMesh b = BoxMesh(Eigen::Vector3d(2, 2, 2), Eigen::Vector3d::Ones());
  std::vector<int32_t> map(8);
  for (int i = 0; i < 8; ++i) {
    if (i == 0) {
      map[i] = 7;  // b's − − − corner is a's + + + corner
    } else {
      map[i] = static_cast<int32_t>(a.vertices.size());
      a.vertices.push_back(b.vertices[i]);
    }
  }
  for (const auto& t : b.triangles) a.triangles.push_back({map[t[0]], map[t[1]], map[t[2]]});
  EXPECT_EQ(ErrorOf(a), "mesh: is non-manifold at vertex 7: its 12 triangles form more than one fan (surfaces touching at a point)");
}

}  // namespace
}  // namespace jointsynth
