#include "voxel/contact/smooth_field.h"

#include <cmath>

#include "voxel/base/demand.h"

namespace jointsynth {

SmoothField::SmoothField(const VoxelGrid& grid, double sigma_vox)
    : voxel_mm_(grid.voxel_mm()), sigma_vox_(sigma_vox) {
  JOINTSYNTH_DEMAND(sigma_vox >= 0);
  int exponent = 0;
  inverse_voxel_is_exact_ = std::frexp(voxel_mm_, &exponent) == 0.5;
  inverse_voxel_per_mm_ = 1.0 / voxel_mm_;
  const int radius = sigma_vox > 0 ? static_cast<int>(std::ceil(3 * sigma_vox)) : 0;
  pad_ = radius + 1;
  dims_ = grid.dims().array() + 2 * pad_;
  const int64_t nx = dims_.x(), ny = dims_.y(), nz = dims_.z();
  std::vector<float> a(static_cast<size_t>(nx * ny * nz), 0.0f);
  const auto at = [&](int64_t i, int64_t j, int64_t k) { return i + nx * (j + ny * k); };
  for (int k = 0; k < grid.dims().z(); ++k)
    for (int j = 0; j < grid.dims().y(); ++j)
      for (int i = 0; i < grid.dims().x(); ++i)
        if (grid.occupied(i, j, k)) a[at(i + pad_, j + pad_, k + pad_)] = 1.0f;
  if (radius > 0) {
    std::vector<double> kernel(2 * radius + 1);
    double sum = 0;
    for (int r = -radius; r <= radius; ++r) sum += kernel[r + radius] = std::exp(-0.5 * r * r / (sigma_vox * sigma_vox));
    for (double& w : kernel) w /= sum;
    std::vector<float> b(a.size(), 0.0f);
    const int64_t strides[3] = {1, nx, nx * ny};
    const int64_t extent[3] = {nx, ny, nz};
    // Three separable passes (x, y, z), each in a fixed order: deterministic to the bit.
    for (int axis = 0; axis < 3; ++axis) {
      const int64_t s = strides[axis];
      for (int64_t k = 0; k < nz; ++k)
        for (int64_t j = 0; j < ny; ++j)
          for (int64_t i = 0; i < nx; ++i) {
            const int64_t idx = at(i, j, k);
            const int64_t coord = axis == 0 ? i : axis == 1 ? j : k;
            double v = 0;
            for (int r = -radius; r <= radius; ++r) {
              const int64_t c = coord + r;
              if (c < 0 || c >= extent[axis]) continue;
              v += kernel[r + radius] * a[idx + r * s];
            }
            b[idx] = static_cast<float>(v);
          }
      std::swap(a, b);
    }
  }
  values_ = std::move(a);
}

}  // namespace jointsynth
