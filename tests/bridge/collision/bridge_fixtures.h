#pragma once
// Small synthetic scenes and seeded random poses shared by the bridge tests.

#include <cmath>
#include <cstdint>
#include <ostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "bridge/collision/brick_pair.h"
#include "voxel/base/body.h"
#include "voxel/geometry/shapes.h"

namespace jointsynth {
// Readable pair lists in test failures.
inline void PrintTo(const BrickPair& p, std::ostream* os) {
  *os << "(" << p.fixed_brick << "," << p.moving_brick << ")";
}
}  // namespace jointsynth

namespace jointsynth::bridge_test {

inline VoxelBody ShapeBody(const std::string& name, ShapeSpec::Kind kind, const Eigen::Vector3d& size_vox,
                           double h, const Eigen::Vector3d& centre_W_mm) {
  ShapeSpec spec;
  spec.kind = kind;
  spec.size_vox = size_vox;
  return VoxelBody(name, MakeShapeGrid(spec, h, centre_W_mm));
}

inline VoxelBody Box(const std::string& name, const Eigen::Vector3d& size_vox, double h,
                     const Eigen::Vector3d& centre_W_mm = Eigen::Vector3d::Zero()) {
  return ShapeBody(name, ShapeSpec::Kind::kBox, size_vox, h, centre_W_mm);
}

inline VoxelBody Sphere(const std::string& name, double d_vox, double h,
                        const Eigen::Vector3d& centre_W_mm = Eigen::Vector3d::Zero()) {
  return ShapeBody(name, ShapeSpec::Kind::kSphere, Eigen::Vector3d::Constant(d_vox), h, centre_W_mm);
}

/// A spherical shell (hemispherical when `upper_half_only`) of outer diameter d_out voxels and
/// thickness t voxels: voxel centres with r_out − t < |p| ≤ r_out, on a lattice of ⌈d_out⌉ + 2 voxels
/// whose centre is `centre_W_mm` (grid translated, axis-aligned).
inline VoxelGrid ShellGrid(double d_out, double t, double h, const Eigen::Vector3d& centre_W_mm,
                           bool upper_half_only = false, bool lower_half_only = false) {
  const int n = static_cast<int>(std::ceil(d_out)) + 2;
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.translation() = centre_W_mm - Eigen::Vector3d::Constant((n - 1) / 2.0 * h);
  VoxelGrid grid(Eigen::Vector3i::Constant(n), h, X_WG);
  const double r_out = d_out / 2, r_in = r_out - t;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d q = Eigen::Vector3d(i, j, k) - Eigen::Vector3d::Constant((n - 1) / 2.0);
        const double r = q.norm();
        if (upper_half_only && q.y() < 0) continue;
        if (lower_half_only && q.y() > 0) continue;
        if (r <= r_out && r > r_in) grid.Set({i, j, k}, true);
      }
  return grid;
}

inline Eigen::Matrix3d RandomRotation(std::mt19937_64& rng, double max_angle_rad) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d axis;
  do axis = Eigen::Vector3d(u(rng), u(rng), u(rng));
  while (axis.norm() < 1e-3 || axis.norm() > 1.0);
  return Eigen::AngleAxisd(max_angle_rad * u(rng), axis.normalized()).toRotationMatrix();
}

/// A random world pose of the moving grid: its placed pose X_WM0 rotated about `pivot_W_mm` by up
/// to max_angle_rad and translated by up to ±jitter_mm per axis.
inline Eigen::Isometry3d RandomPose(std::mt19937_64& rng, const Eigen::Isometry3d& X_WM0,
                                    const Eigen::Vector3d& pivot_W_mm, double jitter_mm,
                                    double max_angle_rad) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Matrix3d R = RandomRotation(rng, max_angle_rad);
  const Eigen::Vector3d t(jitter_mm * u(rng), jitter_mm * u(rng), jitter_mm * u(rng));
  Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
  move.linear() = R;
  move.translation() = pivot_W_mm - R * pivot_W_mm + t;
  return move * X_WM0;
}

inline constexpr double kPi = 3.14159265358979323846;

struct CullScene {
  std::string name;
  VoxelBody fixed, moving;
  Eigen::Vector3d pivot_W_mm;
  double jitter_mm;
  double max_angle_rad;
  bool expect_partial_culling;  // some poses keep some bricks and drop others
};

// Several scene pairs: touching, deeply overlapping, far apart, thin shells, rotated (also a fixed
// grid that is itself rotated in the world, so that the F-frame arithmetic is exercised).
inline std::vector<CullScene> Scenes() {
  std::vector<CullScene> s;
  s.push_back({"touching", Box("f", {24, 8, 24}, 1.0), Box("m", {24, 24, 24}, 1.0, {0, 16, 0}),
               {0, 4, 0}, 1.5, 0.15, true});
  s.push_back({"deep", Sphere("f", 30, 0.6), Box("m", {20, 20, 20}, 0.6, {1.2, 1.8, 0.6}),
               {0, 0, 0}, 4.0, kPi, false});
  s.push_back({"far", Box("f", {16, 16, 16}, 1.0), Sphere("m", 20, 1.0, {60, 0, 0}), {60, 0, 0}, 5.0,
               kPi, false});
  // A ball-in-socket of thin shells: a bowl (lower hemispherical shell, inner radius 16) and a ball
  // shell of outer radius 16 sharing its centre, so they touch all over the bowl.
  s.push_back({"thin_shells", VoxelBody("bowl", ShellGrid(36, 2, 0.5, {0, 0, 0}, false, true)),
               VoxelBody("ball", ShellGrid(32, 2, 0.5, {0, 0, 0})), {0, 0, 0}, 1.0, kPi, true});
  {
    ShapeSpec plate;
    plate.kind = ShapeSpec::Kind::kBox;
    plate.size_vox = {30, 6, 20};
    VoxelGrid g = MakeShapeGrid(plate, 0.7, {0, 0, 0});
    Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
    turn.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    g.set_X_WG(turn * g.X_WG());
    ShapeSpec egg;
    egg.kind = ShapeSpec::Kind::kEllipsoid;
    egg.size_vox = {20, 10, 14};
    s.push_back({"rotated", VoxelBody("plate", std::move(g)),
                 VoxelBody("egg", MakeShapeGrid(egg, 0.7, {0, 4.5, 0})), {0, 2, 0}, 2.0, 0.6, true});
  }
  return s;
}

}  // namespace jointsynth::bridge_test
