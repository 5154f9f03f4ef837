#include "bridge/collision/broad_phase.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/bridge/collision/bridge_fixtures.h"
#include "voxel/contact/overlap_volume.h"

namespace jointsynth {
namespace {

using bridge_test::Box;
using bridge_test::CullScene;
using bridge_test::kPi;
using bridge_test::Scenes;
using bridge_test::RandomPose;
using bridge_test::ShellGrid;
using bridge_test::Sphere;

CullOptions AlwaysCull(double reach_vox = 1.0) {
  CullOptions o;
  o.reach_vox = reach_vox;
  o.min_bricks_to_cull = 0;  // force FCL even on small bodies
  o.collect_pairs = true;
  return o;
}

Eigen::Isometry3d FixedFromMoving(const VoxelBody& fixed, const Eigen::Isometry3d& X_WM) {
  return fixed.grid().X_WG().inverse(Eigen::Isometry) * X_WM;
}

// Independent check of the culling claim: no voxel centre of a culled brick of `body` (placed in
// `other`'s grid frame by X_OB) lies within reach_vox (+1e-9) of an occupied centre of `other`.
// Brute force over the lattice points in the ±reach box around each centre.
int64_t ViolationsInCulledBricks(const VoxelBody& body, const std::vector<uint8_t>& mask,
                                 const VoxelBody& other, const Eigen::Isometry3d& X_OB,
                                 double reach_vox) {
  const double h = body.voxel_mm();
  int64_t bad = 0;
  const auto& bricks = body.bricks().bricks();
  for (size_t b = 0; b < bricks.size(); ++b) {
    if (mask[b]) continue;
    for (int32_t q = 0; q < bricks[b].count; ++q) {
      const Eigen::Vector3i& v = body.bricks().voxels()[bricks[b].first + q];
      const Eigen::Vector3d c = X_OB * (v.cast<double>() * h) / h;  // other's voxel units
      const Eigen::Vector3i lo = (c.array() - reach_vox).floor().cast<int>();
      const Eigen::Vector3i hi = (c.array() + reach_vox).ceil().cast<int>();
      for (int k = lo.z(); k <= hi.z(); ++k)
        for (int j = lo.y(); j <= hi.y(); ++j)
          for (int i = lo.x(); i <= hi.x(); ++i)
            if (other.grid().occupied(i, j, k) &&
                (Eigen::Vector3d(i, j, k) - c).norm() <= reach_vox * (1 + 1e-9))
              ++bad;
    }
  }
  return bad;
}

// Culling changes nothing. Bitwise equality holds because ComputeOverlapVolume sums per moving brick
// and then over bricks in BrickIndex order: a brick that the broad phase drops has no voxel centre
// within one voxel of an occupied fixed centre (see the argument in bridge/collision/broad_phase.h, and the
// brute-force check below), so each of its voxels adds min(1, 0) = +0.0 and its brick sum is +0.0;
// adding +0.0 to a non-negative running total leaves its bits unchanged. Skipping it is the same.
TEST(BroadPhaseTest, CulledOverlapVolumeIsBitwiseEqualOnRandomPoses) {
  std::mt19937_64 rng(20240611);
  for (const CullScene& scene : Scenes()) {
    SCOPED_TRACE(scene.name);
    BroadPhase broad(scene.fixed, scene.moving, AlwaysCull());
    const Eigen::Isometry3d X_WM0 = scene.moving.grid().X_WG();
    int partial = 0, far = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Isometry3d X_WM =
          RandomPose(rng, X_WM0, scene.pivot_W_mm, scene.jitter_mm, scene.max_angle_rad);
      const CullResult& r = broad.Update(X_WM);
      ASSERT_FALSE(r.bypassed);
      ASSERT_EQ(r.moving_brick_mask.size(), scene.moving.bricks().bricks().size());
      const Eigen::Isometry3d X_FM = FixedFromMoving(scene.fixed, X_WM);
      const OverlapResult all = ComputeOverlapVolume(scene.fixed, scene.moving, X_FM);
      const OverlapResult culled =
          ComputeOverlapVolume(scene.fixed, scene.moving, X_FM, r.moving_brick_mask);
      ASSERT_EQ(std::bit_cast<uint64_t>(all.volume_mm3), std::bit_cast<uint64_t>(culled.volume_mm3))
          << "trial " << trial << ": " << all.volume_mm3 << " vs " << culled.volume_mm3;
      if (trial % 10 == 0) {
        // The anti-aliased measure samples n³ points inside each moving voxel's cube (docs/method.md#robust-method);
        // the brick boxes cover whole voxel cubes, so culling is exact for it too.
        OverlapOptions sub;
        sub.subsamples = 3;
        const double v = ComputeOverlapVolume(scene.fixed, scene.moving, X_FM, {}, sub).volume_mm3;
        const double vc =
            ComputeOverlapVolume(scene.fixed, scene.moving, X_FM, r.moving_brick_mask, sub).volume_mm3;
        ASSERT_EQ(std::bit_cast<uint64_t>(v), std::bit_cast<uint64_t>(vc))
            << "subsampled, trial " << trial;
      }
      if (!r.near) {
        EXPECT_EQ(all.volume_mm3, 0.0);
        ++far;
      }
      int kept = 0;
      for (uint8_t m : r.moving_brick_mask) kept += m;
      if (kept > 0 && kept < static_cast<int>(r.moving_brick_mask.size()) && all.volume_mm3 > 0)
        ++partial;
    }
    // The test can fail only if culling does something: make sure it did.
    if (scene.expect_partial_culling) {
      EXPECT_GT(partial, 100);
    }
    if (scene.name == "far") {
      EXPECT_EQ(far, 200);
    }
  }
}

// The argument itself, checked by brute force: no centre of a culled brick (moving or fixed) is
// within the reach of the other body's occupied centres, for the kernel's reach 1 and a field of
// 1.5 voxels (the contact area's max(1, field_vox)).
TEST(BroadPhaseTest, CulledBricksReachNothingBruteForce) {
  std::mt19937_64 rng(7);
  for (double reach : {1.0, 1.5}) {
    for (const CullScene& scene : Scenes()) {
      SCOPED_TRACE(scene.name + " reach " + std::to_string(reach));
      BroadPhase broad(scene.fixed, scene.moving, AlwaysCull(reach));
      for (int trial = 0; trial < 12; ++trial) {
        const Eigen::Isometry3d X_WM = RandomPose(rng, scene.moving.grid().X_WG(), scene.pivot_W_mm,
                                                  scene.jitter_mm, scene.max_angle_rad);
        const CullResult& r = broad.Update(X_WM);
        const Eigen::Isometry3d X_FM = FixedFromMoving(scene.fixed, X_WM);
        EXPECT_EQ(ViolationsInCulledBricks(scene.moving, r.moving_brick_mask, scene.fixed, X_FM, reach),
                  0);
        EXPECT_EQ(ViolationsInCulledBricks(scene.fixed, r.fixed_brick_mask, scene.moving,
                                           X_FM.inverse(Eigen::Isometry), reach),
                  0);
      }
    }
  }
}

// Reuse (CullOptions::reuse_within_mm): along a walk of small steps, each returned mask keeps every
// brick the exact cull keeps at that pose, the brute-force check finds no culled voxel within reach,
// and the overlap is bitwise the unculled one; and the walk does reuse (fewer FCL passes than steps).
TEST(BroadPhaseTest, ReusedCullKeepsEveryExactBrickAlongAWalk) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const CullScene& scene : Scenes()) {
    if (!scene.expect_partial_culling) continue;
    SCOPED_TRACE(scene.name);
    const double h = scene.fixed.voxel_mm();
    CullOptions exact_options = AlwaysCull();
    exact_options.collect_pairs = false;
    CullOptions reuse_options = exact_options;
    reuse_options.reuse_within_mm = 2 * h;
    BroadPhase exact(scene.fixed, scene.moving, exact_options), reused(scene.fixed, scene.moving, reuse_options);
    Eigen::Isometry3d X_WM = scene.moving.grid().X_WG();
    int same_as_before = 0;
    std::vector<uint8_t> previous;
    for (int step = 0; step < 60; ++step) {
      // A step of up to 0.3 voxel and 0.01 rad about the pivot.
      Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
      move.linear() = Eigen::AngleAxisd(0.01 * u(rng), Eigen::Vector3d(u(rng), 1, u(rng)).normalized()).toRotationMatrix();
      move.translation() = scene.pivot_W_mm - move.linear() * scene.pivot_W_mm + 0.3 * h * Eigen::Vector3d(u(rng), u(rng), u(rng));
      X_WM = move * X_WM;
      const std::vector<uint8_t> exact_mask = exact.Update(X_WM).moving_brick_mask;
      const CullResult& r = reused.Update(X_WM);
      ASSERT_EQ(r.moving_brick_mask.size(), exact_mask.size());
      for (size_t b = 0; b < exact_mask.size(); ++b) ASSERT_GE(r.moving_brick_mask[b], exact_mask[b]) << step;
      const Eigen::Isometry3d X_FM = FixedFromMoving(scene.fixed, X_WM);
      EXPECT_EQ(ViolationsInCulledBricks(scene.moving, r.moving_brick_mask, scene.fixed, X_FM, 1.0), 0) << step;
      EXPECT_EQ(ViolationsInCulledBricks(scene.fixed, r.fixed_brick_mask, scene.moving,
                                         X_FM.inverse(Eigen::Isometry), 1.0),
                0)
          << step;
      const double all = ComputeOverlapVolume(scene.fixed, scene.moving, X_FM).volume_mm3;
      const double culled = ComputeOverlapVolume(scene.fixed, scene.moving, X_FM, r.moving_brick_mask).volume_mm3;
      ASSERT_EQ(std::bit_cast<uint64_t>(all), std::bit_cast<uint64_t>(culled)) << step;
      if (r.moving_brick_mask == previous) ++same_as_before;
      previous = r.moving_brick_mask;
    }
    EXPECT_GT(same_as_before, 20);
  }
}

