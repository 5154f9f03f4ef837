#include "voxel/contact/smooth_overlap_volume.h"

#include <algorithm>
#include <cmath>

#include "voxel/base/demand.h"
#include "voxel/base/hash.h"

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
  for (const Eigen::Vector3i& v : voxels) s.centres_G_mm_.push_back(v.cast<double>() * h);
  // The near mask: threshold, then a separable max over the window [−1, +2] along each axis.
  const Eigen::Vector3i d = s.field_.dims();
  const int64_t nx = d.x(), ny = d.y(), nz = d.z();
  const double zero = 0.5 - 0.5 / s.gain_;
  std::vector<uint8_t> a(static_cast<size_t>(nx * ny * nz));
  const std::span<const float> values = s.field_.values();
  for (size_t i = 0; i < a.size(); ++i) a[i] = values[i] > zero;
  const int64_t strides[3] = {1, nx, nx * ny}, extent[3] = {nx, ny, nz};
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<uint8_t> b(a.size(), 0);
    for (int64_t k = 0; k < nz; ++k)
      for (int64_t j = 0; j < ny; ++j)
        for (int64_t i = 0; i < nx; ++i) {
          const int64_t idx = i + nx * (j + ny * k);
          const int64_t coord = axis == 0 ? i : axis == 1 ? j : k;
          uint8_t m = 0;
          for (int r = -1; r <= 2; ++r)
            if (coord + r >= 0 && coord + r < extent[axis]) m |= a[idx + r * strides[axis]];
          b[idx] = m;
        }
    a.swap(b);
  }
  s.near_ = std::move(a);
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
  const double zero = 0.5 - 0.5 / gain_;  // ψ(φ) = 0 for φ ≤ zero
  const Eigen::Vector3i dims = field_.dims();
  const double pad = field_.pad();
  OverlapResult result;
  double total = 0;
  for (size_t b = 0; b < brick_first_.size(); ++b) {
    if (!moving_brick_mask.empty() && !moving_brick_mask[b]) continue;
    double brick_sum = 0;
    for (int32_t q = brick_first_[b]; q < brick_first_[b] + brick_count_[b]; ++q) {
      // Skip a voxel whose sub-samples all read ψ = 0 (see near_).
      const Eigen::Vector3d c = (R * centres_G_mm_[q] + t) / voxel_mm_ + Eigen::Vector3d::Constant(pad);
      const double fx = std::floor(c.x()), fy = std::floor(c.y()), fz = std::floor(c.z());
      if (fx < 0 || fy < 0 || fz < 0 || fx >= dims.x() || fy >= dims.y() || fz >= dims.z()) continue;
      if (!near_[static_cast<int64_t>(fx) + dims.x() * (static_cast<int64_t>(fy) + dims.y() * static_cast<int64_t>(fz))])
        continue;
      const Eigen::Vector3d* p = samples_G_mm_.data() + static_cast<size_t>(q) * samples_per_voxel_;
      for (int k = 0; k < samples_per_voxel_; ++k) {
        const double phi = field_.Sample(R * p[k] + t);
        if (phi > zero) brick_sum += std::clamp(0.5 + gain_ * (phi - 0.5), 0.0, 1.0);
      }
    }
    result.voxels_visited += brick_count_[b];
    total += brick_sum * weight;
  }
  result.volume_mm3 = total * voxel_mm_ * voxel_mm_ * voxel_mm_;
  return result;
}

}  // namespace jointsynth
