#include "voxel/geometry/shapes.h"

#include <cmath>

#include "voxel/base/demand.h"

namespace jointsynth {
namespace {
constexpr double kTol = 1e-9;  // voxel units; docs/method.md#voxel-conventions
}

Eigen::Vector3i DefaultLattice(const ShapeSpec& shape) {
  if (shape.lattice) return *shape.lattice;
  Eigen::Vector3i n;
  for (int a = 0; a < 3; ++a) n[a] = static_cast<int>(std::ceil(shape.size_vox[a] - kTol));
  return n;
}

bool ShapeContains(const ShapeSpec& shape, const Eigen::Vector3d& q) {
  const Eigen::Vector3d half = shape.size_vox / 2.0;
  switch (shape.kind) {
    case ShapeSpec::Kind::kBox:
      return (q.array().abs() <= half.array() + kTol).all();
    case ShapeSpec::Kind::kSphere:
    case ShapeSpec::Kind::kEllipsoid: {
      // (q/r)·(q/r) ≤ 1, compared in a scale-free way: tolerance relative to the smallest radius.
      const double r2 = (q.array() / half.array()).square().sum();
      return r2 <= 1.0 + 2.0 * kTol / half.minCoeff();
    }
    case ShapeSpec::Kind::kTrack: {
      if (!(q.array().abs() <= half.array() + kTol).all()) return false;
      const bool in_groove_width = std::abs(q.z()) < shape.track_width_vox / 2.0 - kTol;
      const bool in_groove_depth = q.y() > half.y() - shape.track_depth_vox + kTol;
      const bool in_groove_length =
          shape.track_length_vox <= 0 || q.x() < -half.x() + shape.track_length_vox - kTol;
      return !(in_groove_width && in_groove_depth && in_groove_length);
    }
  }
  return false;
}

VoxelGrid MakeShapeGrid(const ShapeSpec& shape, double voxel_mm, const Eigen::Vector3d& center_W_mm) {
  const Eigen::Vector3i n = DefaultLattice(shape);
  JOINTSYNTH_DEMAND(n.minCoeff() >= 1);
  const Eigen::Vector3d offset_vox = (n.cast<double>().array() - 1.0) / 2.0;
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.translation() = center_W_mm - offset_vox * voxel_mm;
  VoxelGrid grid(n, voxel_mm, X_WG);
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const Eigen::Vector3d q = Eigen::Vector3d(i, j, k) - offset_vox;
        if (ShapeContains(shape, q)) grid.Set(Eigen::Vector3i(i, j, k), true);
      }
  return grid;
}

}  // namespace jointsynth
