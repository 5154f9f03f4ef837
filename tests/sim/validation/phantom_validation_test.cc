// Tests the robust method's contracts on the screw-joint phantoms (sim/validation/phantom_validation.h,
// docs/method.md#robust-method):
//  - the smoothness contract: along the true path (every pose congruent) the robust f varies by at
//    most 5% between neighbouring samples, and the scanned, lattice-aligned pose scores no higher than
//    its neighbours, on both phantom kinds; the thesis model's variation is printed beside it (and is
//    far larger: its aliasing is what the robust measures remove);
//  - tracking never returns a step worse than its prediction, and decides something else than the
//    prediction on some steps;
//  - the robust path does not depend on the thread count.
//  - the congruence criterion's ideal form keeps the true path congruent (U constant along it), and the
//    scan-gap layer of the real-joint defaults does not.
// The axis recovery itself (every phantom within 3°, by the robust method and by the ideal-form
// congruence criterion) is the `validate_phantoms` ctest.
#include "sim/validation/phantom_validation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "sim/run/run_files.h"
#include "sim/search/path_search.h"
#include "sim/scene/scene.h"
#include "sim/scene/scene_file.h"
#include "tests/support/warning_guard.h"

namespace jointsynth {
namespace {

std::filesystem::path WritePhantom(const ScrewPhantom& p, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("jointsynth_pv_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  EXPECT_TRUE(WriteScrewPhantom(p, dir, false).ok());
  return dir;
}

class TruePathContract : public ::testing::TestWithParam<ScrewKind> {};

TEST_P(TruePathContract, RobustFIsSmoothAndDoesNotRewardTheAlignedPose) {
  ScrewPhantomOptions o;
  o.kind = GetParam();
  Expected<ScrewPhantom> p = MakeScrewPhantom(o);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  const std::filesystem::path dir = WritePhantom(*p, ScrewKindName(o.kind));
  Expected<TruePathProfile> robust = MeasureTruePath(*p, dir / "scene.toml", Method::kRobust, 0.5, 2);
  Expected<TruePathProfile> thesis = MeasureTruePath(*p, dir / "scene.toml", Method::kThesis, 0.5, 2);
  ASSERT_TRUE(robust.ok() && thesis.ok());
  ASSERT_EQ(robust->roll_deg.size(), 41u);  // −10…10 by 0.5, roll 0 included
  for (const PoseMeasures& m : robust->measures) ASSERT_TRUE(m.feasible) << m.reason;
  std::printf("%s: f along the true path, step variation robust %.2f%% (thesis %.1f%%), spread robust %.1f%% "
              "(thesis %.1f%%), aligned/neighbours robust %.3f (thesis %.3f)\n",
              ScrewKindName(o.kind), 100 * robust->max_step_variation, 100 * thesis->max_step_variation,
              100 * robust->spread, 100 * thesis->spread, robust->aligned_ratio, thesis->aligned_ratio);
  EXPECT_LE(robust->max_step_variation, 0.05);
  EXPECT_LE(robust->aligned_ratio, 1.0);
  EXPECT_GT(thesis->max_step_variation, 0.05);  // the thesis's aliasing, which the contract excludes
  // The scene's own steps (2.5°) are a subset: the contract holds there a fortiori.
}

INSTANTIATE_TEST_SUITE_P(Kinds, TruePathContract, ::testing::Values(ScrewKind::kBarrel, ScrewKind::kTorus),
                         [](const auto& param_info) { return std::string(ScrewKindName(param_info.param)); });

std::vector<StepRecord> RunRobust(const std::filesystem::path& scene_file, int threads, bool cull = true) {
  Expected<Scene> scene = LoadScene(scene_file);
  EXPECT_TRUE(scene.ok());
  const ContactModel model(*scene);
  PathSearchOptions search;
  search.threads = threads;
  search.evaluator.cull = cull;
  return RunPathSearch(model, search);
}

// The congruence criterion's ideal form for a screw joint (LoadPhantomAsCongruence with the phantom's
// gap): U along the true path of the default barrel is as it is at the scanned pose, to within the
// surface's discretisation (the samples turn against the distance field's lattice); at the defaults
// written for real joints (the scan-gap layer) turning the barrel in its groove raises U by far more,
// which is why those defaults miss the barrel's axis (docs/validation.md#screw-joint-phantoms).
TEST(CongruencePhantom, TheTruePathIsCongruentWithAUniformLayerAndNotWithTheScanGapLayer) {
  ScrewPhantomOptions o;
  Expected<ScrewPhantom> p = MakeScrewPhantom(o);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  const std::filesystem::path dir = WritePhantom(*p, "congruence");
  const auto energy_spread = [&](std::optional<double> uniform_mm) {
    Expected<Scene> scene = LoadPhantomAsCongruence(dir / "scene.toml", 2, uniform_mm);
    EXPECT_TRUE(scene.ok()) << scene.error().ToString();
    const ContactModel model(*scene, 2);
    EvaluatorPool pool(model, 2);
    std::vector<PoseVector> poses;
    for (double roll_deg = -10; roll_deg <= 10; roll_deg += 5)
      poses.push_back(TruePoseForRoll(p->axis_direction_W, p->axis_point_W_mm, p->origin_W_mm, roll_deg * M_PI / 180));
    double lo = HUGE_VAL, hi = 0;
    for (const PoseMeasures& m : pool.Evaluate(poses)) {
      EXPECT_TRUE(m.feasible) << m.reason;
      if (!m.feasible) return HUGE_VAL;
      lo = std::min(lo, m.congruence->elastic_energy_mm4);
      hi = std::max(hi, m.congruence->elastic_energy_mm4);
    }
    return hi / lo;
  };
  const double uniform = energy_spread(p->gap_mm), scan_gap = energy_spread(std::nullopt);
  std::printf("U along the true path, max/min over roll -10..10 deg: uniform layer %.4f, scan-gap layer %.4f\n", uniform,
              scan_gap);
  EXPECT_LT(uniform, 1.10);  // measured 1.041
  EXPECT_GT(scan_gap, 2.0);  // measured 9.68
}

TEST(RobustTracking, NeverWorseThanThePredictionAndIndependentOfThreads) {
  JOINTSYNTH_ALLOW_WARNINGS(Warning::kTrustRegion);  // the polish's line searches probe past the region
  ScrewPhantomOptions o;
  o.voxel_mm = 1.0;  // coarse: a quick run; the property does not depend on h
  o.roll_by_deg = 5.0;
  Expected<ScrewPhantom> p = MakeScrewPhantom(o);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  const std::filesystem::path dir = WritePhantom(*p, "tracking");
  const std::vector<StepRecord> one = RunRobust(dir / "scene.toml", 1);
  const std::vector<StepRecord> two = RunRobust(dir / "scene.toml", 2);
  // Two threads (a lone line-search pose spreads its bricks over both) and no culling: bitwise the same.
  const std::vector<StepRecord> unculled = RunRobust(dir / "scene.toml", 2, /*cull=*/false);
  ASSERT_EQ(one.size(), 5u);
  int checked = 0, moved = 0;
  for (const StepRecord& s : one) {
    ASSERT_TRUE(s.measures.feasible) << s.measures.reason;
    if (s.predicted_f) {
      ++checked;
      EXPECT_GE(s.measures.f, *s.predicted_f) << "step " << s.step_value;
    }
    moved += s.decision != StepDecision::kPredicted;
    EXPECT_TRUE(s.decision == StepDecision::kPredicted || s.decision == StepDecision::kCapture ||
                s.decision == StepDecision::kPolished)
        << StepDecisionName(s.decision);
  }
  EXPECT_EQ(checked, 5);
  EXPECT_GT(moved, 0);
  ASSERT_EQ(two.size(), one.size());
  ASSERT_EQ(unculled.size(), one.size());
  for (size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].measures.pose, two[k].measures.pose) << "step " << k;
    EXPECT_EQ(one[k].measures.f, two[k].measures.f) << "step " << k;
    EXPECT_EQ(one[k].decision, two[k].decision);
    EXPECT_EQ(one[k].measures.pose, unculled[k].measures.pose) << "step " << k;
    EXPECT_EQ(one[k].measures.f, unculled[k].measures.f) << "step " << k;
  }
}

}  // namespace
}  // namespace jointsynth
