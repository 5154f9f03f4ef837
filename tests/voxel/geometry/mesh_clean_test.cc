// Tests for voxel/geometry/mesh_clean.h: welding, degenerate triangles, the scalar's carry-over, and
// a 0/1 field's iso-1 marching-cubes surface (coincident vertices, zero-area triangles) made clean.
#include "voxel/geometry/mesh_clean.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "voxel/geometry/marching_cubes.h"
#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

TEST(MeshClean, WeldsDropsAndCarriesTheScalar) {
  // Two triangles of the unit square with the shared edge's vertices duplicated (4, 5), a triangle
  // with a repeated vertex and a collinear one.
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 0}, {1, 1, 0}, {2, 2, 0}, {3, 3, 0}};
  m.triangles = {{0, 1, 2}, {4, 5, 3}, {0, 4, 1}, {0, 6, 7}};
  m.vertex_scalar = {0, 0, 0, 0, 1, 0.5f, 0, 0};
  const CleanedMesh c = CleanMesh(m);
  EXPECT_EQ(c.welded_vertices, 2);
  EXPECT_EQ(c.dropped_triangles, 2);  // {0, 4, 1} has vertex 0 twice; {0, 6, 7} is a line
  ASSERT_EQ(c.mesh.vertices.size(), 4u);
  ASSERT_EQ(c.mesh.triangles.size(), 2u);
  EXPECT_EQ(c.mesh.triangles[0], (std::array<int32_t, 3>{0, 1, 2}));
  EXPECT_EQ(c.mesh.triangles[1], (std::array<int32_t, 3>{0, 2, 3}));  // orientation kept
  const std::vector<int32_t> expected_index = {0, 1, 2, 3, 0, 2, -1, -1};
  EXPECT_EQ(c.new_index, expected_index);
  const std::vector<float> expected_scalar = {1, 0, 0.5f, 0};  // the largest of the welded values
  EXPECT_EQ(c.mesh.vertex_scalar, expected_scalar);
  // Triangles: the two kept ones in order, the two dropped ones -1; a per-triangle scalar follows.
  const std::vector<int32_t> expected_triangle = {0, 1, -1, -1};
  EXPECT_EQ(c.new_triangle, expected_triangle);
  const std::vector<float> per_triangle = {0.25f, 0.75f, 9, 9};
  EXPECT_EQ(c.MapTriangleScalar(per_triangle), (std::vector<float>{0.25f, 0.75f}));
}

TEST(MeshClean, TheIsoOneSurfaceOfABoxBecomesClean) {
  ShapeSpec box;
  box.kind = ShapeSpec::Kind::kBox;
  box.size_vox = {6, 4, 5};
  const VoxelGrid grid = MakeShapeGrid(box, 0.5, {0, 0, 0});
  MarchingCubesOptions iso1;
  const TriangleMesh raw = RunMarchingCubes(grid, iso1).mesh;
  const CleanedMesh c = CleanMesh(raw);
  EXPECT_GT(c.welded_vertices, 0) << "a 0/1 field at iso 1 has coincident vertices";
  EXPECT_GT(c.dropped_triangles, 0) << "and zero-area triangles";
  std::set<std::array<double, 3>> positions;
  for (const Eigen::Vector3d& p : c.mesh.vertices) positions.insert({p.x(), p.y(), p.z()});
  EXPECT_EQ(positions.size(), c.mesh.vertices.size());
  double area = 0, raw_area = 0;
  for (const auto& t : c.mesh.triangles) {
    const double a = (c.mesh.vertices[t[1]] - c.mesh.vertices[t[0]]).cross(c.mesh.vertices[t[2]] - c.mesh.vertices[t[0]]).norm() / 2;
    EXPECT_GT(a, 0);
    area += a;
  }
  for (const auto& t : raw.triangles)
    raw_area += (raw.vertices[t[1]] - raw.vertices[t[0]]).cross(raw.vertices[t[2]] - raw.vertices[t[0]]).norm() / 2;
  EXPECT_NEAR(area, raw_area, 1e-9 * raw_area) << "dropping zero-area triangles keeps the area";
  // Still closed: every edge is shared by exactly two triangles.
  std::map<std::pair<int32_t, int32_t>, int> edges;
  for (const auto& t : c.mesh.triangles)
    for (int k = 0; k < 3; ++k) ++edges[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
  for (const auto& [e, n] : edges) EXPECT_EQ(n, 2) << e.first << "-" << e.second;
}

}  // namespace
}  // namespace jointsynth
