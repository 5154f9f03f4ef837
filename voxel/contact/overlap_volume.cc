#include "voxel/contact/overlap_volume.h"

#include <algorithm>
#include <cmath>

#include "voxel/base/demand.h"
#include "voxel/contact/kernel.h"

namespace jointsynth {

OverlapResult ComputeOverlapVolume(const VoxelBody& fixed, const VoxelBody& moving,
                                   const Eigen::Isometry3d& X_FM,
                                   std::span<const uint8_t> moving_brick_mask,
                                   const OverlapOptions& options) {
  const double h = fixed.voxel_mm();
  JOINTSYNTH_DEMAND(std::abs(moving.voxel_mm() - h) <= 1e-12 * h);
  const auto& bricks = moving.bricks().bricks();
  JOINTSYNTH_DEMAND(moving_brick_mask.empty() || moving_brick_mask.size() == bricks.size());

  // c = R·ijk + t/h in fixed voxel units (both lattices have edge h).
  const Eigen::Matrix3d R = X_FM.linear();
  const Eigen::Vector3d t = X_FM.translation() / h;
  const Eigen::Vector3i& n = fixed.grid().dims();
  const uint8_t* occ = fixed.padded().data();
  const int64_t sx = 1, sy = fixed.padded_dims().x(),
                sz = static_cast<int64_t>(fixed.padded_dims().x()) * fixed.padded_dims().y();
  const double ka = ParabolicKernel::A(), kb = ParabolicKernel::B();
  JOINTSYNTH_DEMAND(options.subsamples >= 1 && options.subsamples <= 8);
  // Sub-sample offsets in moving voxel units, already rotated into the fixed lattice.
  std::vector<Eigen::Vector3d> offsets;
  const int n_sub = options.subsamples;
  for (int a = 0; a < n_sub; ++a)
    for (int b = 0; b < n_sub; ++b)
      for (int c = 0; c < n_sub; ++c) {
        const Eigen::Vector3d o((a + 0.5) / n_sub - 0.5, (b + 0.5) / n_sub - 0.5, (c + 0.5) / n_sub - 0.5);
        offsets.push_back(R * o);
      }
  const double weight = 1.0 / static_cast<double>(offsets.size());

  OverlapResult result;
  double total = 0;
  for (size_t b = 0; b < bricks.size(); ++b) {
    if (!moving_brick_mask.empty() && !moving_brick_mask[b]) continue;
    const Brick& brick = bricks[b];
    double brick_sum = 0;
    const Eigen::Vector3i* v = moving.bricks().voxels().data() + brick.first;
    for (int32_t q = 0; q < brick.count; ++q) {
     const Eigen::Vector3d centre = R * v[q].cast<double>() + t;
     for (const Eigen::Vector3d& offset : offsets) {
      const Eigen::Vector3d c = centre + offset;
      const double fx = std::floor(c.x()), fy = std::floor(c.y()), fz = std::floor(c.z());
      // The cell's corners are valid padded lookups for floor(c) in [-1, n-1].
      if (fx < -1 || fy < -1 || fz < -1 || fx > n.x() - 1 || fy > n.y() - 1 || fz > n.z() - 1)
        continue;
      const int ix = static_cast<int>(fx), iy = static_cast<int>(fy), iz = static_cast<int>(fz);
      const double u[2] = {c.x() - fx, 1.0 - (c.x() - fx)};
      const double w[2] = {c.y() - fy, 1.0 - (c.y() - fy)};
      const double z[2] = {c.z() - fz, 1.0 - (c.z() - fz)};
      const int64_t base = (ix + 1) * sx + (iy + 1) * sy + (iz + 1) * sz;
      double s = 0;
      for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) {
            if (!occ[base + dx * sx + dy * sy + dz * sz]) continue;
            const double d2 = u[dx] * u[dx] + w[dy] * w[dy] + z[dz] * z[dz];
            if (d2 >= 1.0) continue;
            const double d = std::sqrt(d2);
            s += 1.0 + kb * d + ka * d * d;
          }
      brick_sum += std::min(1.0, s) * weight;
     }
    }
    result.voxels_visited += brick.count;
    total += brick_sum;
  }
  result.volume_mm3 = total * h * h * h;
  return result;
}

}  // namespace jointsynth
