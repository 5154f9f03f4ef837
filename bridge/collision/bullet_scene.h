#pragma once
// BulletScene: the two bodies of a scene hosted in Bullet (docs/method.md#broad-phase). It answers the scene-level
// questions (poses, world AABBs, are the bodies near, how far apart are they along a direction);
// the brick-pair culling that the voxel narrow phase uses is bridge/collision/broad_phase.h (FCL).
//
// Model:
//  - Each body is a btCompoundShape with one btBoxShape child per non-empty brick of its
//    BrickIndex. A child's box is the bounding box of the brick's occupied voxels' extents,
//    [(lo − ½)·h, (hi + ½)·h] in the grid frame (bridge/collision/brick_boxes.h), so the compound covers every
//    occupied voxel. The compound's frame is the grid frame G; its world transform is X_WG.
//  - Both bodies live in one btCollisionWorld with a btDbvtBroadphase. The fixed body sits at its
//    grid's X_WG for ever; the moving body starts at its grid's X_WG and is moved by SetMovingPose.
//  - Units: 1 Bullet unit = 1 mm, world frame W = Bullet's frame. Bullet is the double-precision
//    build (bullet-float64, BT_USE_DOUBLE_PRECISION); Create checks btIsDoublePrecision() and stops
//    loudly (JOINTSYNTH_DEMAND) on a mismatch, which would be a build bug.
//  - Every collision margin is set to 0 explicitly (Bullet's default 0.04 units would be 0.04 mm
//    of phantom padding here), and no query uses gContactBreakingThreshold: AABBs are taken from
//    the shapes themselves, and margins enter only through the margin_mm arguments below.
// No Bullet type appears in this header; every Bullet object is owned by the pimpl (RAII).
// Not thread-safe: one BulletScene per thread.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "bridge/collision/brick_boxes.h"
#include "bridge/collision/brick_pair.h"
#include "voxel/base/body.h"
#include "voxel/base/error.h"

namespace jointsynth {

enum class SceneBody { kFixed = 0, kMoving = 1 };

class BulletScene {
 public:
  /// Builds the scene. Fails (an Error naming the body) when a body has no occupied voxel (a
  /// default-constructed VoxelBody; BuildScene already rejects empty shapes as user errors) or when
  /// the voxel sizes differ. The bodies are copied into Bullet shapes; they need not outlive the scene.
  static Expected<BulletScene> Create(const VoxelBody& fixed, const VoxelBody& moving);

  BulletScene(BulletScene&&) noexcept;
  BulletScene& operator=(BulletScene&&) noexcept;
  ~BulletScene();

  /// Places the moving body: X_WM is the world pose of the moving body's grid frame (mm).
  void SetMovingPose(const Eigen::Isometry3d& X_WM);
  const Eigen::Isometry3d& moving_pose() const;

  /// World AABB of a body at its current pose, mm: Bullet's btCompoundShape::getAabb, i.e. the
  /// world box around the body's grid-frame bounding box of brick boxes, rotated (so it is tight
  /// for axis-aligned poses and looser when rotated). Margins are 0.
  Aabb WorldAabb(SceneBody body) const;

  /// True when the bodies' world AABBs, the moving one grown by margin_mm ≥ 0 on every side,
  /// overlap (closed intervals). Answered by Bullet's btDbvtBroadphase (the proxies' AABBs are set
  /// to exactly these boxes and the overlapping pair cache is consulted; the broadphase's own
  /// fattened leaves are filtered by the exact boxes). False ⇒ no moving voxel centre is within
  /// margin_mm + 1 voxel of a fixed voxel centre.
  bool BodiesNear(double margin_mm);

  /// The brick pairs whose world AABBs overlap when each moving brick's world AABB is grown by
  /// margin_mm ≥ 0 on every side: Bullet's btDbvt trees over the compounds' children, tree against
  /// tree. Sorted by (fixed_brick, moving_brick). With margin_mm = reach_vox·h and a fixed grid
  /// whose X_WG is a pure translation, this is the same set as BroadPhase's candidate pairs.
  std::vector<BrickPair> NearBrickPairs(double margin_mm);
  /// !NearBrickPairs(margin_mm).empty(), without listing the pairs: the same tree-against-tree
  /// descent, stopped at the first overlapping leaf pair (a leaf pair overlaps only where all its
  /// ancestors' volumes do, since each contains its children, so the answer is the same).
  bool AnyNearBrickPair(double margin_mm);

  /// Separation hint for the contact search's bracket, along a world direction d (any length > 0;
  /// it is normalised): gap_mm = min over the moving AABB of d̂·p − max over the fixed AABB of d̂·p.
  /// If gap_mm > 0, then for every travel 0 ≤ s < gap_mm the moving body translated by −s·d̂ keeps
  /// its AABB disjoint from the fixed one, so every pair of voxel centres stays more than one voxel
  /// apart (each brick box has ½ voxel to spare around its centres): the kernel overlap is 0 and the
  /// intersection set is empty. gap_mm ≤ 0 says nothing (the AABB projections overlap).
  double AabbGapAlong_mm(const Eigen::Vector3d& direction_W) const;

  /// First brick contact along a world direction d (any length > 0; normalised): every moving brick
  /// box, grown by margin_mm ≥ 0 on every side and placed at the current pose, is swept by
  /// Bullet's convex sweep (btCollisionWorld::convexSweepTest) from its place to max_travel_mm
  /// along d̂ against the fixed compound (whose children sit in a dynamic AABB tree). Only bricks
  /// whose swept AABB meets some fixed brick box (the brick-level btDbvt) are swept. Returns the
  /// smallest travel at which a grown moving box touches a fixed box, or max_travel_mm when none
  /// does within it; 0 when one already touches (the grown brick AABBs of NearBrickPairs meet:
  /// AnyNearBrickPair). For every travel below it the moving body translated by s·d̂ keeps each
  /// grown brick box apart from every fixed brick box, so a measure
  /// whose reach is margin_mm (from the moving voxels' cubes to fixed voxel centres) is 0 there.
  double FirstBrickContactAlong_mm(const Eigen::Vector3d& direction_W, double margin_mm, double max_travel_mm);
  /// Moving bricks swept by the last FirstBrickContactAlong_mm.
  int last_swept_bricks() const;

  int brick_count(SceneBody body) const;
  double voxel_mm() const;

 private:
  struct Impl;
  explicit BulletScene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace jointsynth
