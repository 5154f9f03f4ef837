#pragma once
// Synthetic shapes voxelised on their own lattice (docs/method.md#voxel-conventions): N_x × N_y × N_z voxel centres placed
// symmetrically about the shape's centre, centre + (i − (N − 1)/2)·h. A voxel is occupied when its
// centre lies inside the shape, boundary included (with a 1e-9-voxel tolerance, so that exact ties
// do not depend on round-off).
//
// Sizes are in voxels:
//  - box [nx, ny, nz]: a box nx·h × ny·h × nz·h (N = the box size);
//  - sphere d: diameter d (N = ⌈d⌉);
//  - ellipsoid [dx, dy, dz]: diameters (N = ⌈d⌉ per axis);
//  - track { block = [nx, ny, nz], width = w, depth = k, length = L }: the block with a straight groove
//    along x in its top (+y) face, w wide along z and k deep, centred in z. The groove runs from the
//    block's −x face for L voxels (default: the whole block), so that a body stepped along +x can
//    leave it and meet the flat top (thesis §5.1 example two). The groove is open: voxels on its side
//    and end walls belong to the block. (N = the block size.)

#include <optional>

#include <Eigen/Core>

#include "voxel/base/grid.h"

namespace jointsynth {

struct ShapeSpec {
  enum class Kind { kBox, kSphere, kEllipsoid, kTrack };
  Kind kind = Kind::kBox;
  Eigen::Vector3d size_vox = Eigen::Vector3d::Ones();  // box / ellipsoid / track block; sphere: d, d, d
  double track_width_vox = 0;                          // track only
  double track_depth_vox = 0;                          // track only
  double track_length_vox = 0;                         // track only; 0 = the whole block
  std::optional<Eigen::Vector3i> lattice;              // overrides N (docs/method.md#voxel-conventions)
};

/// The default lattice size N of a shape (docs/method.md#voxel-conventions).
Eigen::Vector3i DefaultLattice(const ShapeSpec& shape);

/// True when the point q (voxel units, relative to the shape's centre) is inside the shape.
bool ShapeContains(const ShapeSpec& shape, const Eigen::Vector3d& q_vox);

/// The shape's occupancy grid with edge voxel_mm, its centre placed at center_W_mm. The grid frame is
/// axis-aligned with the world. The grid may be empty (a lattice too small for the shape's voxels).
VoxelGrid MakeShapeGrid(const ShapeSpec& shape, double voxel_mm, const Eigen::Vector3d& center_W_mm);

}  // namespace jointsynth
