#include "bridge/collision/bullet_scene.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bridge/collision/broad_phase.h"
#include "tests/bridge/collision/bridge_fixtures.h"
#include "voxel/contact/overlap_volume.h"

namespace jointsynth {
namespace {

using bridge_test::Box;
using bridge_test::CullScene;
using bridge_test::kPi;
using bridge_test::RandomPose;
using bridge_test::Scenes;

BulletScene MakeScene(const VoxelBody& fixed, const VoxelBody& moving) {
  Expected<BulletScene> scene = BulletScene::Create(fixed, moving);
  JOINTSYNTH_DEMAND(scene.ok());
  return std::move(scene).value();
}

void ExpectAabbNear(const Aabb& a, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double tol) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.min_mm[i], lo[i], tol) << "axis " << i;
    EXPECT_NEAR(a.max_mm[i], hi[i], tol) << "axis " << i;
  }
}

// A box of n voxels of edge h centred at c occupies [c − n·h/2, c + n·h/2] (docs/method.md#voxel-conventions lattice): the
// compound of brick boxes must give exactly that, with no margin added, also after a 90° turn.
TEST(BulletSceneTest, WorldAabbIsTheVoxelExtent) {
  const VoxelBody fixed = Box("f", {10, 6, 4}, 0.5, {1, 2, 3});
  const VoxelBody moving = Box("m", {10, 6, 4}, 0.5, {0, 0, 0});  // 10 voxels: 2 bricks along x
  BulletScene scene = MakeScene(fixed, moving);
  EXPECT_EQ(scene.brick_count(SceneBody::kFixed), static_cast<int>(fixed.bricks().bricks().size()));
  ExpectAabbNear(scene.WorldAabb(SceneBody::kFixed), {-1.5, 0.5, 2.0}, {3.5, 3.5, 4.0}, 1e-12);
  ExpectAabbNear(scene.WorldAabb(SceneBody::kMoving), {-2.5, -1.5, -1.0}, {2.5, 1.5, 1.0}, 1e-12);

  // Turn the moving body 90° about y about its centre and move it to p: x and z extents swap.
  const Eigen::Vector3d p(7, -3, 2);
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  turn.translation() = p;
  scene.SetMovingPose(turn * moving.grid().X_WG());
  ExpectAabbNear(scene.WorldAabb(SceneBody::kMoving), p - Eigen::Vector3d(1.0, 1.5, 2.5),
                 p + Eigen::Vector3d(1.0, 1.5, 2.5), 1e-12);
}

// Bullet runs in double precision: 1 µm at 1 km from the origin survives (a float build would lose
// it; its spacing there is ~0.06 mm).
TEST(BulletSceneTest, DoublePrecision) {
  const VoxelBody fixed = Box("f", {2, 2, 2}, 1.0);
  const VoxelBody moving = Box("m", {2, 2, 2}, 1.0);
  BulletScene scene = MakeScene(fixed, moving);
  Eigen::Isometry3d X = moving.grid().X_WG();
  X.translation().x() += 1e6 + 1e-3;
  scene.SetMovingPose(X);
  EXPECT_NEAR(scene.WorldAabb(SceneBody::kMoving).min_mm.x() - 1e6, -1.0 + 1e-3, 1e-9);
}

// Margins are exactly what the caller passes (no Bullet default of 0.04, no contact threshold):
// two 8³ boxes, the upper one `gap` mm above the touch (extents meeting).
TEST(BulletSceneTest, BodiesNearHonoursTheMarginExactly) {
  const VoxelBody fixed = Box("f", {8, 8, 8}, 1.0);
  for (double gap : {0.0, 0.01, 0.25}) {
    SCOPED_TRACE(gap);
    const VoxelBody moving = Box("m", {8, 8, 8}, 1.0, {0, 8 + gap, 0});
    BulletScene scene = MakeScene(fixed, moving);
    EXPECT_EQ(scene.BodiesNear(0), gap == 0);  // touching boxes overlap (closed intervals)
    EXPECT_TRUE(scene.BodiesNear(gap + 1e-9));
    if (gap > 0) {
      EXPECT_FALSE(scene.BodiesNear(0.9 * gap));
    }
    EXPECT_NEAR(scene.AabbGapAlong_mm({0, 1, 0}), gap, 1e-12);
    EXPECT_NEAR(scene.AabbGapAlong_mm({0, 3, 0}), gap, 1e-12);  // direction is normalised
    EXPECT_NEAR(scene.AabbGapAlong_mm({0, -1, 0}), -16 - gap, 1e-12);
    // Along (1, 1, 0)/√2: moving box [−4, 4] × [4 + g, 12 + g] projects to [g/√2, (16 + g)/√2],
    // the fixed [−4, 4]² to [−8/√2, 8/√2].
    EXPECT_NEAR(scene.AabbGapAlong_mm({1, 1, 0}), (gap - 8) / std::sqrt(2.0), 1e-12);
    // Moving away and back: the broadphase pair cache follows.
    Eigen::Isometry3d away = moving.grid().X_WG();
    away.translation().y() += 50;
    scene.SetMovingPose(away);
    EXPECT_FALSE(scene.BodiesNear(10));
    scene.SetMovingPose(moving.grid().X_WG());
    EXPECT_TRUE(scene.BodiesNear(gap + 1e-9));
  }
}

