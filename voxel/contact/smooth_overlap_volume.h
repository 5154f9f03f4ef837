#pragma once
// jointsynth's anti-aliased volume of intersection (docs/method.md#anti-aliased-measures), the robust method's
// replacement for the thesis's kernel overlap (voxel/contact/overlap_volume.h):
//
//   V = h³ · Σ_u (1/n³) Σ_{k=1..n³} ψ(φ_F(c_{u,k})),   ψ(φ) = clamp(½ + σ√(2π)·(φ − ½), 0, 1)
//
// - u runs over the occupied voxels of the moving body M; c_{u,k} is a point in each of u's n³
//   sub-cells, jittered within its sub-cell by a hash of (u, k) and fixed to the body, mapped into
//   the fixed body F's grid frame;
// - φ_F is F's occupancy blurred by a Gaussian of σ voxels (voxel/contact/smooth_field.h), sampled
//   trilinearly. The blur removes F's staircase (it suppresses the lattice frequency by exp(−2π²σ²));
//   its level set ½ is F's smooth surface, crossed with slope 1/(σ√(2π)) per voxel;
// - ψ maps φ_F back to an occupancy ramp one voxel wide centred on that surface (1 inside, 0 beyond
//   half a voxel outside), so that V measures the geometric overlap with F's smooth surface and not
//   the blur's long tail.
// The thesis's kernel scores every moving point against F's 0/1 lattice, so V depends on where the
// point falls within F's cell and rises coherently when the two lattices align. Here V varies
// smoothly with sub-voxel motion, and the jitter keeps the trilinear interpolation's residual ripple
// from adding up coherently at aligned poses (with one offset pattern in every voxel, all samples
// would share a few phases relative to F's lattice there).
//
// V is exactly 0 once every sub-sample is farther than reach_vox() from F's occupied voxel centres;
// the broad phase culls with that reach.
//
// The slope. With a direction d (F frame, unit), Volume also returns dV/ds for the moving body
// translated by s·d, from the same samples: h³/n³ Σ gain·∇φ_F(c)·d over the samples on the ramp
// (0 < ψ < 1), the exact derivative of the piecewise-trilinear V wherever it is differentiable. The
// robust V0 search (sim/search/volume_constraint.h) uses it for Newton steps.
//
// Cost. Voxels are visited in slabs (the voxels of one brick with the same z index, in brick order;
// a brick is first tested whole the same way);
// a slab whose centre's lattice cell is farther (Chebyshev, in cells) from every kNear cell than its
// voxels' reach is skipped whole: each of its voxels would have been skipped one by one, so V is
// bitwise the same (`skip_far_slabs = false` checks it in the tests). Within a slab, a voxel found
// far from the field vouches for the next voxels near it (a run skip, same argument). A voxel whose
// sub-samples' trilinear corners all give ψ = 1 adds 1 per sub-sample without reading the field, and
// each sub-sample is first looked up in a byte of per-cell flags, so that only the cells on the ramp
// are interpolated (cell_flags_ below; bitwise the same V and dV/ds, checked against a brute-force
// sum in the tests).

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "voxel/base/body.h"
#include "voxel/support/huge_pages.h"
#include "voxel/support/parallel.h"
#include "voxel/contact/overlap_volume.h"
#include "voxel/contact/smooth_field.h"

namespace jointsynth {

class SmoothOverlap {
 public:
  SmoothOverlap() = default;
  /// Blurs `fixed` (σ = sigma_vox) and draws `moving`'s sub-samples, on `threads` workers (bitwise the
  /// same whatever the count). Pre: equal voxel edges, sigma_vox ≥ 0.5, 1 ≤ subsamples ≤ 8.
  static SmoothOverlap Build(const VoxelBody& fixed, const VoxelBody& moving, double sigma_vox, int subsamples,
                             int threads = 1);

  /// V in mm³ with the moving grid placed in the fixed grid frame by X_FM (mm → mm). Masked bricks
  /// (see ComputeOverlapVolume) are skipped; sums are taken per brick, then over bricks in order, so
  /// the result is bitwise identical to the unmasked one when the mask drops only bricks beyond reach.
  OverlapResult Volume(const Eigen::Isometry3d& X_FM, std::span<const uint8_t> moving_brick_mask = {}) const;

  struct Query {
    std::span<const uint8_t> moving_brick_mask;  // as for Volume
    /// Non-null: also compute dV/ds along this unit direction (F frame) into slope_mm2.
    const Eigen::Vector3d* slope_direction_F = nullptr;
    /// false: per-voxel tests only (same V, bitwise); true also skips whole slabs, and runs of voxels
  /// near one found far from the field (near_distance_).
  bool skip_far_slabs = true;
    /// Non-null: brick sums on the team's threads, added in brick order (V bitwise the same).
    WorkerTeam* team = nullptr;
  };
  struct Result {
    double volume_mm3 = 0;
    double slope_mm2 = 0;        // dV/ds, mm³ per mm; 0 unless asked for
    int64_t voxels_visited = 0;  // moving voxels in visited bricks
    int64_t slabs_skipped = 0;   // slabs skipped whole
    int64_t samples_interpolated = 0;  // sub-samples read trilinearly (the rest decided by cell_flags_)
  };
  Result Evaluate(const Eigen::Isometry3d& X_FM, const Query& query) const;

