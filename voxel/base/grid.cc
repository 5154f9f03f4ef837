#include "voxel/base/grid.h"

#include <algorithm>

#include "voxel/base/demand.h"

namespace jointsynth {

VoxelGrid::VoxelGrid(const Eigen::Vector3i& dims, double voxel_mm, const Eigen::Isometry3d& X_WG)
    : dims_(dims), voxel_mm_(voxel_mm), X_WG_(X_WG) {
  JOINTSYNTH_DEMAND(dims.minCoeff() >= 1);
  JOINTSYNTH_DEMAND(voxel_mm > 0);
  occupancy_.assign(static_cast<size_t>(dims.x()) * dims.y() * dims.z(), 0);
}

void VoxelGrid::Set(const Eigen::Vector3i& ijk, bool value) {
  JOINTSYNTH_DEMAND(InBounds(ijk));
  occupancy_[LinearIndex(ijk)] = value ? 1 : 0;
}

int64_t VoxelGrid::CountOccupied() const {
  return std::count_if(occupancy_.begin(), occupancy_.end(), [](uint8_t v) { return v != 0; });
}

double VoxelGrid::OccupiedVolume_mm3() const {
  return static_cast<double>(CountOccupied()) * voxel_mm_ * voxel_mm_ * voxel_mm_;
}

Eigen::Vector3d VoxelGrid::CentreOfMass_W_mm() const {
  // Sum integer indices exactly (int64), then divide once: the centre of mass does not depend on
  // summation order.
  int64_t sx = 0, sy = 0, sz = 0, n = 0;
  for (int k = 0; k < dims_.z(); ++k)
    for (int j = 0; j < dims_.y(); ++j)
      for (int i = 0; i < dims_.x(); ++i)
        if (occupancy_[LinearIndex(i, j, k)]) {
          sx += i; sy += j; sz += k; ++n;
        }
  JOINTSYNTH_DEMAND(n > 0);
  const Eigen::Vector3d mean_ijk(static_cast<double>(sx) / n, static_cast<double>(sy) / n,
                                 static_cast<double>(sz) / n);
  return X_WG_ * (mean_ijk * voxel_mm_);
}

void VoxelGrid::OccupiedBounds(Eigen::Vector3i* lo, Eigen::Vector3i* hi) const {
  Eigen::Vector3i l = dims_, h = Eigen::Vector3i::Constant(-1);
  for (int k = 0; k < dims_.z(); ++k)
    for (int j = 0; j < dims_.y(); ++j)
      for (int i = 0; i < dims_.x(); ++i)
        if (occupancy_[LinearIndex(i, j, k)]) {
          const Eigen::Vector3i p(i, j, k);
          l = l.cwiseMin(p);
          h = h.cwiseMax(p);
        }
  JOINTSYNTH_DEMAND(h.x() >= 0);
  *lo = l;
  *hi = h;
}

BrickIndex BrickIndex::Build(const VoxelGrid& grid) {
  BrickIndex index;
  const Eigen::Vector3i nb = (grid.dims().array() + kBrickEdge - 1) / kBrickEdge;
  for (int bk = 0; bk < nb.z(); ++bk)
    for (int bj = 0; bj < nb.y(); ++bj)
      for (int bi = 0; bi < nb.x(); ++bi) {
        Brick brick;
        brick.brick_ijk = Eigen::Vector3i(bi, bj, bk);
        brick.first = static_cast<int32_t>(index.voxels_.size());
        brick.lo = grid.dims();
        brick.hi = Eigen::Vector3i::Constant(-1);
        const Eigen::Vector3i v0 = brick.brick_ijk * kBrickEdge;
        const Eigen::Vector3i v1 = (v0.array() + kBrickEdge).min(grid.dims().array());
        for (int k = v0.z(); k < v1.z(); ++k)
          for (int j = v0.y(); j < v1.y(); ++j)
            for (int i = v0.x(); i < v1.x(); ++i)
              if (grid.occupancy()[grid.LinearIndex(i, j, k)]) {
                const Eigen::Vector3i p(i, j, k);
                index.voxels_.push_back(p);
                brick.lo = brick.lo.cwiseMin(p);
                brick.hi = brick.hi.cwiseMax(p);
              }
        brick.count = static_cast<int32_t>(index.voxels_.size()) - brick.first;
        if (brick.count > 0) index.bricks_.push_back(brick);
      }
  return index;
}

}  // namespace jointsynth
