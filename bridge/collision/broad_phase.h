#pragma once
// BroadPhase: FCL's dynamic AABB trees cull brick pairs before the voxel narrow phase (docs/method.md#broad-phase).
//
// The fixed body's bricks sit in one fcl::DynamicAABBTreeCollisionManagerd, built once; the moving
// body's bricks sit in another, whose boxes are moved to each new pose and refitted (update(), not
// rebuilt). Tree against tree gives the candidate brick pairs; the result is a mask over moving
// bricks (and one over fixed bricks) for the masked measures of voxel/ (ComputeOverlapVolume and the
// contact area take a moving_brick_mask).
//
// Frame: everything is computed in the fixed body's grid frame F (mm), where the fixed boxes are
// axis-aligned and exact: Update(X_WM) forms X_FM = X_WF⁻¹·X_WM with X_WF = fixed.grid().X_WG().
//
// Boxes: a brick's box is the box of its occupied voxels' extents, [(lo − ½)·h, (hi + ½)·h] in its
// grid frame (bridge/collision/brick_boxes.h). A moving brick's box is placed by X_FM (an oriented fcl::Box
// with that transform) and its tight F-frame AABB, |R|·e about the centre, is grown by
// pad = reach_vox·h on every side; fixed boxes are not grown.
//
// Why culling never drops a contributing voxel. Let u be an occupied moving voxel with transformed
// centre c (F frame) and w an occupied fixed voxel centre with |c − w| ≤ reach_vox·h (the kernel
// needs |c − w| < h, docs/method.md#overlap-volume; the intersection set needs ≤ field·h·(1 + 1e-9), docs/method.md#contact-area).
//  - c lies in its brick's box X_FM·B (the box holds every centre of the brick, with ½h to spare),
//    hence in that box's F-frame AABB A_M, whatever the rotation: the AABB of a rotated box contains
//    the rotated box.
//  - w lies in its fixed brick's box A_F.
//  - |c − w|_∞ ≤ |c − w|_2 ≤ reach·h, so the point w lies in A_M grown by reach·h on every side.
//    Hence A_M + pad and A_F intersect (closed boxes), FCL reports the pair, and u's brick is kept.
//  - The margin is generous on purpose: the ½h voxel-extent padding on both boxes adds a full h on
//    top of the reach, which absorbs the tolerance 1e-9·h and any rounding in c (~1e-13·h).
//  - The boxes cover whole voxel cubes, not just centres, so the same holds for any sample point
//    inside a moving voxel's cube: culling is also exact for the sub-sampled (anti-aliased) overlap,
//    OverlapOptions::subsamples > 1, whose points lie within ½ voxel of the centre per axis.
// So a culled moving brick has no voxel within the reach of any fixed voxel: each of its voxels
// adds exactly +0.0 to the kernel sum, and the intersection set gets nothing from it; the masked
// measures are bitwise equal to the unmasked ones (they sum per brick, in brick order).
//
// Self-bypass: culling costs an FCL refit + tree-vs-tree pass per Update, which small bodies cannot
// repay. When the moving body has fewer than min_bricks_to_cull bricks, Update returns an empty mask
// (= every brick) without touching FCL. The default threshold is measured in tests/bench/cull_bench.cc
// (see the comment on CullOptions::min_bricks_to_cull).
//
// Not thread-safe; each thread owns its BroadPhase. No FCL type appears in this header.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "bridge/collision/brick_pair.h"
#include "voxel/base/body.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct CullOptions {
  bool enabled = true;    // false: Update always returns the empty (= all bricks) mask
  /// Reach of the measure in voxels: a moving voxel is kept when a fixed voxel centre may be within
  /// reach_vox·h of its centre. 1 for the kernel overlap; max(1, field_vox) for the contact area.
  double reach_vox = 1.0;
  /// Below this many moving bricks Update bypasses FCL and returns the empty mask. Measured with
  /// tests/bench/cull_bench.cc (CPU time, one thread): Update costs ~40 ns per moving brick and an
  /// unculled kernel pass ~6–8 ns per moving voxel. For a sphere resting on a slab, culling forced on
  /// gives 0.90× at 1 brick (d = 6), 1.00× at 7 bricks (d = 10), 1.5× at 8 (d = 14), 2.7× at 26,
  /// 5.4× at 54: the break-even is ~7–8 bricks. The thesis's small scenes (two 2³ cubes; a 9³ cube
  /// and a d = 7 sphere) have 1 moving brick each and are bypassed.
  int min_bricks_to_cull = 8;
  bool collect_pairs = false;  // fill CullResult::pairs (sorted); costs a sort per Update
  /// > 0 (mm): cull with the reach grown by this margin and return that same result again while no
  /// point of the moving body's bounding box has moved more than the margin since (a search's
  /// nearby poses share one FCL pass). Each such mask keeps every brick the exact cull would keep
  /// (the moved brick lies within its grown box), so the measures stay bitwise the same; only
  /// candidate_pairs and moving_voxels_kept count the grown cull. Ignored with collect_pairs.
  double reuse_within_mm = 0;
  /// With reuse_within_mm > 0: a unit direction (F frame) along which the reuse reaches farther, by
  /// reuse_along_mm each way (a V0 search presses the moving body along one direction: one FCL pass
  /// serves its whole travel). The grown boxes also cover the segment ±reuse_along_mm·d, and a
  /// result is reused while every point of the moving bounding box has moved by at most
  /// reuse_within_mm from some point of that segment about where it was culled. Zero: no direction.
  Eigen::Vector3d reuse_along_F = Eigen::Vector3d::Zero();
  double reuse_along_mm = 0;
};

