#pragma once
// SmoothField: a body's 0/1 occupancy blurred by a Gaussian and sampled trilinearly — the smooth
// data on which jointsynth's anti-aliased contact area is measured (docs/method.md#anti-aliased-measures: "marching
// cubes on the smoothed fields", "trilinear or distance-field occupancy").
//
// The field lives on the body's own lattice, extended by `pad` voxels on every side so that the blur
// has room: lattice point p (0 ≤ p < dims) sits at grid index p − pad, i.e. at (p − pad)·h in the
// body's grid frame G. A Gaussian of σ ≥ 0.7 voxel suppresses the lattice frequency of a 0/1 field by
// exp(−2π²σ²) < 1e-4, so the field (and anything measured on it) no longer "sees" the lattice.

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "voxel/base/grid.h"
#include "voxel/support/huge_pages.h"

namespace jointsynth {

class SmoothField {
 public:
  SmoothField() = default;
  /// Blurs grid's occupancy with a Gaussian of σ = sigma_vox voxels (truncated at 3σ). sigma_vox = 0
  /// keeps the 0/1 values. The passes run on `threads` workers, each writing its own rows: the values
  /// are bitwise the same whatever the count. Pre: sigma_vox ≥ 0, threads ≥ 1.
  SmoothField(const VoxelGrid& grid, double sigma_vox, int threads = 1);

  const Eigen::Vector3i& dims() const { return dims_; }
  int pad() const { return pad_; }
  double sigma_vox() const { return sigma_vox_; }
  /// How far from the body's occupied voxel centres Sample can be non-zero, voxels: the blur's
  /// truncation radius ⌈3σ⌉ plus a cell diagonal (trilinear interpolation).
  double reach_vox() const { return (pad_ - 1) + std::sqrt(3.0); }
  double voxel_mm() const { return voxel_mm_; }
  std::span<const float> values() const { return values_; }

  /// Trilinear value at p_G_mm (the body's grid frame); 0 outside the padded lattice. Inline: it is
  /// the robust overlap's inner loop.
  double Sample(const Eigen::Vector3d& p_G_mm) const {
    Location at;
    return Locate(p_G_mm, &at) ? Interpolate(at) : 0.0;
  }
  /// The same value (bitwise), and the trilinear gradient ∂φ/∂p in 1/mm (0 outside the lattice).
  double SampleWithGradient(const Eigen::Vector3d& p_G_mm, Eigen::Vector3d* gradient_per_mm) const {
    Location at;
    if (!Locate(p_G_mm, &at)) {
      gradient_per_mm->setZero();
      return 0.0;
    }
    *gradient_per_mm = InterpolateGradient(at);
    return Interpolate(at);
  }

  /// Where a point falls on the lattice: the index of its cell's lower corner in values() and its
  /// fractions within the cell (each in [0, 1)). Sample = Locate, then Interpolate (bitwise).
  struct Location {
    int64_t corner = 0;
    double tx = 0, ty = 0, tz = 0;
  };
  /// False where Sample reads 0 without interpolating: the cell (or its upper corners) lies outside
  /// the padded lattice, whose outermost layer is zero (pad ≥ radius + 1).
  bool Locate(const Eigen::Vector3d& p_G_mm, Location* at) const {
    const Eigen::Vector3d q = ToLattice(p_G_mm);
    // floor(q) < 0 or > dims − 2, i.e. q outside [0, dims − 1) (NaN too); inside, floor(q) is the
    // truncation, so the cell and the fractions are those of std::floor, bitwise.
    if (!(q.x() >= 0 && q.y() >= 0 && q.z() >= 0 && q.x() < dims_.x() - 1 && q.y() < dims_.y() - 1 &&
          q.z() < dims_.z() - 1))
      return false;
    const int64_t i = static_cast<int64_t>(q.x()), j = static_cast<int64_t>(q.y()), k = static_cast<int64_t>(q.z());
    at->corner = i + dims_.x() * (j + static_cast<int64_t>(dims_.y()) * k);
    at->tx = q.x() - static_cast<double>(i);
    at->ty = q.y() - static_cast<double>(j);
    at->tz = q.z() - static_cast<double>(k);
    return true;
  }
  /// p_G_mm in lattice units: p_G_mm / voxel_mm + pad. Where the voxel edge is a power of two (0.5 mm,
  /// 1 mm) the division is a multiplication by its exact reciprocal: the same correctly rounded
  /// quotient, bitwise, for a fraction of the cost.
  Eigen::Vector3d ToLattice(const Eigen::Vector3d& p_G_mm) const {
    if (inverse_voxel_is_exact_) return p_G_mm * inverse_voxel_per_mm_ + Eigen::Vector3d::Constant(pad_);
    return p_G_mm / voxel_mm_ + Eigen::Vector3d::Constant(pad_);
  }
  /// The trilinear value at a located point; it lies between the least and the greatest of the
  /// cell's 8 corner values (each lerp of rounded operations stays between its two ends).
  double Interpolate(const Location& at) const {
    const int64_t nx = dims_.x(), nxy = static_cast<int64_t>(dims_.x()) * dims_.y();
    const float* v = values_.data() + at.corner;
    const double tx = at.tx, ty = at.ty, tz = at.tz;
    const double c00 = v[0] + tx * (v[1] - v[0]);
    const double c10 = v[nx] + tx * (v[nx + 1] - v[nx]);
    const double c01 = v[nxy] + tx * (v[nxy + 1] - v[nxy]);
    const double c11 = v[nxy + nx] + tx * (v[nxy + nx + 1] - v[nxy + nx]);
    const double c0 = c00 + ty * (c10 - c00);
    const double c1 = c01 + ty * (c11 - c01);
    return c0 + tz * (c1 - c0);
  }
  /// The trilinear gradient ∂φ/∂p at a located point, 1/mm.
  Eigen::Vector3d InterpolateGradient(const Location& at) const {
    const int64_t nx = dims_.x(), nxy = static_cast<int64_t>(dims_.x()) * dims_.y();
    const float* v = values_.data() + at.corner;
    const double tx = at.tx, ty = at.ty, tz = at.tz;
    const double c00 = v[0] + tx * (v[1] - v[0]);
    const double c10 = v[nx] + tx * (v[nx + 1] - v[nx]);
    const double c01 = v[nxy] + tx * (v[nxy + 1] - v[nxy]);
    const double c11 = v[nxy + nx] + tx * (v[nxy + nx + 1] - v[nxy + nx]);
    const double c0 = c00 + ty * (c10 - c00);
    const double c1 = c01 + ty * (c11 - c01);
    // d/dtx of c00..c11, interpolated like the value; d/dty and d/dtz from the partial sums.
    const double d00 = v[1] - v[0], d10 = v[nx + 1] - v[nx];
    const double d01 = v[nxy + 1] - v[nxy], d11 = v[nxy + nx + 1] - v[nxy + nx];
    const double d0 = d00 + ty * (d10 - d00), d1 = d01 + ty * (d11 - d01);
    const double gx = d0 + tz * (d1 - d0);
    const double gy = (c10 - c00) + tz * ((c11 - c01) - (c10 - c00));
    const double gz = c1 - c0;
    return Eigen::Vector3d(gx, gy, gz) / voxel_mm_;
  }

 private:
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  int pad_ = 0;
  double voxel_mm_ = 1;
  double inverse_voxel_per_mm_ = 1;     // 1 / voxel_mm_
  bool inverse_voxel_is_exact_ = true;  // voxel_mm_ is a power of two
  double sigma_vox_ = 0;
  HugePageVector<float> values_;
};

}  // namespace jointsynth
