#pragma once
// VoxelGrid: an occupancy grid of cubic voxels, and BrickIndex: its occupied voxels grouped in
// 8×8×8 bricks so that empty space is skipped (the thesis's future-work item, docs/method.md#speed).
//
// Conventions (written down once, here; tested in tests/voxel/base/grid_test.cc):
//  - Index ijk has 0 ≤ i < nx, 0 ≤ j < ny, 0 ≤ k < nz. The linear index is i + nx·(j + ny·k):
//    x runs fastest. Integer index boxes [lo, hi] include both ends.
//  - Grid frame G: the *centre* of voxel ijk is p_G_mm = ijk·h, where h = voxel_mm(). The voxel
//    covers [(ijk − ½)·h, (ijk + ½)·h). docs/method.md#voxel-conventions: a voxel is represented by its centre, and the
//    lattice of centres is the sampling lattice of every measure.
//  - X_WG places the grid in the world: p_W = X_WG · p_G. Synthetic shapes use a pure translation;
//    label maps from scans may carry the scan's direction cosines as a rotation.
//  - VoxelGrid is a value type: it owns its samples, a copy is a real copy, a move is cheap.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

namespace jointsynth {

class VoxelGrid {
 public:
  VoxelGrid() = default;
  /// An empty grid of dims voxels (each ≥ 1) of edge voxel_mm > 0, placed by X_WG.
  VoxelGrid(const Eigen::Vector3i& dims, double voxel_mm,
            const Eigen::Isometry3d& X_WG = Eigen::Isometry3d::Identity());

  const Eigen::Vector3i& dims() const { return dims_; }
  double voxel_mm() const { return voxel_mm_; }
  const Eigen::Isometry3d& X_WG() const { return X_WG_; }
  void set_X_WG(const Eigen::Isometry3d& X_WG) { X_WG_ = X_WG; }
  int64_t size() const { return static_cast<int64_t>(occupancy_.size()); }

  bool InBounds(const Eigen::Vector3i& ijk) const {
    return ijk.x() >= 0 && ijk.y() >= 0 && ijk.z() >= 0 && ijk.x() < dims_.x() &&
           ijk.y() < dims_.y() && ijk.z() < dims_.z();
  }
  int64_t LinearIndex(int i, int j, int k) const {
    return i + static_cast<int64_t>(dims_.x()) * (j + static_cast<int64_t>(dims_.y()) * k);
  }
  int64_t LinearIndex(const Eigen::Vector3i& ijk) const {
    return LinearIndex(ijk.x(), ijk.y(), ijk.z());
  }
  /// Occupancy of ijk; false outside the grid.
  bool occupied(const Eigen::Vector3i& ijk) const {
    return InBounds(ijk) && occupancy_[LinearIndex(ijk)] != 0;
  }
  bool occupied(int i, int j, int k) const { return occupied(Eigen::Vector3i(i, j, k)); }
  /// Pre: InBounds(ijk).
  void Set(const Eigen::Vector3i& ijk, bool value);

  /// Raw occupancy, 0 or 1, in linear-index order.
  const std::vector<uint8_t>& occupancy() const { return occupancy_; }
  std::vector<uint8_t>& mutable_occupancy() { return occupancy_; }

  int64_t CountOccupied() const;
  /// Occupied volume, CountOccupied()·h³.
  double OccupiedVolume_mm3() const;

  Eigen::Vector3d VoxelCentre_G_mm(const Eigen::Vector3i& ijk) const {
    return ijk.cast<double>() * voxel_mm_;
  }
  Eigen::Vector3d VoxelCentre_W_mm(const Eigen::Vector3i& ijk) const {
    return X_WG_ * VoxelCentre_G_mm(ijk);
  }
  /// Mean of the occupied voxel centres, in world mm (docs/method.md#pose). Pre: at least one occupied voxel.
  Eigen::Vector3d CentreOfMass_W_mm() const;

  /// Smallest index box [lo, hi] holding every occupied voxel. Pre: at least one occupied voxel.
  void OccupiedBounds(Eigen::Vector3i* lo, Eigen::Vector3i* hi) const;

 private:
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  double voxel_mm_ = 1.0;
  Eigen::Isometry3d X_WG_ = Eigen::Isometry3d::Identity();
  std::vector<uint8_t> occupancy_;
};

/// One non-empty 8³ brick of a grid.
struct Brick {
  Eigen::Vector3i brick_ijk;  // brick coordinates: the voxels ijk with ijk / 8 == brick_ijk
  Eigen::Vector3i lo, hi;     // inclusive index box of the brick's *occupied* voxels
  int32_t first = 0;          // its voxels are BrickIndex::voxels()[first, first + count)
  int32_t count = 0;
};

/// The occupied voxels of a grid in brick-major order (bricks ordered by linear brick index, and
/// voxels inside a brick by linear voxel index). Every measure sums per brick in this order, so a
/// culled evaluation that skips bricks contributing exactly zero gives a bitwise-identical result.
class BrickIndex {
 public:
  static constexpr int kBrickEdge = 8;
  BrickIndex() = default;
  static BrickIndex Build(const VoxelGrid& grid);

  const std::vector<Brick>& bricks() const { return bricks_; }
  const std::vector<Eigen::Vector3i>& voxels() const { return voxels_; }

 private:
  std::vector<Brick> bricks_;
  std::vector<Eigen::Vector3i> voxels_;
};

}  // namespace jointsynth
