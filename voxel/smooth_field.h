#pragma once
// SmoothField: a body's 0/1 occupancy blurred by a Gaussian and sampled trilinearly — the smooth
// data on which jointsynth's anti-aliased contact area is measured (DESIGN §16 item 1: "marching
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

#include "voxel/grid.h"

namespace jointsynth {

class SmoothField {
 public:
  SmoothField() = default;
  /// Blurs grid's occupancy with a Gaussian of σ = sigma_vox voxels (truncated at 3σ). sigma_vox = 0
  /// keeps the 0/1 values. Pre: sigma_vox ≥ 0.
  SmoothField(const VoxelGrid& grid, double sigma_vox);

  const Eigen::Vector3i& dims() const { return dims_; }
  int pad() const { return pad_; }
  double sigma_vox() const { return sigma_vox_; }
  /// How far from the body's occupied voxel centres Sample can be non-zero, voxels: the blur's
  /// truncation radius ⌈3σ⌉ plus a cell diagonal (trilinear interpolation).
  double reach_vox() const { return (pad_ - 1) + std::sqrt(3.0); }
  double voxel_mm() const { return voxel_mm_; }
  std::span<const float> values() const { return values_; }

  /// Trilinear value at p_G_mm (the body's grid frame); 0 outside the padded lattice.
  double Sample(const Eigen::Vector3d& p_G_mm) const;

 private:
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  int pad_ = 0;
  double voxel_mm_ = 1;
  double sigma_vox_ = 0;
  std::vector<float> values_;
};

}  // namespace jointsynth