// The separation hint's promise: translating the moving body by −s·d̂ for s < gap keeps the
// kernel overlap exactly 0.
TEST(BulletSceneTest, GapAlongDirectionIsASafeBracketStart) {
  std::mt19937_64 rng(11);
  const VoxelBody fixed = Box("f", {16, 6, 16}, 0.5);
  const VoxelBody moving = bridge_test::Sphere("m", 12, 0.5, {0, 8, 0});
  BulletScene scene = MakeScene(fixed, moving);
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d X_WM = RandomPose(rng, moving.grid().X_WG(), {0, 8, 0}, 2.0, kPi);
    const Eigen::Vector3d d = Eigen::Vector3d(0.3 * u(rng), 1, 0.3 * u(rng)).normalized();
    scene.SetMovingPose(X_WM);
    const double gap = scene.AabbGapAlong_mm(d);
    if (gap <= 0) continue;
    Eigen::Isometry3d moved = X_WM;
    moved.translation() -= 0.999 * gap * d;
    const Eigen::Isometry3d X_FM = fixed.grid().X_WG().inverse(Eigen::Isometry) * moved;
    EXPECT_EQ(ComputeOverlapVolume(fixed, moving, X_FM).volume_mm3, 0.0) << trial;
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

// The brick sweep: boxes facing each other across a gap g along −y touch after g − margin of travel
// (exactly, for axis-aligned boxes); after random turns and shifts, translating the moving body by
// just less than the swept travel leaves every kernel overlap (reach one voxel) at 0, and just past a
// touch the sweep reports 0.
TEST(BulletSceneTest, BrickSweepFindsTheFirstBrickContact) {
  const VoxelBody fixed = Box("f", {16, 6, 16}, 0.5);  // y ∈ [−1.5, 1.5] mm
  const VoxelBody lifted = Box("m", {6, 6, 6}, 0.5, {0, 7.0, 0});  // y ∈ [5.5, 8.5]: gap 4 mm
  BulletScene aligned = MakeScene(fixed, lifted);
  const Eigen::Vector3d down(0, -1, 0);
  EXPECT_NEAR(aligned.FirstBrickContactAlong_mm(down, 0.0, 20.0), 4.0, 1e-6);
  EXPECT_NEAR(aligned.FirstBrickContactAlong_mm(down, 0.75, 20.0), 3.25, 1e-6);
  EXPECT_EQ(aligned.FirstBrickContactAlong_mm(down, 0.0, 2.0), 2.0);                 // not within reach
  EXPECT_NEAR(aligned.FirstBrickContactAlong_mm(Eigen::Vector3d(0, 1, 0), 0.0, 20.0), 20.0, 1e-9);  // away
  EXPECT_GT(aligned.last_swept_bricks(), -1);

  std::mt19937_64 rng(5);
  const VoxelBody fixed2 = Box("f", {16, 6, 16}, 0.5);
  const VoxelBody moving = bridge_test::Sphere("m", 12, 0.5, {0, 8, 0});
  BulletScene scene = MakeScene(fixed2, moving);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Isometry3d X_WM = RandomPose(rng, moving.grid().X_WG(), {0, 8, 0}, 2.0, kPi);
    scene.SetMovingPose(X_WM);
    const double h = 0.5;
    const double travel = scene.FirstBrickContactAlong_mm(down, h, 20.0);
    Eigen::Isometry3d moved = X_WM;
    moved.translation() += 0.999 * travel * down;
    const Eigen::Isometry3d X_FM = fixed2.grid().X_WG().inverse(Eigen::Isometry) * moved;
    EXPECT_EQ(ComputeOverlapVolume(fixed2, moving, X_FM).volume_mm3, 0.0) << trial;
    // Pressed 2 mm past the touch of the bare boxes, the sweep starts in contact.
    Eigen::Isometry3d pressed = X_WM;
    pressed.translation() += (scene.FirstBrickContactAlong_mm(down, 0.0, 20.0) + 2.0) * down;
    scene.SetMovingPose(pressed);
    EXPECT_EQ(scene.FirstBrickContactAlong_mm(down, 0.0, 20.0), 0.0) << trial;
    checked += travel > 0;
  }
  EXPECT_GT(checked, 20);
}

