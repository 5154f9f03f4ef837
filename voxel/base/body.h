#pragma once
// VoxelBody: a VoxelGrid prepared for contact queries. It is built once per scene and then only
// read: the brick index (empty space skipped), and a zero-padded copy of the occupancy so that the
// 8-corner kernel lookups need no bounds checks.

#include <cstdint>
#include <string>
#include <vector>

#include "voxel/base/grid.h"

namespace jointsynth {

class VoxelBody {
 public:
  VoxelBody() = default;
  /// Pre: grid has at least one occupied voxel (callers report an empty body as a user error).
  VoxelBody(std::string name, VoxelGrid grid);

  const std::string& name() const { return name_; }
  const VoxelGrid& grid() const { return grid_; }
  const BrickIndex& bricks() const { return bricks_; }
  double voxel_mm() const { return grid_.voxel_mm(); }
  int64_t voxel_count() const { return static_cast<int64_t>(bricks_.voxels().size()); }

  /// Occupancy with one layer of zeros on every side: dims + 2 along each axis, and voxel ijk at
  /// padded linear index PaddedIndex(ijk). Any ijk in [-1, dims] is a valid lookup.
  const std::vector<uint8_t>& padded() const { return padded_; }
  const Eigen::Vector3i& padded_dims() const { return padded_dims_; }
  int64_t PaddedIndex(int i, int j, int k) const {
    return (i + 1) + static_cast<int64_t>(padded_dims_.x()) *
                         ((j + 1) + static_cast<int64_t>(padded_dims_.y()) * (k + 1));
  }

 private:
  std::string name_;
  VoxelGrid grid_;
  BrickIndex bricks_;
  Eigen::Vector3i padded_dims_ = Eigen::Vector3i::Zero();
  std::vector<uint8_t> padded_;
};

}  // namespace jointsynth