// Reuse along a direction (CullOptions::reuse_along_F, as a V0 search presses): a walk of presses of
// up to ±1.5 voxels along an oblique direction d, each with a lateral jitter of up to 0.2 voxel and
// 0.005 rad. With reuse_within_mm = h and reuse_along_mm = 6h every returned mask keeps every brick
// the exact cull keeps, the brute-force check finds no culled voxel within reach, the overlap is
// bitwise the unculled one, and the walk reuses more often than with the isotropic margin alone.
TEST(BroadPhaseTest, CullReusedAlongThePressDirectionKeepsEveryExactBrick) {
  std::mt19937_64 rng(47);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const CullScene& scene : Scenes()) {
    if (!scene.expect_partial_culling) continue;
    SCOPED_TRACE(scene.name);
    const double h = scene.fixed.voxel_mm();
    const Eigen::Vector3d d_W = Eigen::Vector3d(0.3, -1.0, 0.2).normalized();
    CullOptions exact_options = AlwaysCull();
    exact_options.collect_pairs = false;
    CullOptions isotropic_options = exact_options;
    isotropic_options.reuse_within_mm = h;
    CullOptions along_options = isotropic_options;
    along_options.reuse_along_F = scene.fixed.grid().X_WG().linear().transpose() * d_W;
    along_options.reuse_along_mm = 6 * h;
    BroadPhase exact(scene.fixed, scene.moving, exact_options);
    BroadPhase isotropic(scene.fixed, scene.moving, isotropic_options);
    BroadPhase along(scene.fixed, scene.moving, along_options);
    Eigen::Isometry3d X_WM = scene.moving.grid().X_WG();
    int reused_along = 0, reused_isotropic = 0;
    std::vector<uint8_t> previous_along, previous_isotropic;
    for (int step = 0; step < 60; ++step) {
      Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
      move.linear() = Eigen::AngleAxisd(0.005 * u(rng), Eigen::Vector3d(u(rng), 1, u(rng)).normalized()).toRotationMatrix();
      move.translation() = scene.pivot_W_mm - move.linear() * scene.pivot_W_mm + 1.5 * h * u(rng) * d_W +
                           0.2 * h * Eigen::Vector3d(u(rng), u(rng), u(rng));
      X_WM = move * X_WM;
      const std::vector<uint8_t> exact_mask = exact.Update(X_WM).moving_brick_mask;
      const CullResult& r = along.Update(X_WM);
      ASSERT_EQ(r.moving_brick_mask.size(), exact_mask.size());
      for (size_t b = 0; b < exact_mask.size(); ++b) ASSERT_GE(r.moving_brick_mask[b], exact_mask[b]) << step;
      const Eigen::Isometry3d X_FM = FixedFromMoving(scene.fixed, X_WM);
      EXPECT_EQ(ViolationsInCulledBricks(scene.moving, r.moving_brick_mask, scene.fixed, X_FM, 1.0), 0) << step;
      const double all = ComputeOverlapVolume(scene.fixed, scene.moving, X_FM).volume_mm3;
      const double culled = ComputeOverlapVolume(scene.fixed, scene.moving, X_FM, r.moving_brick_mask).volume_mm3;
      ASSERT_EQ(std::bit_cast<uint64_t>(all), std::bit_cast<uint64_t>(culled)) << step;
      if (r.moving_brick_mask == previous_along) ++reused_along;
      previous_along = r.moving_brick_mask;
      const std::vector<uint8_t>& iso_mask = isotropic.Update(X_WM).moving_brick_mask;
      if (iso_mask == previous_isotropic) ++reused_isotropic;
      previous_isotropic = iso_mask;
    }
    EXPECT_GT(reused_along, reused_isotropic);
  }
}