// Bullet and FCL agree: with the same pose and the same inflation (margin = reach·h on the moving
// bricks), Bullet's brick trees report exactly the candidate pairs of BroadPhase (and
// AnyNearBrickPair says whether there is one), so both say the
// bodies are near at the same poses; and Bullet's coarser body-level test is never "far" when FCL
// says "near" (brick boxes lie inside the body boxes). The fixed grids here are translated only, so
// world and fixed-frame AABBs are the same boxes.
TEST(BulletSceneTest, BulletAndFclAgreeOnNearPairs) {
  std::mt19937_64 rng(2024);
  for (double reach : {1.0, 1.5}) {
    for (const CullScene& s : Scenes()) {
      if (!s.fixed.grid().X_WG().linear().isIdentity()) continue;
      SCOPED_TRACE(s.name + " reach " + std::to_string(reach));
      BulletScene bullet = MakeScene(s.fixed, s.moving);
      CullOptions options;
      options.reach_vox = reach;
      options.min_bricks_to_cull = 0;
      options.collect_pairs = true;
      BroadPhase fcl(s.fixed, s.moving, options);
      const double margin_mm = reach * s.fixed.voxel_mm();
      int near = 0;
      for (int trial = 0; trial < 60; ++trial) {
        const Eigen::Isometry3d X_WM =
            RandomPose(rng, s.moving.grid().X_WG(), s.pivot_W_mm, s.jitter_mm, s.max_angle_rad);
        bullet.SetMovingPose(X_WM);
        const CullResult& r = fcl.Update(X_WM);
        const std::vector<BrickPair> bullet_pairs = bullet.NearBrickPairs(margin_mm);
        EXPECT_EQ(bullet_pairs, r.pairs) << "trial " << trial;
        EXPECT_EQ(bullet.AnyNearBrickPair(margin_mm), !bullet_pairs.empty()) << "trial " << trial;
        EXPECT_EQ(!bullet_pairs.empty(), r.near);
        if (r.near) {
          EXPECT_TRUE(bullet.BodiesNear(margin_mm));
        }
        near += r.near;
      }
      if (s.name == "far") {
        EXPECT_EQ(near, 0);
      }
      if (s.name == "deep" || s.name == "thin_shells") {
        EXPECT_EQ(near, 60);
      }
    }
  }
}

TEST(BulletSceneTest, EmptyBodyAndMixedVoxelSizesAreErrors) {
  const VoxelBody box = Box("box", {4, 4, 4}, 1.0);
  const Expected<BulletScene> a = BulletScene::Create(VoxelBody(), box);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().ToString().find("fixed body"), std::string::npos) << a.error().ToString();
  EXPECT_NE(a.error().ToString().find("no occupied voxel"), std::string::npos);
  const Expected<BulletScene> b = BulletScene::Create(box, VoxelBody());
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().ToString().find("moving body"), std::string::npos);
  const Expected<BulletScene> c = BulletScene::Create(box, Box("fine", {4, 4, 4}, 0.5));
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().ToString().find("voxel_mm"), std::string::npos);
}

// Brick boxes at the grid boundary and a single voxel: the compound's AABB is the occupied index
// box (VoxelGrid::OccupiedBounds, computed independently by a scan) ± ½ voxel.
TEST(BulletSceneTest, BoundaryBricksAndSingleVoxel) {
  VoxelGrid g({13, 9, 17}, 0.5);
  g.Set({12, 8, 16}, true);
  g.Set({3, 0, 9}, true);
  g.Set({0, 4, 0}, true);
  const VoxelBody edge("edge", g);
  const VoxelBody dot = Box("dot", {1, 1, 1}, 0.5, {20, 0, 0});
  BulletScene scene = MakeScene(edge, dot);
  Eigen::Vector3i lo, hi;
  g.OccupiedBounds(&lo, &hi);
  ExpectAabbNear(scene.WorldAabb(SceneBody::kFixed), (lo.cast<double>().array() - 0.5) * 0.5,
                 (hi.cast<double>().array() + 0.5) * 0.5, 1e-12);
  EXPECT_EQ(scene.brick_count(SceneBody::kFixed), 3);  // three voxels in three different bricks
  EXPECT_EQ(scene.brick_count(SceneBody::kMoving), 1);
  ExpectAabbNear(scene.WorldAabb(SceneBody::kMoving), {19.75, -0.25, -0.25}, {20.25, 0.25, 0.25},
                 1e-12);
}

}  // namespace
}  // namespace jointsynth
