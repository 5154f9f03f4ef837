// Tests the congruence criterion end to end through sim/search/contact_evaluator.h (EvaluateCongruence:
// the load solve and U's total derivative) and sim/search/path_search.h (RunCongruenceStep, the
// outward sweep), on a phantom whose most congruent path is known:
//   an ellipsoid (15 × 7 × 9 mm: long axis x, shortest y) on a flat plate, loaded straight down (−y)
//   on a uniform layer, its long axis tilted by the stepped yaw (about the depth axis z), its turn about
//   the vertical held at 0 (on a plane it changes nothing). On a plane U does not depend on the
//   horizontal translations, so the lateral spring puts them at 0; the plate and the ellipsoid are
//   mirror-symmetric in z, so pitch (about x) = 0 is stationary, and it is the minimum: the ellipsoid's
//   flattest point is the pole of its shortest axis, and tilting sideways moves the contact off it
//   (a brute-force grid in the test checks it). Known path: horizontal = depth = pitch = 0 at every
//   yaw. The search starts off it (0.3 mm each way, 1.5° of pitch) and must come back at every step;
//  - the total derivative dU/dq, with the balance τ*(q) moving with the pose, against central finite
//    differences of U at load-solved poses;
//  - the same path, bit for bit, on 1 and 2 threads.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/scene/scene.h"
#include "sim/scene/scene_file.h"
#include "sim/search/contact_evaluator.h"
#include "sim/search/path_search.h"
#include "tests/support/plate_phantom.h"

