#include "voxel/base/body.h"

#include <utility>

#include "voxel/base/demand.h"

namespace jointsynth {

VoxelBody::VoxelBody(std::string name, VoxelGrid grid)
    : name_(std::move(name)), grid_(std::move(grid)), bricks_(BrickIndex::Build(grid_)) {
  JOINTSYNTH_DEMAND(!bricks_.voxels().empty());
  padded_dims_ = grid_.dims().array() + 2;
  padded_.assign(static_cast<size_t>(padded_dims_.x()) * padded_dims_.y() * padded_dims_.z(), 0);
  for (const Eigen::Vector3i& v : bricks_.voxels()) padded_[PaddedIndex(v.x(), v.y(), v.z())] = 1;
}

}  // namespace jointsynth