// The direction must be a unit vector when the reach along it is used.
TEST(BroadPhaseTest, CullReuseAlongANonUnitDirectionIsAnError) {
  const std::vector<CullScene> scenes = Scenes();
  const CullScene& scene = scenes.front();
  CullOptions options = AlwaysCull();
  options.reuse_within_mm = 1;
  options.reuse_along_mm = 2;
  options.reuse_along_F = Eigen::Vector3d(0, 2, 0);
  const Expected<BroadPhase> made = BroadPhase::Create(scene.fixed, scene.moving, options);
  ASSERT_FALSE(made.ok());
  EXPECT_NE(made.error().ToString().find("reuse_along_F must be a unit vector"), std::string::npos)
      << made.error().ToString();
}

// The masks and pair list agree with an O(n·m) scan over all brick pairs with the same boxes
// (independent of FCL's trees), and the incremental refit gives what a fresh BroadPhase gives.
TEST(BroadPhaseTest, PairsMatchAllPairsScanAndFreshBuild) {
  std::mt19937_64 rng(99);
  for (const CullScene& scene : Scenes()) {
    SCOPED_TRACE(scene.name);
    const double h = scene.fixed.voxel_mm();
    BroadPhase broad(scene.fixed, scene.moving, AlwaysCull());
    const auto& fb = scene.fixed.bricks().bricks();
    const auto& mb = scene.moving.bricks().bricks();
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Isometry3d X_WM = RandomPose(rng, scene.moving.grid().X_WG(), scene.pivot_W_mm,
                                                scene.jitter_mm, scene.max_angle_rad);
      const CullResult& r = broad.Update(X_WM);
      const Eigen::Isometry3d X_FM = FixedFromMoving(scene.fixed, X_WM);
      // Brute force: the 8 corners of each moving brick's voxel-extent box, mapped into F, bound
      // its F-frame AABB; grow by h and test against the fixed brick's box.
      std::vector<BrickPair> expected;
      for (size_t m = 0; m < mb.size(); ++m) {
        Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
        for (int corner = 0; corner < 8; ++corner) {
          Eigen::Vector3d p;
          for (int a = 0; a < 3; ++a)
            p[a] = ((corner >> a) & 1 ? mb[m].hi[a] + 0.5 : mb[m].lo[a] - 0.5) * h;
          const Eigen::Vector3d q = X_FM * p;
          lo = lo.cwiseMin(q);
          hi = hi.cwiseMax(q);
        }
        lo.array() -= h;
        hi.array() += h;
        for (size_t f = 0; f < fb.size(); ++f) {
          const Eigen::Vector3d flo = (fb[f].lo.cast<double>().array() - 0.5) * h;
          const Eigen::Vector3d fhi = (fb[f].hi.cast<double>().array() + 0.5) * h;
          if ((lo.array() <= fhi.array()).all() && (flo.array() <= hi.array()).all())
            expected.push_back({static_cast<int32_t>(f), static_cast<int32_t>(m)});
        }
      }
      std::sort(expected.begin(), expected.end());
      EXPECT_EQ(r.pairs, expected) << "trial " << trial;
      EXPECT_EQ(r.candidate_pairs, static_cast<int64_t>(expected.size()));
      EXPECT_EQ(r.near, !expected.empty());
      std::vector<uint8_t> fixed_mask(fb.size(), 0), moving_mask(mb.size(), 0);
      int64_t kept_voxels = 0;
      for (const BrickPair& p : expected) fixed_mask[p.fixed_brick] = moving_mask[p.moving_brick] = 1;
      for (size_t m = 0; m < mb.size(); ++m) kept_voxels += moving_mask[m] ? mb[m].count : 0;
      EXPECT_EQ(r.moving_brick_mask, moving_mask);
      EXPECT_EQ(r.fixed_brick_mask, fixed_mask);
      EXPECT_EQ(r.moving_voxels_kept, kept_voxels);

      BroadPhase fresh(scene.fixed, scene.moving, AlwaysCull());
      EXPECT_EQ(fresh.Update(X_WM).pairs, r.pairs);
    }
  }
}