struct CullResult {
  /// One entry per moving brick (BrickIndex order), 1 = visit, 0 = contributes exactly nothing.
  /// Empty means "every brick" (culling disabled or bypassed).
  std::vector<uint8_t> moving_brick_mask;
  /// The same over fixed bricks: 1 when the fixed brick is in some candidate pair. Empty = all.
  std::vector<uint8_t> fixed_brick_mask;
  /// Candidate (fixed, moving) pairs, sorted; filled only with CullOptions::collect_pairs.
  std::vector<BrickPair> pairs;
  int64_t candidate_pairs = 0;       // number of candidate pairs (also without collect_pairs)
  int64_t moving_voxels_kept = 0;    // occupied moving voxels in kept bricks (all when bypassed)
  /// false ⇒ no moving voxel centre is within reach of a fixed voxel centre: every measure is 0.
  /// true when some pair is a candidate, or when culling was bypassed (nothing is known).
  bool near = true;
  bool bypassed = false;             // the mask is empty because culling was disabled or bypassed
};

class BroadPhase {
 public:
  /// Pre: both bodies non-empty (VoxelBody demands it; a default-constructed VoxelBody is a bug),
  /// equal voxel_mm, reach_vox ≥ 0 and finite. The bodies must outlive the BroadPhase.
  /// Construction costs O(n log n) in the number of bricks (tens of µs for a thousand bricks).
  BroadPhase(const VoxelBody& fixed, const VoxelBody& moving, const CullOptions& options = {});
  /// The same, reporting a violated precondition as an Error instead of stopping.
  static Expected<BroadPhase> Create(const VoxelBody& fixed, const VoxelBody& moving,
                                     const CullOptions& options = {});

  BroadPhase(BroadPhase&&) noexcept;
  BroadPhase& operator=(BroadPhase&&) noexcept;
  ~BroadPhase();

  /// Culls at the pose X_WM (world pose of the moving body's grid frame, mm). The reference stays
  /// valid until the next Update or the BroadPhase's destruction. A pose with a NaN or infinity
  /// gives the bypassed result (empty masks = every brick), never a culled one.
  const CullResult& Update(const Eigen::Isometry3d& X_WM);
  /// The same at the moving grid's pose in the fixed body's grid frame, X_FM = X_WF⁻¹·X_WM (X_WF the
  /// fixed grid's X_WG), for a caller that holds it already (sim/search/placement.h).
  const CullResult& UpdateInFixedFrame(const Eigen::Isometry3d& X_FM);

  int moving_brick_count() const;
  int fixed_brick_count() const;
  bool bypasses() const;  // true when every Update bypasses FCL (disabled or too few bricks)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jointsynth