namespace jointsynth {
namespace {

const std::string kPlateScene = testing::PlatePhantomToml(
    "-10.0", "10.0", "5.0", "initial = { horizontal = 0.3, depth = 0.3, pitch = 1.5 }\n",
    "direction = [0.0, -1.0, 0.0]\nlateral_stiffness = 0.1\n");

Scene PlateScene() {
  Expected<SceneSpec> spec = ParseSceneString(kPlateScene, "plate.toml");
  EXPECT_TRUE(spec.ok()) << spec.error().ToString();
  Expected<Scene> scene = BuildScene(*std::move(spec), 2);
  EXPECT_TRUE(scene.ok()) << scene.error().ToString();
  return *std::move(scene);
}

TEST(CongruenceSearch, EllipsoidOnAPlateComesBackToTheKnownPoseAtEveryStep) {
  const Scene scene = PlateScene();
  const ContactModel model(scene);
  PathSearchOptions options;
  options.threads = 2;
  const std::vector<StepRecord> steps = RunPathSearch(model, options);
  ASSERT_EQ(steps.size(), 5u);
  for (const StepRecord& s : steps) {
    SCOPED_TRACE("yaw " + std::to_string(s.step_value * 180 / M_PI));
    ASSERT_TRUE(s.measures.feasible) << s.measures.reason;
    ASSERT_TRUE(s.measures.congruence.has_value());
    const PoseVector& q = s.measures.pose;
    EXPECT_NEAR(q[5], s.step_value, 1e-12);  // yaw: stepped
    EXPECT_NEAR(q[0], 0.0, 0.02);            // horizontal, mm
    EXPECT_NEAR(q[2], 0.0, 0.02);            // depth, mm
    EXPECT_EQ(q[3], 0.0);                    // roll: held
    EXPECT_NEAR(q[4] * 180 / M_PI, 0.0, 0.1);
    EXPECT_LE(std::abs(s.measures.congruence->load_residual_mm3), 1e-6 * 20.0);
    EXPECT_GT(s.measures.congruence->approach_mm, 0.0);
  }

  // Brute force: no pose of a grid around the known one at yaw 0 (±0.2 mm horizontal and depth, ±1°
  // pitch, 27 points, each load-solved) has a lower U than the search's.
  ContactEvaluator evaluator(model);
  const double found_mm4 = steps[2].measures.congruence->energy_mm4;
  for (double dx : {-0.2, 0.0, 0.2})
    for (double dz : {-0.2, 0.0, 0.2})
      for (double dp : {-1.0, 0.0, 1.0}) {
        PoseVector q = PoseVector::Zero();
        q << dx, 0.0, dz, 0.0, dp * M_PI / 180, 0.0;
        const PoseMeasures m = evaluator.Evaluate(q);
        ASSERT_TRUE(m.feasible) << m.reason;
        EXPECT_GE(m.congruence->energy_mm4, found_mm4 * (1 - 1e-6)) << dx << " " << dz << " " << dp;
      }

  // Bit for bit on one thread.
  options.threads = 1;
  const std::vector<StepRecord> again = RunPathSearch(model, options);
  ASSERT_EQ(again.size(), steps.size());
  for (size_t k = 0; k < steps.size(); ++k) {
    EXPECT_EQ(again[k].measures.pose, steps[k].measures.pose) << k;
    EXPECT_EQ(again[k].measures.congruence->energy_mm4, steps[k].measures.congruence->energy_mm4) << k;
  }

  // A limit of one new step: the first sweep (yaw 0, −5, −10: the path's prefix up to the scanned
  // yaw 0) is one unit and runs whole (it used to stop before it, with no step); resumed with the
  // same limit, one step more; to the end, the same path.
  options.max_new_steps = 1;
  const std::vector<StepRecord> prefix = RunPathSearch(model, options);
  ASSERT_EQ(prefix.size(), 3u);
  const std::vector<StepRecord> four = RunPathSearch(model, options, prefix);
  ASSERT_EQ(four.size(), 4u);
  options.max_new_steps = -1;
  const std::vector<StepRecord> resumed = RunPathSearch(model, options, four);
  ASSERT_EQ(resumed.size(), steps.size());
  for (size_t k = 0; k < steps.size(); ++k) EXPECT_EQ(resumed[k].measures.pose, steps[k].measures.pose) << k;
}

// stop_requested in the outward sweep: asked before the sweep back from the scan (yaw 0, -5, -10,
// computed whole) and before each step after it; stopping once the sweep is done leaves its three
// steps, which resume to the whole path bit for bit; a stop asked for at once leaves none.
TEST(CongruenceSearch, StopRequestedEndsTheOutwardSweepAtAStepAndResumes) {
  const Scene scene = PlateScene();
  const ContactModel model(scene);
  PathSearchOptions options;
  options.threads = 2;
  const std::vector<StepRecord> whole = RunPathSearch(model, options);
  ASSERT_EQ(whole.size(), 5u);
  size_t steps_seen = 0;
  int asked = 0;
  options.on_step = [&](const std::vector<StepRecord>& done, size_t) { steps_seen = done.size(); };
  options.stop_requested = [&] {
    ++asked;
    return steps_seen >= 3;
  };
  std::vector<StepRecord> part = RunPathSearch(model, options);
  ASSERT_EQ(part.size(), 3u);
  EXPECT_EQ(asked, 4);  // before each of the sweep's 3 steps, then before yaw 5 (which stopped it)
  options.stop_requested = nullptr;
  const std::vector<StepRecord> resumed = RunPathSearch(model, options, std::move(part));
  ASSERT_EQ(resumed.size(), whole.size());
  for (size_t k = 0; k < whole.size(); ++k) {
    EXPECT_EQ(resumed[k].step_value, whole[k].step_value) << k;
    EXPECT_EQ(resumed[k].measures.pose, whole[k].measures.pose) << k;
    EXPECT_EQ(resumed[k].measures.congruence->energy_mm4, whole[k].measures.congruence->energy_mm4) << k;
  }
  options.stop_requested = [] { return true; };
  EXPECT_TRUE(RunPathSearch(model, options).empty());
  // A stop within the first sweep (after its second step, yaw -5) drops the sweep: no step, and a
  // resume from there is the whole path again.
  size_t swept = 0;
  options.on_sweep_step = [&](const std::vector<StepRecord>& sweep, size_t) { swept = sweep.size(); };
  options.stop_requested = [&] { return swept == 2; };
  EXPECT_TRUE(RunPathSearch(model, options).empty());
  EXPECT_EQ(swept, 2u);
  options.stop_requested = nullptr;
  const std::vector<StepRecord> again = RunPathSearch(model, options, {});
  ASSERT_EQ(again.size(), whole.size());
  for (size_t k = 0; k < whole.size(); ++k) EXPECT_EQ(again[k].measures.pose, whole[k].measures.pose) << k;
}

// The first sweep's progress (on_sweep_step): yaw -10..10 by 5 from the scan at 0 sweeps 0, -5, -10,
// one call per step with the sweep so far (nearest the scan first) and its length 3, all before the
// path's first on_step, which then holds those three steps; the callback changes no step.
TEST(CongruenceSearch, FirstSweepReportsEachOfItsStepsBeforeThePath) {
  const Scene scene = PlateScene();
  const ContactModel model(scene);
  PathSearchOptions options;
  const std::vector<StepRecord> plain = RunPathSearch(model, options);
  std::vector<std::vector<double>> sweeps;  // the sweep's stepped values (deg) at each call
  std::vector<size_t> totals, path_sizes;
  size_t path_calls_before_last_sweep_call = 0;
  options.on_sweep_step = [&](const std::vector<StepRecord>& sweep, size_t total) {
    std::vector<double> values;
    for (const StepRecord& s : sweep) values.push_back(std::round(s.step_value * 180 / M_PI));
    sweeps.push_back(values);
    totals.push_back(total);
    path_calls_before_last_sweep_call = path_sizes.size();
  };
  options.on_step = [&](const std::vector<StepRecord>& done, size_t) { path_sizes.push_back(done.size()); };
  const std::vector<StepRecord> reported = RunPathSearch(model, options);
  EXPECT_EQ(sweeps, (std::vector<std::vector<double>>{{0}, {0, -5}, {0, -5, -10}}));
  EXPECT_EQ(totals, (std::vector<size_t>{3, 3, 3}));
  EXPECT_EQ(path_calls_before_last_sweep_call, 0u);
  EXPECT_EQ(path_sizes, (std::vector<size_t>{3, 4, 5}));
  ASSERT_EQ(reported.size(), plain.size());
  for (size_t k = 0; k < plain.size(); ++k) EXPECT_EQ(reported[k].measures.pose, plain[k].measures.pose) << k;
}

// dU/dq at a pose off the symmetric one (every term nonzero), against central differences of U,
// each side load-solved again: the balance τ* moves with q, which the total derivative accounts for.
TEST(CongruenceSearch, TotalGradientMatchesFiniteDifferencesOfTheLoadSolvedEnergy) {
  const Scene scene = PlateScene();
  const ContactModel model(scene);
  ContactEvaluator evaluator(model);
  PoseVector q = PoseVector::Zero();
  q << 0.5, 0.0, 0.25, 1.0 * M_PI / 180, -0.8 * M_PI / 180, 1.2 * M_PI / 180;
  const PoseMeasures m = evaluator.Evaluate(q);
  ASSERT_TRUE(m.feasible) << m.reason;
  const PoseVector g = m.congruence->gradient;
  const double steps[kNumDofs] = {1e-3, 0, 1e-3, 1e-4, 1e-4, 1e-4};  // mm, rad; y is solved
  for (int d : {0, 2, 3, 4, 5}) {
    PoseVector qp = q, qm = q;
    qp[d] += steps[d];
    qm[d] -= steps[d];
    const PoseMeasures up = evaluator.Evaluate(qp), down = evaluator.Evaluate(qm);
    ASSERT_TRUE(up.feasible && down.feasible);
    const double fd = (up.congruence->energy_mm4 - down.congruence->energy_mm4) / (2 * steps[d]);
    EXPECT_NEAR(g[d], fd, 1e-3 * std::abs(fd) + 1e-3 * m.congruence->energy_mm4) << DofName(Dof(d));
  }
}

}  // namespace
}  // namespace jointsynth