TEST(BroadPhaseTest, SelfBypassReturnsEmptyMaskForSmallBodies) {
  // Two 2³ cubes (thesis Table 2): one brick each, far below the default threshold.
  const VoxelBody a = Box("a", {2, 2, 2}, 1.0), b = Box("b", {2, 2, 2}, 1.0, {0, 1.5, 0});
  BroadPhase broad(a, b);
  EXPECT_TRUE(broad.bypasses());
  const CullResult& r = broad.Update(b.grid().X_WG());
  EXPECT_TRUE(r.bypassed);
  EXPECT_TRUE(r.near);
  EXPECT_TRUE(r.moving_brick_mask.empty());
  EXPECT_TRUE(r.fixed_brick_mask.empty());
  EXPECT_EQ(r.moving_voxels_kept, 8);

  CullOptions off;
  off.enabled = false;
  const VoxelBody big_f = Box("f", {40, 8, 40}, 1.0), big_m = Box("m", {40, 8, 40}, 1.0, {0, 8, 0});
  BroadPhase disabled(big_f, big_m, off);
  EXPECT_TRUE(disabled.bypasses());
  EXPECT_TRUE(disabled.Update(big_m.grid().X_WG()).moving_brick_mask.empty());
  BroadPhase enabled(big_f, big_m);
  EXPECT_FALSE(enabled.bypasses());
  EXPECT_FALSE(enabled.Update(big_m.grid().X_WG()).bypassed);
}