  /// How far from the fixed body's occupied voxel centres to a moving voxel centre V can be non-zero,
  /// voxels: the field's reach plus a jittered sub-sample's largest offset (½√3).
  double reach_vox() const { return field_.reach_vox() + 0.5 * std::sqrt(3.0); }
  const SmoothField& field() const { return field_; }
  /// The per-cell flags and Chebyshev near distances below, one per lattice point of field() (for
  /// the tests, which check them against their definitions).
  static constexpr uint8_t kNear = 1, kVoxelSurelyOne = 2, kCellSurelyOne = 4, kCellMixed = 8;
  static constexpr int kMaxNearDistance = 15;
  std::span<const uint8_t> cell_flags() const { return cell_flags_; }
  std::span<const uint8_t> near_distance() const { return near_distance_; }

 private:
  SmoothField field_;
  double gain_ = 1;  // σ√(2π)
  double voxel_mm_ = 1;
  int samples_per_voxel_ = 1;
  // The moving body's sub-samples in its grid frame (mm), samples_per_voxel_ per voxel, in the
  // order of moving.bricks().voxels(); brick_first_/brick_count_ copy the brick index.
  HugePageVector<Eigen::Vector3d> samples_G_mm_;
  HugePageVector<Eigen::Vector3d> centres_G_mm_;  // one per moving voxel, same order
  std::vector<Eigen::Vector3i> voxels_;        // their grid indices, same order
  std::vector<int32_t> brick_first_, brick_count_;
  // cell_flags_[cell], one byte per lattice point (the cell whose lower corner it is):
  // - kNear: some field value at the lattice points cell − 1 … cell + 2 (per axis) exceeds the ramp's
  //   zero, ½ − ½/gain. A jittered sub-sample lies within ½√3 < 1 voxel of its voxel centre, so its
  //   trilinear corners are among those points: a voxel whose centre falls in a cell without kNear
  //   contributes exactly 0 and is skipped (the sum is bitwise the same).
  // - kVoxelSurelyOne: every field value at cell − 1 … cell + 2 gives ψ ≥ 1 (with a margin): each
  //   sub-sample of a voxel whose centre falls here reads ψ = 1 exactly, and adds 1 without a read.
  // - kCellSurelyOne / kCellMixed: the same two tests on the cell's own 8 corners, per sub-sample;
  //   a cell with neither has every corner at or below zero (ψ = 0). Only kCellMixed is interpolated.
  HugePageVector<uint8_t> cell_flags_;
  // near_distance_[cell]: Chebyshev distance in cells to the nearest cell with kNear, saturated
  // at kMaxNearDistance + 1.
  HugePageVector<uint8_t> near_distance_;
  struct Slab {
    int32_t first = 0, count = 0;
    Eigen::Vector3d centre_G_mm;  // the mean of its voxel centres
    int reach_cells = 0;          // ⌈max distance of a voxel centre from centre_G_mm⌉, in cells
  };
  std::vector<Slab> slabs_;
  std::vector<int32_t> brick_slab_first_, brick_slab_count_;
  std::vector<Slab> brick_wholes_;  // each brick as one slab, skipped whole by the same test
  // Build's two halves after the field and the sub-samples.
  void BuildCellFlags(int threads);
  void BuildSlabs(std::span<const Brick> bricks);
  /// The slab of voxels first … first + count − 1: their mean centre and reach.
  Slab MakeSlab(int32_t first, int32_t count) const;
  /// The lattice cell of `c` (lattice units) into *index; false outside the lattice.
  bool CellIndex(const Eigen::Vector3d& c, int64_t* index) const;
  struct BrickSum {
    double sum = 0, slope = 0;  // ψ over the brick's sub-samples, and dψ/ds (kSlope)
    int64_t skipped = 0;        // slabs skipped whole
    int64_t interpolated = 0;   // sub-samples read trilinearly
  };
  /// One brick's sums, in the brick's own voxel order (EvaluateImpl adds them in brick order).
  template <bool kSlope>
  void BrickSums(size_t b, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const Eigen::Vector3d& direction,
                 const Query& query, BrickSum* out) const;
  template <bool kSlope>
  Result EvaluateImpl(const Eigen::Isometry3d& X_FM, const Query& query) const;
};

}  // namespace jointsynth
