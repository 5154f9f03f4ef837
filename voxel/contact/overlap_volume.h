#pragma once
// The thesis's volume of intersection with the parabolic kernel (docs/method.md#overlap-volume, thesis §4.3.2):
//
//   V = h³ · Σ_u min(1, Σ_{w ∈ W(c_u), w occupied in F} p(|c_u − w|))
//
// where u runs over the occupied voxels of the moving body M, c_u is u's centre mapped into the
// fixed body F's lattice (voxel units), W(c_u) are the 8 corners of the fixed cell holding c_u, and
// p is ParabolicKernel. V is *not* the exact overlap (it overestimates by design, up to 27% in the
// thesis's rotated example) and it is not symmetric in F and M.

#include <cstdint>
#include <span>

#include <Eigen/Geometry>

#include "voxel/base/body.h"

namespace jointsynth {

struct OverlapOptions {
  /// Sub-samples per moving voxel along each axis. 1 is the thesis's measure (one sample at the
  /// voxel centre). n > 1 is jointsynth's anti-aliased measure (docs/method.md#anti-aliased-measures): each moving voxel
  /// is represented by n³ points at the centres of its n³ sub-cells, each weighted 1/n³, and every
  /// point is scored with the same kernel and the same min(1, ·). V then varies smoothly with
  /// sub-voxel motion and no longer rewards poses that align the two lattices.
  int subsamples = 1;
};

struct OverlapResult {
  double volume_mm3 = 0;       // ≥ 0; exactly 0 once no moving centre is within one voxel of a fixed one
  int64_t voxels_visited = 0;  // moving voxels whose transformed centre was computed
};

/// Kernel overlap of `moving` placed in `fixed`'s grid frame by X_FM (moving grid frame mm → fixed
/// grid frame mm, i.e. X_WF⁻¹·X_WM). Pre: equal voxel_mm.
///
/// moving_brick_mask, when non-empty, has one entry per moving brick (BrickIndex order); bricks with
/// 0 are skipped. The caller (the broad phase in bridge/) guarantees that skipped bricks contribute
/// exactly zero, so the result is bitwise identical to the unmasked one: sums are taken per brick and
/// then over bricks in a fixed order.
OverlapResult ComputeOverlapVolume(const VoxelBody& fixed, const VoxelBody& moving,
                                   const Eigen::Isometry3d& X_FM,
                                   std::span<const uint8_t> moving_brick_mask = {},
                                   const OverlapOptions& options = {});

}  // namespace jointsynth