TEST(BroadPhaseTest, NonFinitePoseIsNotCulled) {
  const VoxelBody f = Box("f", {40, 8, 40}, 1.0), m = Box("m", {40, 8, 40}, 1.0, {0, 8, 0});
  BroadPhase broad(f, m);
  Eigen::Isometry3d X = m.grid().X_WG();
  X.translation().y() = std::nan("");
  const CullResult& r = broad.Update(X);
  EXPECT_TRUE(r.bypassed);
  EXPECT_TRUE(r.moving_brick_mask.empty());
  EXPECT_TRUE(r.near);
  EXPECT_FALSE(broad.Update(m.grid().X_WG()).bypassed);  // and the next finite pose culls again
}

// Degenerate bodies: a single voxel (one brick holding one voxel, box = one voxel's extent).
TEST(BroadPhaseTest, SingleVoxelBody) {
  const double h = 0.5;
  const VoxelBody fixed = Box("f", {12, 12, 12}, h);
  const VoxelBody dot = Box("dot", {1, 1, 1}, h);
  ASSERT_EQ(dot.voxel_count(), 1);
  BroadPhase broad(fixed, dot, AlwaysCull());
  std::mt19937_64 rng(5);
  int near = 0, far = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Isometry3d X_WM = RandomPose(rng, dot.grid().X_WG(), {0, 0, 0}, 4.5, kPi);
    const CullResult& r = broad.Update(X_WM);
    const Eigen::Isometry3d X_FM = FixedFromMoving(fixed, X_WM);
    const double all = ComputeOverlapVolume(fixed, dot, X_FM).volume_mm3;
    const double culled = ComputeOverlapVolume(fixed, dot, X_FM, r.moving_brick_mask).volume_mm3;
    ASSERT_EQ(std::bit_cast<uint64_t>(all), std::bit_cast<uint64_t>(culled));
    // The voxel centre is 1 voxel beyond the box's outer centres at the latest when it is more than
    // 1 voxel (+ the AABB slack of one more) outside the box's extent: check the flag both ways.
    const Eigen::Vector3d c_vox = X_FM.translation() / h;  // the dot's centre in F voxel units
    const double outside = ((c_vox.array() - 5.5).abs() - 6.0).maxCoeff();  // vox beyond the extent
    if (outside > 2.0 + 1e-9) {
      EXPECT_FALSE(r.near);
    }
    if (outside < 0.5) {
      EXPECT_TRUE(r.near);
    }
    (r.near ? near : far)++;
  }
  EXPECT_GT(near, 30);
  EXPECT_GT(far, 30);
}

