#include "voxel/smooth_overlap_volume.h"

#include <algorithm>
#include <cmath>

#include "voxel/demand.h"
#include "voxel/hash.h"

namespace jointsynth {

SmoothOverlap SmoothOverlap::Build(const VoxelBody& fixed, const VoxelBody& moving, double sigma_vox,
                                   int subsamples) {
  const double h = moving.voxel_mm();
  JOINTSYNTH_DEMAND(std::abs(fixed.voxel_mm() - h) <= 1e-12 * h);
  JOINTSYNTH_DEMAND(sigma_vox >= 0.5 && subsamples >= 1 && subsamples <= 8);
  SmoothOverlap s;
  s.field_ = SmoothField(fixed.grid(), sigma_vox);
  s.gain_ = sigma_vox * std::sqrt(2.0 * M_PI);
  s.voxel_mm_ = h;
  const int n = subsamples;
  s.samples_per_voxel_ = n * n * n;
  const auto& voxels = moving.bricks().voxels();
  s.samples_G_mm_.reserve(voxels.size() * s.samples_per_voxel_);
  for (const Eigen::Vector3i& v : voxels) {
    uint32_t k = 0;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int c = 0; c < n; ++c, ++k) {
          const uint64_t key = HashIndex(v.x(), v.y(), v.z(), k);
          const Eigen::Vector3d o((a + UnitFromHash(key)) / n - 0.5, (b + UnitFromHash(key + 1)) / n - 0.5,
                                  (c + UnitFromHash(key + 2)) / n - 0.5);
          s.samples_G_mm_.push_back((v.cast<double>() + o) * h);
        }
  }
  for (const Brick& brick : moving.bricks().bricks()) {
    s.brick_first_.push_back(brick.first);
    s.brick_count_.push_back(brick.count);
  }
  return s;
}

OverlapResult SmoothOverlap::Volume(const Eigen::Isometry3d& X_FM, std::span<const uint8_t> moving_brick_mask) const {
  JOINTSYNTH_DEMAND(moving_brick_mask.empty() || moving_brick_mask.size() == brick_first_.size());
  const Eigen::Matrix3d R = X_FM.linear();
  const Eigen::Vector3d& t = X_FM.translation();
  const double weight = 1.0 / samples_per_voxel_;
  OverlapResult result;
  double total = 0;
  for (size_t b = 0; b < brick_first_.size(); ++b) {
    if (!moving_brick_mask.empty() && !moving_brick_mask[b]) continue;
    const Eigen::Vector3d* p = samples_G_mm_.data() + static_cast<size_t>(brick_first_[b]) * samples_per_voxel_;
    const int64_t count = static_cast<int64_t>(brick_count_[b]) * samples_per_voxel_;
    double brick_sum = 0;
    for (int64_t i = 0; i < count; ++i) {
      const double phi = field_.Sample(R * p[i] + t);
      if (phi > 0) brick_sum += std::clamp(0.5 + gain_ * (phi - 0.5), 0.0, 1.0);
    }
    result.voxels_visited += brick_count_[b];
    total += brick_sum * weight;
  }
  result.volume_mm3 = total * voxel_mm_ * voxel_mm_ * voxel_mm_;
  return result;
}

}  // namespace jointsynth
