// Tests voxel/contact/smooth_contact_area.h against analytic numbers on a sphere:
//  - inside a body that contains it, every triangle has weight 1: A is the whole smoothed surface,
//    and that is a sphere's 4πr²;
//  - a cap cut by a large flat body (a plane): by Archimedes' hat-box theorem a sphere's area per
//    unit height is 2πr everywhere, so moving the plane down by Δ adds exactly 2πr·Δ, whatever the
//    contact band's profile (it moves with the plane);
//  - a body beyond the band's reach gives exactly 0.
#include "voxel/contact/smooth_contact_area.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

VoxelBody Shape(ShapeSpec::Kind kind, const Eigen::Vector3d& size_vox, const Eigen::Vector3d& center_mm) {
  ShapeSpec s;
  s.kind = kind;
  s.size_vox = size_vox;
  return VoxelBody("shape", MakeShapeGrid(s, 1.0, center_mm));
}

// X_OM for M at rest and O moved by t (world mm).
Eigen::Isometry3d OtherMovedBy(const VoxelBody& measured, const VoxelBody& other, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = t;
  return (T * other.grid().X_WG()).inverse() * measured.grid().X_WG();
}

constexpr double kR = 10;  // the sphere's radius, mm (20 unit voxels across)

TEST(SmoothContactSurface, InsideAnotherBodyTheWholeSphereCounts) {
  const VoxelBody sphere = Shape(ShapeSpec::Kind::kSphere, Eigen::Vector3d::Constant(2 * kR), Eigen::Vector3d::Zero());
  const VoxelBody block = Shape(ShapeSpec::Kind::kBox, Eigen::Vector3d::Constant(40), Eigen::Vector3d::Zero());
  const SmoothContactSurface surface = SmoothContactSurface::Build(sphere, block);
  const double a = surface.Area_mm2(OtherMovedBy(sphere, block, Eigen::Vector3d::Zero()));
  EXPECT_NEAR(a, surface.surface_area_mm2(), 1e-9 * a);
  EXPECT_NEAR(surface.surface_area_mm2(), 4 * std::numbers::pi * kR * kR, 0.03 * 4 * std::numbers::pi * kR * kR);
}

TEST(SmoothContactSurface, PlaneThroughASphereAddsTwoPiRPerMillimetre) {
  const VoxelBody sphere = Shape(ShapeSpec::Kind::kSphere, Eigen::Vector3d::Constant(2 * kR), Eigen::Vector3d::Zero());
  // A 40×20×40 block whose lower face (the plane) is at y = 3 mm, far wider than the sphere.
  const VoxelBody block = Shape(ShapeSpec::Kind::kBox, Eigen::Vector3d(40, 20, 40), Eigen::Vector3d(0, 13, 0));
  const SmoothContactSurface surface = SmoothContactSurface::Build(sphere, block);
  // The smoothed sphere's own radius (the blur shrinks a curved surface slightly).
  const double r = std::sqrt(surface.surface_area_mm2() / (4 * std::numbers::pi));
  EXPECT_NEAR(r, kR, 0.15);
  const double a0 = surface.Area_mm2(OtherMovedBy(sphere, block, Eigen::Vector3d::Zero()));
  for (const double delta : {1.0, 2.0, 4.0}) {  // whole voxels: the band's sampling moves with the plane
    const double a = surface.Area_mm2(OtherMovedBy(sphere, block, Eigen::Vector3d(0, -delta, 0)));
    EXPECT_NEAR(a - a0, 2 * std::numbers::pi * r * delta, 0.015 * 2 * std::numbers::pi * r * delta) << delta;
  }
  // The cap above the plane, 2πr·(r − 3), plus a band below it that is less than a voxel wide.
  EXPECT_GT(a0, 2 * std::numbers::pi * r * (r - 3));
  EXPECT_LT(a0, 2 * std::numbers::pi * r * (r - 3 + 1));
}

TEST(SmoothContactSurface, BeyondTheBandTheAreaIsExactlyZero) {
  const VoxelBody sphere = Shape(ShapeSpec::Kind::kSphere, Eigen::Vector3d::Constant(2 * kR), Eigen::Vector3d::Zero());
  const VoxelBody block = Shape(ShapeSpec::Kind::kBox, Eigen::Vector3d(40, 20, 40), Eigen::Vector3d(0, 13, 0));
  const SmoothContactSurface surface = SmoothContactSurface::Build(sphere, block);
  EXPECT_EQ(surface.Area_mm2(OtherMovedBy(sphere, block, Eigen::Vector3d(0, 14, 0))), 0.0);  // plane at 17 mm
}

}  // namespace
}  // namespace jointsynth
