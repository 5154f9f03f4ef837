// Tests voxel/contact/overlap_volume.h against the thesis's Table 2 (docs/method.md#overlap-volume), a deliberately naive
// reference implementation, and the properties docs/method.md#overlap-volume lists.
#include "voxel/contact/overlap_volume.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "voxel/contact/kernel.h"
#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

VoxelBody Box(int n, const Eigen::Vector3d& center_mm, double h = 1.0) {
  ShapeSpec box;
  box.kind = ShapeSpec::Kind::kBox;
  box.size_vox = Eigen::Vector3d::Constant(n);
  return VoxelBody("box", MakeShapeGrid(box, h, center_mm));
}

Eigen::Isometry3d RelativePose(const VoxelBody& fixed, const VoxelBody& moving,
                               const Eigen::Isometry3d& motion_W) {
  return fixed.grid().X_WG().inverse() * motion_W * moving.grid().X_WG();
}

double Overlap(const VoxelBody& fixed, const VoxelBody& moving, const Eigen::Isometry3d& motion_W) {
  return ComputeOverlapVolume(fixed, moving, RelativePose(fixed, moving, motion_W)).volume_mm3;
}

Eigen::Isometry3d Lift(double t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, t, 0);
  return X;
}

// The naive reference: every pair of (moving voxel, fixed voxel) in world coordinates, kernel
// evaluated directly from the parabola's three defining points, no lattice tricks.
double NaiveOverlap(const VoxelGrid& fixed, const VoxelGrid& moving, const Eigen::Isometry3d& motion_W) {
  const double h = fixed.voxel_mm();
  const double s = std::sqrt(1 - std::sqrt(2.0) / 2);
  // Solve p(d) = 1 + b d + a d² through (1, 0) and (s, 1/2) by Cramer's rule.
  // b + a = -1 ; b s + a s² = -1/2.
  const double det = 1 * s * s - 1 * s;
  const double b = (-1 * s * s - 1 * (-0.5)) / det;
  const double a = (1 * (-0.5) - s * (-1)) / det;
  double total = 0;
  for (int k = 0; k < moving.dims().z(); ++k)
    for (int j = 0; j < moving.dims().y(); ++j)
      for (int i = 0; i < moving.dims().x(); ++i) {
        if (!moving.occupied(i, j, k)) continue;
        const Eigen::Vector3d c_W = motion_W * moving.VoxelCentre_W_mm({i, j, k});
        double sum = 0;
        for (int kk = 0; kk < fixed.dims().z(); ++kk)
          for (int jj = 0; jj < fixed.dims().y(); ++jj)
            for (int ii = 0; ii < fixed.dims().x(); ++ii) {
              if (!fixed.occupied(ii, jj, kk)) continue;
              const double d = (c_W - fixed.VoxelCentre_W_mm({ii, jj, kk})).norm() / h;
              if (d < 1) sum += 1 + b * d + a * d * d;
            }
        total += std::min(1.0, sum);
      }
  return total * h * h * h;
}

TEST(ParabolicKernel, PassesThroughItsThreePoints) {
  EXPECT_DOUBLE_EQ(ParabolicKernel::Value(0.0), 1.0);
  EXPECT_NEAR(ParabolicKernel::Value(1.0 - 1e-15), 0.0, 1e-14);
  EXPECT_EQ(ParabolicKernel::Value(1.0), 0.0);
  EXPECT_NEAR(ParabolicKernel::Value(ParabolicKernel::S()), 0.5, 1e-15);
  EXPECT_NEAR(ParabolicKernel::A(), -0.165910681, 1e-9);  // docs/method.md#overlap-volume
  EXPECT_NEAR(ParabolicKernel::B(), -0.834089319, 1e-9);
}

// Thesis Table 2, example one: two 2×2×2 cubes of unit voxels, the upper translated vertically by t
// (distance between centres). Published to 6 decimals; we match to 1e-6.
TEST(OverlapVolume, ThesisTable2ExampleOne) {
  const double t[] = {2.0, 1.75, 1.5, 1.25, 1.0, 0.75, 0.5, 0.25, 0.0};
  const double v[] = {0.0, 1.124433, 2.165911, 3.124433, 4.0, 5.124433, 6.165911, 7.124434, 8.0};
  const VoxelBody lower = Box(2, {0, 0, 0});
  const VoxelBody upper = Box(2, {0, 0, 0});
  for (int r = 0; r < 9; ++r) {
    SCOPED_TRACE("t = " + std::to_string(t[r]));
    EXPECT_NEAR(Overlap(lower, upper, Lift(t[r])), v[r], 1e-6);
  }
}

