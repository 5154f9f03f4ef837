#include "sim/run/stability.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace jointsynth {
namespace {

SceneSpec YawStepped(Criterion criterion) {
  SceneSpec s;
  s.bodies.resize(2);
  s.bodies[0].voxel_mm = s.bodies[1].voxel_mm = 0.5;
  s.motion.step = Dof::kYaw;
  s.motion.from = -0.1;
  s.motion.to = 0.1;
  s.motion.by = 0.05;
  s.motion.criterion = criterion;
  return s;
}

// The variants are the header's list, one change each, named after it.
TEST(Stability, VariantsOfACongruenceScene) {
  const SceneSpec base = YawStepped(Criterion::kCongruence);
  const std::vector<StabilityVariant> v = StabilityVariants(base);
  // h ± 0.5, load × 2 and ÷ 2, and ± per free DOF (x, z, roll, pitch: yaw is stepped, y is solved).
  ASSERT_EQ(v.size(), 4u + 2u * 4u);
  EXPECT_EQ(v[0].name, "thickness_offset_mm+0.5");  // the default layer fills the scanned gap
  EXPECT_DOUBLE_EQ(v[0].spec.congruence.thickness_offset_mm, base.congruence.thickness_offset_mm + 0.5);
  EXPECT_EQ(v[1].name, "thickness_offset_mm-0.5");
  EXPECT_EQ(v[2].name, "load_mm3*2");
  EXPECT_DOUBLE_EQ(v[2].spec.load.load_mm3, 2 * base.load.load_mm3);
  EXPECT_EQ(v[3].name, "load_mm3/2");
  EXPECT_EQ(v[4].name, "initial.horizontal+0.3mm");
  EXPECT_DOUBLE_EQ(v[4].spec.motion.initial[0], 0.3);
  EXPECT_EQ(v[7].name, "initial.depth-0.3mm");
  EXPECT_EQ(v[8].name, "initial.roll+1deg");
  EXPECT_NEAR(v[8].spec.motion.initial[3], M_PI / 180, 1e-15);
  std::set<std::string> names;
  for (const StabilityVariant& x : v) names.insert(x.name);
  EXPECT_EQ(names.size(), v.size());
}

TEST(Stability, VariantsOfAHamiltonSceneChangeV0AndATooThinLayerIsSkipped) {
  const std::vector<StabilityVariant> v = StabilityVariants(YawStepped(Criterion::kHamilton));
  EXPECT_EQ(v[0].name, "v0_mm3*2");
  EXPECT_EQ(v[1].name, "v0_mm3/2");
  SceneSpec thin = YawStepped(Criterion::kCongruence);
  thin.congruence.layer = CongruenceSpec::Layer::kUniform;
  thin.congruence.cartilage_mm = 0.5;  // 0.5 − 0.5 < 0.1 mm: no thinner variant
  const std::vector<StabilityVariant> w = StabilityVariants(thin);
  EXPECT_EQ(w[0].name, "cartilage_mm+0.5");
  EXPECT_EQ(w[1].name, "load_mm3*2");
}

StepRecord Step(double yaw, double roll_deg, bool feasible = true) {
  StepRecord s;
  s.step_value = yaw;
  s.measures.feasible = feasible;
  s.measures.pose[3] = roll_deg * M_PI / 180;
  s.measures.pose[5] = yaw;
  s.measures.pose[0] = 5.0;  // translations do not enter the band
  return s;
}

TEST(Stability, TheBandIsTheLargestRotationalDifferenceAndAnUnpredictedStepCounts180) {
  const std::vector<StepRecord> base = {Step(0, 1.0), Step(0.1, 2.0), Step(0.2, 3.0)};
  std::vector<StepRecord> other = {Step(0, 1.2), Step(0.1, 1.25), Step(0.2, 3.0)};
  other[2].measures.pose[0] = -40;  // a translation far off: not in the band
  EXPECT_NEAR(PathBand_deg(base, other), 0.75, 1e-12);
  other[1].measures.feasible = false;
  EXPECT_EQ(PathBand_deg(base, other), kUnpredictedBandDeg);
  std::vector<StepRecord> both_infeasible = base;
  both_infeasible[1].measures.feasible = false;
  other = base;
  other[1].measures.feasible = false;
  EXPECT_EQ(PathBand_deg(both_infeasible, other), 0.0);
}

TEST(Stability, UnstableVariantsTextNamesTheVariantsAboveTheThresholdLargestFirst) {
  const auto variants = [](std::vector<std::pair<std::string, double>> name_band) {
    std::vector<StabilityVariantResult> out;
    for (auto& [name, band] : name_band) {
      StabilityVariantResult v;
      v.name = name;
      v.band_deg = band;
      out.push_back(std::move(v));
    }
    return out;
  };
  // Exactly 1 deg is stable (the band must exceed kStableBandDeg); equal bands keep their order.
  EXPECT_EQ(UnstableVariantsText(variants({{"load_mm3*2", 1.3849},
                                           {"thickness_offset_mm+0.5", 9.331},
                                           {"initial.roll+1deg", 0.04},
                                           {"load_mm3/2", 9.18},
                                           {"initial.x+0.3mm", 1.0},
                                           {"thickness_offset_mm-0.5", 9.18}})),
            "thickness_offset_mm+0.5 9.33 deg, load_mm3/2 9.18 deg, thickness_offset_mm-0.5 9.18 deg, "
            "load_mm3*2 1.38 deg");
  EXPECT_EQ(UnstableVariantsText(variants({{"initial.roll+1deg", 0.04}, {"load_mm3/2", 1.0}})), "");
  EXPECT_EQ(UnstableVariantsText(std::vector<StabilityVariantResult>{}), "");
}

}  // namespace
}  // namespace jointsynth
