#include "bridge/collision/brick_boxes.h"

#include "voxel/base/demand.h"

namespace jointsynth {

std::vector<BrickBox> MakeBrickBoxes(const VoxelBody& body) {
  const double h = body.voxel_mm();
  std::vector<BrickBox> boxes;
  boxes.reserve(body.bricks().bricks().size());
  for (const Brick& brick : body.bricks().bricks()) {
    JOINTSYNTH_DEMAND(brick.count > 0 && (brick.lo.array() <= brick.hi.array()).all());
    // Integer sums first, one multiplication by h last: exact for every realistic grid size.
    boxes.push_back({(brick.lo + brick.hi).cast<double>() * (0.5 * h),
                     (brick.hi - brick.lo + Eigen::Vector3i::Ones()).cast<double>() * (0.5 * h)});
  }
  return boxes;
}

Aabb BoundingBox_G(const std::vector<BrickBox>& boxes) {
  JOINTSYNTH_DEMAND(!boxes.empty());
  Aabb box{boxes[0].centre_G_mm - boxes[0].half_extent_mm,
           boxes[0].centre_G_mm + boxes[0].half_extent_mm};
  for (const BrickBox& b : boxes) {
    box.min_mm = box.min_mm.cwiseMin(b.centre_G_mm - b.half_extent_mm);
    box.max_mm = box.max_mm.cwiseMax(b.centre_G_mm + b.half_extent_mm);
  }
  return box;
}

}  // namespace jointsynth