// Bricks at the grid boundary: dims not a multiple of 8, so the last bricks are partial; voxels on
// the outermost index planes. Culled and unculled agree, and nothing near the boundary is dropped.
TEST(BroadPhaseTest, BricksAtGridBoundary) {
  const double h = 1.0;
  VoxelGrid g({13, 9, 17}, h);
  for (int k = 0; k < 17; ++k)
    for (int i = 0; i < 13; ++i) g.Set({i, 8, k}, true);  // the top plane, j = 8 = dims − 1
  g.Set({12, 0, 16}, true);                                // the far corner voxel
  g.Set({0, 0, 0}, true);
  const VoxelBody fixed("edge", std::move(g));
  const VoxelBody moving = Box("m", {13, 4, 17}, h, {6, 10.5, 8});  // resting on the top plane
  BroadPhase broad(fixed, moving, AlwaysCull());
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Isometry3d X_WM = RandomPose(rng, moving.grid().X_WG(), {6, 8.5, 8}, 1.5, 0.3);
    const CullResult& r = broad.Update(X_WM);
    const Eigen::Isometry3d X_FM = FixedFromMoving(fixed, X_WM);
    const double all = ComputeOverlapVolume(fixed, moving, X_FM).volume_mm3;
    const double culled = ComputeOverlapVolume(fixed, moving, X_FM, r.moving_brick_mask).volume_mm3;
    ASSERT_EQ(std::bit_cast<uint64_t>(all), std::bit_cast<uint64_t>(culled)) << trial;
    EXPECT_EQ(ViolationsInCulledBricks(moving, r.moving_brick_mask, fixed, X_FM, 1.0), 0);
    EXPECT_EQ(ViolationsInCulledBricks(fixed, r.fixed_brick_mask, moving, X_FM.inverse(Eigen::Isometry),
                                       1.0),
              0);
  }
}

// An empty body never reaches the bridge: VoxelBody refuses one (BuildScene reports an empty shape
// as a user error first), and a default-constructed VoxelBody is refused with a clear Error.
TEST(BroadPhaseTest, EmptyBodyIsAnError) {
  const VoxelBody box = Box("box", {4, 4, 4}, 1.0);
  const VoxelBody empty;  // no voxels
  const Expected<BroadPhase> a = BroadPhase::Create(empty, box);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().ToString().find("fixed body"), std::string::npos) << a.error().ToString();
  EXPECT_NE(a.error().ToString().find("no occupied voxel"), std::string::npos);
  const Expected<BroadPhase> b = BroadPhase::Create(box, empty);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().ToString().find("moving body"), std::string::npos) << b.error().ToString();
  const VoxelBody other_h = Box("fine", {4, 4, 4}, 0.5);
  const Expected<BroadPhase> c = BroadPhase::Create(box, other_h);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().ToString().find("voxel sizes differ"), std::string::npos);
  EXPECT_TRUE(BroadPhase::Create(box, box).ok());
}

TEST(BroadPhaseDeathTest, EmptyBodyStopsVoxelBodyAndConstructor) {
  EXPECT_DEATH(VoxelBody("empty", VoxelGrid({4, 4, 4}, 1.0)), "voxels");
  const VoxelBody box = Box("box", {4, 4, 4}, 1.0);
  EXPECT_DEATH(BroadPhase(VoxelBody(), box), "CheckInputs");
}

}  // namespace
}  // namespace jointsynth
