// Culling changes nothing for the contact area (docs/method.md#contact-area) either, measured over either body.
//
// Why bitwise: ComputeContactArea builds the intersection set as an exact set (a voxel of the
// measured body M is in it when some transformed centre of the other body O is within field_vox),
// then sums triangle areas per marching-cubes case in a fixed order. The broad phase, run with
// reach_vox = max(1, field_vox), drops only bricks of O none of whose centres is within the reach of
// any occupied centre of M (bridge/collision/broad_phase.h; the brute-force test in broad_phase_test.cc), so
// they add nothing to the set, and the set, the counted cells and the area are the same bits.
// Over the fixed body the moving brick mask applies; over the moving body the fixed brick mask.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bridge/collision/broad_phase.h"
#include "tests/bridge/collision/bridge_fixtures.h"
#include "voxel/contact/contact_area.h"

namespace jointsynth {
namespace {

using bridge_test::CullScene;
using bridge_test::RandomPose;
using bridge_test::Scenes;

void CheckCulledContactIsBitwiseEqual(int trials_per_scene, uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (double field_vox : {1.0, 1.5}) {
    for (const CullScene& s : Scenes()) {
      SCOPED_TRACE(s.name + " field " + std::to_string(field_vox));
      ContactAreaOptions contact;
      contact.field_vox = field_vox;
      const ContactSurface over_fixed = ContactSurface::Build(s.fixed, contact);
      const ContactSurface over_moving = ContactSurface::Build(s.moving, contact);
      ContactAreaScratch scratch, scratch_m;  // one per measured body: each sizes its bit set
      CullOptions cull;
      cull.reach_vox = std::max(1.0, field_vox);
      cull.min_bricks_to_cull = 0;
      BroadPhase broad(s.fixed, s.moving, cull);
      int touching = 0, partial = 0;
      for (int trial = 0; trial < trials_per_scene; ++trial) {
        const Eigen::Isometry3d X_WM =
            RandomPose(rng, s.moving.grid().X_WG(), s.pivot_W_mm, s.jitter_mm, s.max_angle_rad);
        const CullResult& r = broad.Update(X_WM);
        const Eigen::Isometry3d X_FM = s.fixed.grid().X_WG().inverse(Eigen::Isometry) * X_WM;
        const Eigen::Isometry3d X_MF = X_FM.inverse(Eigen::Isometry);
        const std::vector<uint8_t>& mm = r.moving_brick_mask;
        const std::vector<uint8_t>& fm = r.fixed_brick_mask;

        // Over the fixed body, against the moving one (the default measure).
        const ContactAreaResult a = ComputeContactArea(s.fixed, over_fixed, s.moving, X_FM, scratch);
        const ContactAreaResult ac =
            ComputeContactArea(s.fixed, over_fixed, s.moving, X_FM, scratch, mm);
        ASSERT_EQ(std::bit_cast<uint64_t>(a.area_mm2), std::bit_cast<uint64_t>(ac.area_mm2)) << trial;
        EXPECT_EQ(a.intersection_voxels, ac.intersection_voxels);
        EXPECT_EQ(a.contact_voxels, ac.contact_voxels);
        EXPECT_EQ(ComputeIntersectionSet(s.fixed, over_fixed, s.moving, X_FM, scratch),
                  ComputeIntersectionSet(s.fixed, over_fixed, s.moving, X_FM, scratch, mm));
        EXPECT_EQ(ComputeContactCells(s.fixed, over_fixed, s.moving, X_FM, scratch),
                  ComputeContactCells(s.fixed, over_fixed, s.moving, X_FM, scratch, mm));

        // Over the moving body, against the fixed one: the fixed brick mask applies.
        const ContactAreaResult b = ComputeContactArea(s.moving, over_moving, s.fixed, X_MF, scratch_m);
        const ContactAreaResult bc =
            ComputeContactArea(s.moving, over_moving, s.fixed, X_MF, scratch_m, fm);
        ASSERT_EQ(std::bit_cast<uint64_t>(b.area_mm2), std::bit_cast<uint64_t>(bc.area_mm2)) << trial;
        EXPECT_EQ(ComputeIntersectionSet(s.moving, over_moving, s.fixed, X_MF, scratch_m),
                  ComputeIntersectionSet(s.moving, over_moving, s.fixed, X_MF, scratch_m, fm));

        if (!r.near) {
          EXPECT_EQ(a.intersection_voxels, 0);
          EXPECT_EQ(b.area_mm2, 0.0);
        }
        touching += a.area_mm2 > 0;
        int kept = 0;
        for (uint8_t m : mm) kept += m;
        partial += a.intersection_voxels > 0 && kept < static_cast<int>(mm.size());
      }
      // The comparison only means something if there was contact and something was culled.
      if (s.name != "far") {
        EXPECT_GT(touching, trials_per_scene / 6);
      }
      if (s.expect_partial_culling) {
        EXPECT_GT(partial, trials_per_scene / 6);
      }
    }
  }
}

// 12 poses × 5 scenes × 2 fields (fast); the Validate suite runs 100 poses each.
TEST(CullContactTest, CulledContactAreaAndSetsAreBitwiseEqual) { CheckCulledContactIsBitwiseEqual(12, 4242); }

TEST(ValidateCullContactTest, CulledContactAreaAndSetsAreBitwiseEqualManyPoses) {
  CheckCulledContactIsBitwiseEqual(100, 777);
}

}  // namespace
}  // namespace jointsynth
