#include "voxel/contact/smooth_field.h"

#include <algorithm>
#include <cmath>

#include "voxel/base/demand.h"
#include "voxel/support/parallel.h"

namespace jointsynth {

SmoothField::SmoothField(const VoxelGrid& grid, double sigma_vox, int threads)
    : voxel_mm_(grid.voxel_mm()), sigma_vox_(sigma_vox) {
  JOINTSYNTH_DEMAND(sigma_vox >= 0 && threads >= 1);
  int exponent = 0;
  inverse_voxel_is_exact_ = std::frexp(voxel_mm_, &exponent) == 0.5;
  inverse_voxel_per_mm_ = 1.0 / voxel_mm_;
  const int radius = sigma_vox > 0 ? static_cast<int>(std::ceil(3 * sigma_vox)) : 0;
  pad_ = radius + 1;
  dims_ = grid.dims().array() + 2 * pad_;
  const int64_t nx = dims_.x(), ny = dims_.y(), nz = dims_.z();
  const int64_t slab = nx * ny, points = slab * nz;
  HugePageVector<float> a(static_cast<size_t>(points), 0.0f);
  const Eigen::Vector3i& g = grid.dims();
  const std::vector<uint8_t>& occupancy = grid.occupancy();  // LinearIndex order
  for (int k = 0; k < g.z(); ++k)
    for (int j = 0; j < g.y(); ++j) {
      const uint8_t* row = occupancy.data() + grid.LinearIndex(0, j, k);
      float* out = a.data() + (pad_ + nx * ((j + pad_) + ny * (k + pad_)));
      for (int i = 0; i < g.x(); ++i) out[i] = row[i] != 0 ? 1.0f : 0.0f;
    }
  if (radius > 0) {
    std::vector<double> kernel(2 * radius + 1);
    double sum = 0;
    for (int r = -radius; r <= radius; ++r) sum += kernel[r + radius] = std::exp(-0.5 * r * r / (sigma_vox * sigma_vox));
    for (double& w : kernel) w /= sum;
    HugePageVector<float> b(a.size());
    // Three separable passes (x, y, z). Each output adds its taps r = −radius … radius in that order,
    // in double, skipping the taps outside the lattice: deterministic to the bit. The array is swept
    // flat, a slab at a time, so that every loop is long and vectorises: a tap that leaves its row (x
    // pass) or its slab (y pass) then reads the neighbouring row's or slab's padding instead, which is
    // still zero at that pass (pad = radius + 1, and a pass spreads values only along its own axis),
    // and adding w·0 = +0 to a sum of non-negative terms leaves it bitwise unchanged. Taps beyond
    // the array's ends are skipped.
    threads = static_cast<int>(std::clamp<int64_t>(threads, 1, nz));
    std::vector<std::vector<double>> sums(static_cast<size_t>(threads), std::vector<double>(static_cast<size_t>(slab)));
    const int64_t strides[3] = {1, nx, slab};
    for (int axis = 0; axis < 3; ++axis) {
      const int64_t stride = strides[axis];
      ParallelFor(nz, threads, [&](int worker, int64_t k) {
        double* acc = sums[static_cast<size_t>(worker)].data();
        const int64_t p0 = k * slab;
        std::fill(acc, acc + slab, 0.0);
        for (int r = -radius; r <= radius; ++r) {
          const double w = kernel[r + radius];
          const int64_t offset = r * stride;
          // p in [p0, p0 + slab) with p + offset in [0, points).
          const int64_t first = std::max<int64_t>(0, -offset - p0), end = std::min<int64_t>(slab, points - offset - p0);
          if (end <= first) continue;
          const float* __restrict src = a.data() + (p0 + offset + first);
          double* __restrict dst = acc + first;
          for (int64_t q = 0; q < end - first; ++q) dst[q] += w * src[q];
        }
        float* __restrict out = b.data() + p0;
        for (int64_t q = 0; q < slab; ++q) out[q] = static_cast<float>(acc[q]);
      });
      std::swap(a, b);
    }
  }
  values_ = std::move(a);
}

}  // namespace jointsynth
