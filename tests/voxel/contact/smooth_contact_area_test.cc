// Tests voxel/contact/smooth_contact_area.h: the smooth contact area of two boxes pressed face to face is
// the analytic contact face, it is exactly 0 apart, and the coarse far-bin skip (skip_far_bins)
// leaves A bitwise unchanged against the plain bounding-box test at every pose tried.
#include "voxel/contact/smooth_contact_area.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

VoxelBody Shape(ShapeSpec::Kind kind, const Eigen::Vector3d& size_vox, const Eigen::Vector3d& center_mm,
                double h = 1.0) {
  ShapeSpec s;
  s.kind = kind;
  s.size_vox = size_vox;
  return VoxelBody("shape", MakeShapeGrid(s, h, center_mm));
}

// X_OM for the measured body M (fixed, unmoved) and the other body O moved by motion_W.
Eigen::Isometry3d OtherFromMeasured(const VoxelBody& measured, const VoxelBody& other,
                                    const Eigen::Isometry3d& motion_W) {
  return (motion_W * other.grid().X_WG()).inverse() * measured.grid().X_WG();
}

Eigen::Isometry3d Motion(const Eigen::Vector3d& t, double angle_rad = 0,
                         const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ()) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  X.translation() = t;
  return X;
}

// A 20³ box (upper face y = 10) measured, an 8³ box pressed into it by p. Deep enough (p ≥ 2 voxels)
// the other box's smoothed field across its side walls is the half-space profile
// φ(s) = ½·erfc(s/(σ√2)), so the contact face is the 8 × 8 mm² square grown on every side by the
// band b = ∫₀^∞ w(φ(s)) ds (integrated here numerically): A ≈ (8 + 2b)², less its rounded corners.
// Shallower, O's lower edges attenuate the band: A lies between the bare face and that.
TEST(SmoothContactArea, PressedBoxesGiveTheContactFace) {
  const VoxelBody fixed = Shape(ShapeSpec::Kind::kBox, Eigen::Vector3d::Constant(20), Eigen::Vector3d::Zero());
  const VoxelBody moving = Shape(ShapeSpec::Kind::kBox, Eigen::Vector3d::Constant(8), Eigen::Vector3d(0, 14, 0));
  const SmoothContactOptions options;
  const SmoothContactSurface surface = SmoothContactSurface::Build(fixed, moving, options);
  double band = 0;
  const double ds = 1e-4;
  for (double x = 0.5 * ds; x < 6; x += ds) {
    const double phi = 0.5 * std::erfc(x / (options.sigma_vox * std::sqrt(2.0)));
    const double t = std::clamp((phi - options.contact_lo) / (options.contact_hi - options.contact_lo), 0.0, 1.0);
    band += t * t * (3 - 2 * t) * ds;
  }
  const double deep = (8 + 2 * band) * (8 + 2 * band);  // ≈ 82.8 mm²
  for (double p : {2.0, 3.0}) {
    const double a = surface.Area_mm2(OtherFromMeasured(fixed, moving, Motion({0.3, -p, 0.1})));
    EXPECT_NEAR(a, deep, 0.05 * deep) << "p = " << p;
  }
  for (double p : {0.5, 1.0}) {
    const double a = surface.Area_mm2(OtherFromMeasured(fixed, moving, Motion({0.3, -p, 0.1})));
    EXPECT_GT(a, 64.0) << "p = " << p;
    EXPECT_LT(a, deep) << "p = " << p;
  }
  EXPECT_EQ(surface.Area_mm2(OtherFromMeasured(fixed, moving, Motion({0, 6, 0}))), 0.0);
}

// The far-bin skip drops only bins whose every triangle reads φ_O ≤ contact_lo: A is bitwise the
// same as without it, apart, touching, pressed, rotated, on a sphere over a large box (many bins).
TEST(SmoothContactArea, FarBinSkipLeavesABitwiseUnchanged) {
  const VoxelBody fixed = Shape(ShapeSpec::Kind::kBox, Eigen::Vector3d(40, 12, 40), Eigen::Vector3d::Zero());
  const VoxelBody moving = Shape(ShapeSpec::Kind::kSphere, Eigen::Vector3d::Constant(14), Eigen::Vector3d(0, 13, 0));
  SmoothContactOptions plain;
  plain.skip_far_bins = false;
  for (const bool over_fixed : {true, false}) {
    const VoxelBody& measured = over_fixed ? fixed : moving;
    const VoxelBody& other = over_fixed ? moving : fixed;
    const SmoothContactSurface skipping = SmoothContactSurface::Build(measured, other);
    const SmoothContactSurface reference = SmoothContactSurface::Build(measured, other, plain);
    int in_contact = 0;
    for (int i = 0; i < 24; ++i) {
      const double lift = 1.5 - 0.25 * i;  // from apart to 4.25 mm pressed
      const Eigen::Isometry3d motion = Motion({0.37 * std::sin(i), lift, 0.21 * i - 2}, 0.05 * i, {1, 0.3, -0.2});
      // X_OM maps the measured grid into the other's: for the moving body measured, invert the roles.
      const Eigen::Isometry3d X_OM =
          over_fixed ? OtherFromMeasured(fixed, moving, motion)
                     : (fixed.grid().X_WG().inverse() * motion * moving.grid().X_WG());
      const double a = skipping.Area_mm2(X_OM);
      EXPECT_EQ(a, reference.Area_mm2(X_OM)) << "pose " << i << (over_fixed ? " over fixed" : " over moving");
      in_contact += a > 0;
    }
    EXPECT_GT(in_contact, 10);
  }
}

}  // namespace
}  // namespace jointsynth
