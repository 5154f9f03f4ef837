#pragma once
// Brick boxes: the box each non-empty brick of a VoxelBody occupies, shared by the Bullet scene
// (bridge/collision/bullet_scene.h) and the FCL broad phase (bridge/collision/broad_phase.h) so that both test the very
// same geometry.
//
// A brick's box is the bounding box of its *occupied voxels' extents*: with the grid convention of
// voxel/base/grid.h (voxel ijk has its centre at ijk·h and covers [(ijk − ½)·h, (ijk + ½)·h)), a brick
// whose occupied voxels span the inclusive index box [lo, hi] gets the box [(lo − ½)·h, (hi + ½)·h]
// in its grid frame G, in mm. It holds every occupied voxel centre of the brick with ½ voxel to
// spare on every side.

#include <vector>

#include <Eigen/Geometry>

#include "voxel/base/body.h"

namespace jointsynth {

/// An axis-aligned box in some frame, mm. min_mm ≤ max_mm componentwise.
struct Aabb {
  Eigen::Vector3d min_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_mm = Eigen::Vector3d::Zero();

  /// Closed-interval overlap test (touching boxes overlap), as both Bullet and FCL define it.
  bool Overlaps(const Aabb& other) const {
    return (min_mm.array() <= other.max_mm.array()).all() &&
           (other.min_mm.array() <= max_mm.array()).all();
  }
  /// The box grown by pad_mm ≥ 0 on every side.
  Aabb Inflated(double pad_mm) const {
    return {(min_mm.array() - pad_mm).matrix(), (max_mm.array() + pad_mm).matrix()};
  }
};

/// One brick's box as centre and half extents, in the body's grid frame G, mm.
struct BrickBox {
  Eigen::Vector3d centre_G_mm;
  Eigen::Vector3d half_extent_mm;  // > 0: at least ½ voxel
};

/// The boxes of `body`'s bricks, in BrickIndex order (one per non-empty brick).
std::vector<BrickBox> MakeBrickBoxes(const VoxelBody& body);

/// The tight axis-aligned box, in frame A, of the box `box` (in frame G) placed by X_AG: centre
/// X_AG·c, half extents |R_AG|·e. The same formula as Bullet's btTransformAabb with zero margin.
inline Aabb TransformedAabb(const BrickBox& box, const Eigen::Isometry3d& X_AG) {
  const Eigen::Vector3d c = X_AG * box.centre_G_mm;
  const Eigen::Vector3d e = X_AG.linear().cwiseAbs() * box.half_extent_mm;
  return {c - e, c + e};
}

/// The union of a body's brick boxes in G (the bounding box of its occupied voxels' extents).
Aabb BoundingBox_G(const std::vector<BrickBox>& boxes);

}  // namespace jointsynth
