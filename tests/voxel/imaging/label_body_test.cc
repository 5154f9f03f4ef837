// Tests voxel/imaging/label_body.h: occupied grid voxels sit exactly on the label map's voxels of those
// labels (checked through the map's own index-to-world map), so bodies keep their relative pose.
#include "voxel/imaging/label_body.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

// A 20×18×16 map with two boxes (labels 1 and 2) and a ball (label 3).
LabelImage TwoBodies(const Eigen::Vector3d& spacing, const Eigen::Matrix3d& direction) {
  LabelImage img;
  img.geometry.dims = {20, 18, 16};
  img.geometry.spacing_mm = spacing;
  img.geometry.origin_mm = {31.5, -12.25, 8.0};
  img.geometry.direction = direction;
  img.data.assign(img.geometry.size(), 0);
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 18; ++j)
      for (int i = 0; i < 20; ++i) {
        if (i >= 2 && i <= 7 && j >= 3 && j <= 12 && k >= 1 && k <= 5) img.at(i, j, k) = 1;
        if (i >= 9 && i <= 19 && j >= 0 && j <= 6 && k >= 8 && k <= 14) img.at(i, j, k) = 2;
        if ((Eigen::Vector3d(i, j, k) - Eigen::Vector3d(14, 13, 4)).norm() <= 3.2) img.at(i, j, k) = 3;
      }
  return img;
}

Eigen::Matrix3d Rotation() {
  return Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -1, 0.4).normalized()).toRotationMatrix();
}

int64_t CountLabel(const LabelImage& img, int label) {
  int64_t n = 0;
  for (uint16_t v : img.data) n += v == label;
  return n;
}

// Every occupied grid voxel's world centre is the centre of a map voxel holding one of `labels`
// (to 1e-9 voxel), and the counts agree: the body is exactly the labelled voxels, in place.
void ExpectExactlyTheLabelledVoxels(const VoxelGrid& grid, const LabelImage& map,
                                    std::vector<int> labels) {
  int64_t count = 0;
  for (int k = 0; k < grid.dims().z(); ++k)
    for (int j = 0; j < grid.dims().y(); ++j)
      for (int i = 0; i < grid.dims().x(); ++i) {
        if (!grid.occupied(i, j, k)) continue;
        ++count;
        const Eigen::Vector3d x = map.geometry.WorldToIndex(grid.VoxelCentre_W_mm({i, j, k}));
        const Eigen::Vector3d r = x.array().round();
        ASSERT_LT((x - r).cwiseAbs().maxCoeff(), 1e-9) << x.transpose();
        const int label = map.at(static_cast<int>(r.x()), static_cast<int>(r.y()), static_cast<int>(r.z()));
        ASSERT_NE(std::find(labels.begin(), labels.end(), label), labels.end()) << label;
      }
  int64_t expected = 0;
  for (int l : labels) expected += CountLabel(map, l);
  EXPECT_EQ(count, expected);
}

void ExpectCroppedWithOneVoxelMargin(const VoxelGrid& grid) {
  Eigen::Vector3i lo, hi;
  grid.OccupiedBounds(&lo, &hi);
  EXPECT_EQ(lo, Eigen::Vector3i(1, 1, 1));
  EXPECT_EQ(hi, grid.dims() - Eigen::Vector3i(2, 2, 2));
}

