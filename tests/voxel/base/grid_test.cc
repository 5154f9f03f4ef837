// Tests the conventions written down in voxel/base/grid.h.
#include "voxel/base/grid.h"

#include <gtest/gtest.h>

#include "voxel/base/body.h"

namespace jointsynth {
namespace {

TEST(VoxelGrid, LinearIndexRunsXFastest) {
  VoxelGrid g({3, 4, 5}, 0.5);
  EXPECT_EQ(g.LinearIndex(0, 0, 0), 0);
  EXPECT_EQ(g.LinearIndex(1, 0, 0), 1);
  EXPECT_EQ(g.LinearIndex(0, 1, 0), 3);
  EXPECT_EQ(g.LinearIndex(0, 0, 1), 12);
  EXPECT_EQ(g.size(), 60);
}

TEST(VoxelGrid, CentresAreAtIndexTimesEdgeThenPlaced) {
  Eigen::Isometry3d X_WG = Eigen::Isometry3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  X_WG.translation() = Eigen::Vector3d(10, 20, 30);
  VoxelGrid g({3, 3, 3}, 0.5, X_WG);
  EXPECT_TRUE(g.VoxelCentre_G_mm({2, 1, 0}).isApprox(Eigen::Vector3d(1.0, 0.5, 0.0)));
  // Rotating +x onto +y: (1, 0.5, 0) -> (-0.5, 1, 0), then translate.
  EXPECT_TRUE(g.VoxelCentre_W_mm({2, 1, 0}).isApprox(Eigen::Vector3d(9.5, 21.0, 30.0)));
}

TEST(VoxelGrid, OutOfBoundsIsEmptyAndCentreOfMassIsTheMean) {
  VoxelGrid g({4, 4, 4}, 2.0);
  g.Set({0, 0, 0}, true);
  g.Set({3, 1, 2}, true);
  EXPECT_FALSE(g.occupied(-1, 0, 0));
  EXPECT_FALSE(g.occupied(4, 0, 0));
  EXPECT_EQ(g.CountOccupied(), 2);
  EXPECT_DOUBLE_EQ(g.OccupiedVolume_mm3(), 16.0);
  EXPECT_TRUE(g.CentreOfMass_W_mm().isApprox(Eigen::Vector3d(3.0, 1.0, 2.0)));
}

TEST(BrickIndex, GroupsVoxelsByBrickWithTightBounds) {
  VoxelGrid g({20, 9, 3}, 1.0);
  g.Set({1, 1, 1}, true);
  g.Set({7, 8, 2}, true);   // brick (0, 1, 0)
  g.Set({19, 0, 0}, true);  // brick (2, 0, 0), at the grid boundary
  g.Set({2, 3, 0}, true);   // brick (0, 0, 0)
  const BrickIndex index = BrickIndex::Build(g);
  ASSERT_EQ(index.bricks().size(), 3u);
  EXPECT_EQ(index.bricks()[0].brick_ijk, Eigen::Vector3i(0, 0, 0));
  EXPECT_EQ(index.bricks()[0].count, 2);
  EXPECT_EQ(index.bricks()[0].lo, Eigen::Vector3i(1, 1, 0));
  EXPECT_EQ(index.bricks()[0].hi, Eigen::Vector3i(2, 3, 1));
  EXPECT_EQ(index.bricks()[1].brick_ijk, Eigen::Vector3i(2, 0, 0));
  EXPECT_EQ(index.bricks()[2].brick_ijk, Eigen::Vector3i(0, 1, 0));
  EXPECT_EQ(index.voxels().size(), 4u);
}

TEST(VoxelBody, PaddedOccupancyHasAZeroBorder) {
  VoxelGrid g({2, 2, 2}, 1.0);
  g.Set({0, 0, 0}, true);
  g.Set({1, 1, 1}, true);
  const VoxelBody b("b", g);
  EXPECT_EQ(b.padded_dims(), Eigen::Vector3i(4, 4, 4));
  EXPECT_EQ(b.padded()[b.PaddedIndex(0, 0, 0)], 1);
  EXPECT_EQ(b.padded()[b.PaddedIndex(1, 1, 1)], 1);
  EXPECT_EQ(b.padded()[b.PaddedIndex(-1, -1, -1)], 0);
  EXPECT_EQ(b.padded()[b.PaddedIndex(2, 2, 2)], 0);
  int total = 0;
  for (uint8_t v : b.padded()) total += v;
  EXPECT_EQ(total, 2);
}

}  // namespace
}  // namespace jointsynth
