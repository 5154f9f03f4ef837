// Tests voxel/geometry/shapes.h: lattice placement and the inside tests of docs/method.md#voxel-conventions.
#include "voxel/geometry/shapes.h"

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

ShapeSpec Shape(ShapeSpec::Kind kind, Eigen::Vector3d size) {
  ShapeSpec s;
  s.kind = kind;
  s.size_vox = size;
  return s;
}

TEST(Shapes, EvenBoxHasItsCentreOnAVoxelCorner) {
  const VoxelGrid g = MakeShapeGrid(Shape(ShapeSpec::Kind::kBox, {2, 2, 2}), 1.0, {0, 0, 0});
  EXPECT_EQ(g.dims(), Eigen::Vector3i(2, 2, 2));
  EXPECT_EQ(g.CountOccupied(), 8);
  EXPECT_TRUE(g.VoxelCentre_W_mm({0, 0, 0}).isApprox(Eigen::Vector3d(-0.5, -0.5, -0.5)));
}

TEST(Shapes, SphereOfDiameterSevenHasItsCentreOnAVoxelCentre) {
  const VoxelGrid g = MakeShapeGrid(Shape(ShapeSpec::Kind::kSphere, {7, 7, 7}), 1.0, {1, 2, 3});
  EXPECT_EQ(g.dims(), Eigen::Vector3i(7, 7, 7));
  EXPECT_TRUE(g.VoxelCentre_W_mm({3, 3, 3}).isApprox(Eigen::Vector3d(1, 2, 3)));
  // Count lattice points with i²+j²+k² ≤ 3.5² by brute force.
  int expected = 0;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j)
      for (int k = -3; k <= 3; ++k) expected += (i * i + j * j + k * k) <= 12.25;
  EXPECT_EQ(g.CountOccupied(), expected);
  // Boundary included: (0, 0, 3) is at distance 3 < 3.5, the poles are occupied.
  EXPECT_TRUE(g.occupied(3, 3, 6));
}

TEST(Shapes, LatticeOverrideShiftsTheCentreToACorner) {
  ShapeSpec s = Shape(ShapeSpec::Kind::kSphere, {7, 7, 7});
  s.lattice = Eigen::Vector3i(8, 7, 8);
  const VoxelGrid g = MakeShapeGrid(s, 1.0, {0.5, 0, 0.5});
  EXPECT_EQ(g.dims(), Eigen::Vector3i(8, 7, 8));
  EXPECT_TRUE(g.VoxelCentre_W_mm({0, 0, 0}).isApprox(Eigen::Vector3d(-3.0, -3.0, -3.0)));
}

TEST(Shapes, EllipsoidCountsMatchBruteForce) {
  const VoxelGrid g = MakeShapeGrid(Shape(ShapeSpec::Kind::kEllipsoid, {9, 5, 7}), 1.0, {0, 0, 0});
  EXPECT_EQ(g.dims(), Eigen::Vector3i(9, 5, 7));
  int expected = 0;
  for (int i = -4; i <= 4; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -3; k <= 3; ++k)
        expected += (i * i / 20.25 + j * j / 6.25 + k * k / 12.25) <= 1.0 + 1e-12;
  EXPECT_EQ(g.CountOccupied(), expected);
}

TEST(Shapes, TrackHasAGrooveAlongXInItsTopFace) {
  ShapeSpec s = Shape(ShapeSpec::Kind::kTrack, {15, 6, 21});
  s.track_width_vox = 11;
  s.track_depth_vox = 3;
  const VoxelGrid g = MakeShapeGrid(s, 1.0, {0, 0, 0});
  EXPECT_EQ(g.dims(), Eigen::Vector3i(15, 6, 21));
  // 11 centre columns (k = 5..15) of the top 3 layers (j = 3..5) are removed along all of x.
  EXPECT_EQ(g.CountOccupied(), 15 * 6 * 21 - 15 * 3 * 11);
  EXPECT_FALSE(g.occupied(0, 5, 10));
  EXPECT_FALSE(g.occupied(7, 3, 5));
  EXPECT_TRUE(g.occupied(7, 3, 4));   // side wall
  EXPECT_TRUE(g.occupied(7, 2, 10));  // groove floor
}

TEST(Shapes, TrackGrooveOfLimitedLengthEndsInAWall) {
  ShapeSpec s = Shape(ShapeSpec::Kind::kTrack, {20, 6, 15});
  s.track_width_vox = 7;
  s.track_depth_vox = 2;
  s.track_length_vox = 12;  // x from −10 to +2 (voxel centres −9.5 … 1.5: 12 columns)
  const VoxelGrid g = MakeShapeGrid(s, 1.0, {0, 0, 0});
  EXPECT_EQ(g.CountOccupied(), 20 * 6 * 15 - 12 * 2 * 7);
  EXPECT_FALSE(g.occupied(11, 5, 7));  // x = 1.5: still groove
  EXPECT_TRUE(g.occupied(12, 5, 7));   // x = 2.5: the end wall
}

}  // namespace
}  // namespace jointsynth