TEST(GridFromLabels, BodiesSitExactlyOnTheirVoxelsAndKeepTheirRelativePose) {
  const LabelImage map = TwoBodies(Eigen::Vector3d::Constant(0.5), Rotation());
  const int l1[] = {1}, l2[] = {2};
  auto a = GridFromLabels(map, l1, 0.5, "map.nii.gz");
  auto b = GridFromLabels(map, l2, 0.5, "map.nii.gz");
  ASSERT_TRUE(a.ok()) << a.error().ToString();
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  ExpectExactlyTheLabelledVoxels(*a, map, {1});
  ExpectExactlyTheLabelledVoxels(*b, map, {2});
  ExpectCroppedWithOneVoxelMargin(*a);
  ExpectCroppedWithOneVoxelMargin(*b);
  EXPECT_EQ(a->dims(), Eigen::Vector3i(6 + 2, 10 + 2, 5 + 2));
  // Relative pose: same rotation; translation difference = D·h·(lo_b − lo_a) = D·0.5·(7, −3, 7).
  const Eigen::Isometry3d X_AB = a->X_WG().inverse() * b->X_WG();
  EXPECT_LT((X_AB.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((X_AB.translation() - 0.5 * Eigen::Vector3d(7, -3, 7)).norm(), 1e-9);
  EXPECT_LT((a->X_WG().linear() - map.geometry.direction).norm(), 1e-15);
}

TEST(GridFromLabels, MergesLabelsAndMakesLeftHandedScansRightHanded) {
  Eigen::Matrix3d mirror = Rotation();
  mirror.col(1) *= -1;  // det −1
  const LabelImage map = TwoBodies(Eigen::Vector3d::Constant(0.8), mirror);
  const int labels[] = {1, 3};
  auto g = GridFromLabels(map, labels, 0.8, "map.nii.gz");
  ASSERT_TRUE(g.ok()) << g.error().ToString();
  EXPECT_NEAR(g->X_WG().linear().determinant(), 1.0, 1e-12);
  ExpectExactlyTheLabelledVoxels(*g, map, {1, 3});
  ExpectCroppedWithOneVoxelMargin(*g);
}

TEST(GridFromLabels, NonCubicMapsAreResampledByNearestNeighbour) {
  const LabelImage map = TwoBodies(Eigen::Vector3d(0.625, 0.625, 1.05), Rotation());
  const int l2[] = {2};
  const double h = 0.5;
  auto g = GridFromLabels(map, l2, h, "map.nii.gz");
  ASSERT_TRUE(g.ok()) << g.error().ToString();
  EXPECT_DOUBLE_EQ(g->voxel_mm(), h);
  ExpectCroppedWithOneVoxelMargin(*g);
  // Each grid voxel is occupied iff the map voxel nearest to its centre has label 2 (brute force
  // through WorldToIndex; grid voxels whose centre falls outside the map must be empty). At an
  // exact tie between two map voxels (this lattice has many: x = 9.5 + 0.8·m) either is accepted,
  // since the rounding of a computed .5 depends on the arithmetic path.
  int64_t mismatches = 0;
  for (int k = 0; k < g->dims().z(); ++k)
    for (int j = 0; j < g->dims().y(); ++j)
      for (int i = 0; i < g->dims().x(); ++i) {
        const Eigen::Vector3d x = map.geometry.WorldToIndex(g->VoxelCentre_W_mm({i, j, k}));
        bool can_be_on = false, can_be_off = false;
        for (int c = 0; c < 8; ++c) {
          Eigen::Vector3i o;
          bool outside = false;
          for (int a = 0; a < 3; ++a) {
            const double shift = (c >> a) & 1 ? 1e-9 : -1e-9;
            o[a] = static_cast<int>(std::floor(x[a] + 0.5 + shift));
            outside |= o[a] < 0 || o[a] >= map.geometry.dims[a];
          }
          const bool on = !outside && map.at(o.x(), o.y(), o.z()) == 2;
          can_be_on |= on;
          can_be_off |= !on;
        }
        mismatches += g->occupied(i, j, k) ? !can_be_on : !can_be_off;
      }
  EXPECT_EQ(mismatches, 0);
  // The volume is kept to within the sampling error of a box 11×7×7 voxels: ≤ 10 %.
  const double v_map = CountLabel(map, 2) * 0.625 * 0.625 * 1.05;
  EXPECT_NEAR(g->OccupiedVolume_mm3(), v_map, 0.10 * v_map);
}

TEST(GridFromLabels, ErrorsNameTheFileAndTheLabel) {
  const LabelImage map = TwoBodies(Eigen::Vector3d::Constant(0.5), Rotation());
  const int missing[] = {7};
  auto e = GridFromLabels(map, missing, 0.5, "scans/ankle.nii.gz");
  ASSERT_FALSE(e.ok());
  const std::string s = e.error().ToString();
  EXPECT_NE(s.find("scans/ankle.nii.gz"), std::string::npos) << s;
  EXPECT_NE(s.find("label 7"), std::string::npos) << s;
  EXPECT_NE(s.find("labels present: 1, 2, 3"), std::string::npos) << s;

  LabelImage skew = map;
  skew.geometry.direction(0, 1) += 0.01;
  const int one[] = {1};
  auto d = GridFromLabels(skew, one, 0.5, "skew.nrrd");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().file, "skew.nrrd");
  EXPECT_EQ(d.error().field, "direction");

  auto h = GridFromLabels(map, one, 0.0, "map.nii.gz");
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.error().field, "voxel_mm");
  const int zero[] = {0};
  EXPECT_FALSE(GridFromLabels(map, zero, 0.5, "map.nii.gz").ok());
}

}  // namespace
}  // namespace jointsynth