TEST(OverlapVolume, ExactAtFullAlignment) {
  for (int n : {1, 2, 3, 5}) {
    const VoxelBody a = Box(n, {0.3, -0.2, 0.7}, 0.5);
    EXPECT_DOUBLE_EQ(Overlap(a, a, Eigen::Isometry3d::Identity()), a.grid().OccupiedVolume_mm3());
  }
}

TEST(OverlapVolume, ZeroBeyondOneVoxel) {
  const VoxelBody lower = Box(3, {0, 0, 0});
  const VoxelBody upper = Box(3, {0, 0, 0});
  EXPECT_EQ(Overlap(lower, upper, Lift(3.0)), 0.0);    // facing centres exactly one voxel apart
  EXPECT_EQ(Overlap(lower, upper, Lift(3.001)), 0.0);
  EXPECT_GT(Overlap(lower, upper, Lift(2.999)), 0.0);
}

TEST(OverlapVolume, ContinuousAndNonDecreasingUnderCompression) {
  const VoxelBody lower = Box(3, {0, 0, 0});
  const VoxelBody upper = Box(3, {0, 0, 0});
  double previous = Overlap(lower, upper, Lift(4.5));
  for (int s = 1; s <= 4500; ++s) {
    const double y = 4.5 - s * 1e-3;
    const double v = Overlap(lower, upper, Lift(y));
    EXPECT_GE(v, previous - 1e-12) << "y = " << y;
    // Continuity: the kernel's slope is at most |b| = 0.83 per voxel per contributing corner; a
    // 1e-3 step moves at most 9 voxel pairs × 4 corners, so the change is bounded well below 0.05.
    EXPECT_LT(v - previous, 0.05) << "y = " << y;
    previous = v;
  }
}

TEST(OverlapVolume, InvariantUnderWholeVoxelShiftOfBoth) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-0.4, 0.4), off(-2, 2);
  const VoxelBody lower = Box(4, {0, 0, 0});
  const VoxelBody upper = Box(3, {0, 0, 0});
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    motion.linear() = (Eigen::AngleAxisd(ang(rng), Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(ang(rng), Eigen::Vector3d::UnitX())).toRotationMatrix();
    motion.translation() = Eigen::Vector3d(off(rng), 2.5 + off(rng) * 0.3, off(rng));
    const Eigen::Vector3d shift(3, -2, 5);  // whole voxels
    const VoxelBody lower2 = Box(4, shift);
    Eigen::Isometry3d motion2 = motion;
    motion2.pretranslate(shift);
    const double v1 = Overlap(lower, upper, motion);
    const double v2 = Overlap(lower2, upper, motion2);
    EXPECT_NEAR(v1, v2, 1e-9);
  }
}

TEST(OverlapVolume, AgreesWithNaiveReferenceOnRandomPoses) {
  ShapeSpec sphere;
  sphere.kind = ShapeSpec::Kind::kSphere;
  sphere.size_vox = Eigen::Vector3d::Constant(7);
  const double h = 0.5;
  const VoxelBody fixed = Box(9, {0, 0, 0}, h);
  const VoxelBody moving("sphere", MakeShapeGrid(sphere, h, {0.25, 0, 0.25}));
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI), off(-0.8, 0.8), lift(2.0, 4.2);
  int touching = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    motion.linear() = (Eigen::AngleAxisd(ang(rng), Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(ang(rng), Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(ang(rng), Eigen::Vector3d::UnitX())).toRotationMatrix();
    motion.translation() = Eigen::Vector3d(off(rng), lift(rng), off(rng));
    const double fast = Overlap(fixed, moving, motion);
    const double naive = NaiveOverlap(fixed.grid(), moving.grid(), motion);
    // Same terms, different summation order: agreement to a few hundred ulps of the total.
    EXPECT_NEAR(fast, naive, 1e-12 * std::max(1.0, naive)) << "trial " << trial;
    touching += naive > 0;
  }
  EXPECT_GT(touching, 50);  // the poses really exercise contact
}

TEST(OverlapVolume, BrickMaskOfAllOnesIsBitwiseIdentical) {
  const VoxelBody lower = Box(20, {0, 0, 0}, 0.5);
  const VoxelBody upper = Box(12, {0, 0, 0}, 0.5);
  Eigen::Isometry3d motion = Eigen::Isometry3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  motion.translation() = Eigen::Vector3d(0.1, 7.2, 0.3);
  const Eigen::Isometry3d X_FM = RelativePose(lower, upper, motion);
  const std::vector<uint8_t> all(upper.bricks().bricks().size(), 1);
  EXPECT_EQ(ComputeOverlapVolume(lower, upper, X_FM).volume_mm3,
            ComputeOverlapVolume(lower, upper, X_FM, all).volume_mm3);
}

}  // namespace
}  // namespace jointsynth
