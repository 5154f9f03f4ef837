// Tests sim/search/path_search.h's step loop on its own rules, each against numbers derived here:
//  - the half-step rule: from, from + by, … up to `to` inclusive to within half a step;
//  - the lead-in: a tracked path whose first value is far from the scanned pose first walks there by
//    |by|; so the path from 3 mm equals, bit for bit, the tail of the path from 1.5 mm (whose first
//    step is the lead-in's only step);
//  - the capture cross: the prediction, then capture_samples points per free DOF at
//    ±capture_scale·gradient_step (t = 0 left out).
#include "sim/search/path_search.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "sim/scene/scene_file.h"
#include "tests/support/warning_guard.h"

namespace jointsynth {
namespace {

MotionSpec Motion(double from, double to, double by, double initial = 0) {
  MotionSpec m;
  m.step = Dof::kX;
  m.from = from;
  m.to = to;
  m.by = by;
  m.initial = PoseVector::Zero();
  m.initial[0] = initial;
  return m;
}

void ExpectValues(const std::vector<double>& got, const std::vector<double>& expected) {
  ASSERT_EQ(got.size(), expected.size());
  for (size_t k = 0; k < got.size(); ++k) EXPECT_NEAR(got[k], expected[k], 1e-12) << "value " << k;
}

TEST(PathSearch, StepValuesKeepTheHalfStepRule) {
  ExpectValues(StepValues(Motion(0, 1, 0.25)), {0, 0.25, 0.5, 0.75, 1.0});
  ExpectValues(StepValues(Motion(0, 1, 0.3)), {0, 0.3, 0.6, 0.9});        // 1.2 is 0.2 > 0.15 past `to`
  ExpectValues(StepValues(Motion(0, 1, 0.4)), {0, 0.4, 0.8, 1.2});        // 1.2 is exactly half a step past
  ExpectValues(StepValues(Motion(0, 1.1, 0.4)), {0, 0.4, 0.8, 1.2});      // 0.1 past
  ExpectValues(StepValues(Motion(10, -10, -2.5)), {10, 7.5, 5, 2.5, 0, -2.5, -5, -7.5, -10});
  ExpectValues(StepValues(Motion(2, 2, 1)), {2});
  ExpectValues(StepValues(Motion(2, 0, 1)), {2});                          // `by` away from `to`: only `from`
  EXPECT_EQ(StepValues(Motion(-8, 14.5, 1.5)).size(), 16u);                // scenes/ellipsoid_in_track.toml
}

TEST(PathSearch, LeadInWalksFromTheScannedPoseByWholeSteps) {
  ExpectValues(LeadInValues(Motion(3, 4.5, 1.5)), {1.5});                  // 3 − 1.5 > 0.75: one step
  ExpectValues(LeadInValues(Motion(3, 4, 1)), {1, 2});
  ExpectValues(LeadInValues(Motion(-10, 10, 2.5)), {-2.5, -5, -7.5});      // the real scenes' roll range, in mm here
  ExpectValues(LeadInValues(Motion(-10, 10, 2.5, -10)), {});                // starts at the scanned pose
  ExpectValues(LeadInValues(Motion(0.5, 2, 1)), {});                        // within half a step
  ExpectValues(LeadInValues(Motion(1.2, 2, 1)), {});                        // 1 would be within half a step of 1.2
  ExpectValues(LeadInValues(Motion(5, 0, -1, 8)), {7, 6});                  // towards lower values
}

// scenes/ellipsoid_in_track.toml with the robust method (tracking) and [motion] from/to replaced.
Scene TrackScene(double from_mm, double to_mm) {
  const std::filesystem::path file = std::filesystem::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "ellipsoid_in_track.toml";
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto replace = [&](const std::string& a, const std::string& b) {
    const size_t at = text.find(a);
    ASSERT_NE(at, std::string::npos) << a;
    text.replace(at, a.size(), b);
  };
  replace("from = -8.0", "from = " + std::to_string(from_mm));
  replace("to = 14.5", "to = " + std::to_string(to_mm));
  SceneLoadOptions options;
  options.method = Method::kRobust;
  Expected<SceneSpec> spec = ParseSceneString(text, file, options);
  EXPECT_TRUE(spec.ok()) << spec.error().ToString();
  Expected<Scene> scene = BuildScene(std::move(spec).value());
  EXPECT_TRUE(scene.ok()) << scene.error().ToString();
  return std::move(scene).value();
}

TEST(PathSearch, LeadInMakesTheFarStartEqualTheWalkedPath) {
  JOINTSYNTH_ALLOW_WARNINGS(Warning::kTrustRegion);  // the polish's line searches probe past the region
  const Scene near = TrackScene(1.5, 4.5), far = TrackScene(3.0, 4.5);
  ASSERT_TRUE(far.spec.optimizer.tracking);
  ASSERT_EQ(LeadInValues(near.spec.motion).size(), 0u);
  ASSERT_EQ(LeadInValues(far.spec.motion).size(), 1u);
  const ContactModel near_model(near), far_model(far);
  const std::vector<StepRecord> walked = RunPathSearch(near_model, {});  // 1.5, 3, 4.5
  const std::vector<StepRecord> led = RunPathSearch(far_model, {});      // (lead-in 1.5), 3, 4.5
  ASSERT_EQ(walked.size(), 3u);
  ASSERT_EQ(led.size(), 2u);
  for (size_t k = 0; k < led.size(); ++k) {
    ASSERT_TRUE(led[k].measures.feasible) << k;
    EXPECT_EQ(led[k].step_value, walked[k + 1].step_value);
    EXPECT_EQ(led[k].measures.pose, walked[k + 1].measures.pose) << "step " << k;
    EXPECT_EQ(led[k].measures.f, walked[k + 1].measures.f) << "step " << k;
    EXPECT_EQ(led[k].evaluations, walked[k + 1].evaluations) << "step " << k;
    EXPECT_EQ(led[k].decision, walked[k + 1].decision) << "step " << k;
  }
}

// stop_requested: asked before each new step; stopping after two steps leaves the first two steps
// of the whole path, and resuming from them finishes it bit for bit.
TEST(PathSearch, StopRequestedLeavesAResumablePrefix) {
  JOINTSYNTH_ALLOW_WARNINGS(Warning::kTrustRegion);
  const Scene scene = TrackScene(0.0, 3.0);  // 0, 1.5, 3
  const ContactModel model(scene);
  const std::vector<StepRecord> whole = RunPathSearch(model, {});
  ASSERT_EQ(whole.size(), 3u);
  PathSearchOptions options;
  int asked = 0;
  size_t steps_seen = 0;
  options.on_step = [&](const std::vector<StepRecord>& done, size_t) { steps_seen = done.size(); };
  options.stop_requested = [&] {
    ++asked;
    return steps_seen >= 2;
  };
  std::vector<StepRecord> part = RunPathSearch(model, options);
  ASSERT_EQ(part.size(), 2u);
  EXPECT_EQ(asked, 3);  // before steps 1, 2 and 3; the third answer stopped it
  options.stop_requested = nullptr;
  const std::vector<StepRecord> resumed = RunPathSearch(model, options, std::move(part));
  ASSERT_EQ(resumed.size(), whole.size());
  for (size_t k = 0; k < whole.size(); ++k) {
    EXPECT_EQ(resumed[k].measures.pose, whole[k].measures.pose) << "step " << k;
    EXPECT_EQ(resumed[k].measures.f, whole[k].measures.f) << "step " << k;
  }
}

TEST(PathSearch, CaptureCrossSpansCaptureScaleGradientSteps) {
  const Scene scene = TrackScene(-8, 14.5);
  SceneSpec spec = scene.spec;
  PoseVector prediction;
  prediction << 1.5, -0.25, 0.1, 0.01, -0.02, 0.03;
  const std::vector<Dof> free = {Dof::kZ, Dof::kRoll, Dof::kPitch, Dof::kYaw};  // x stepped, y solved
  ASSERT_EQ(FreeDofs(spec.motion), free);
  for (const int samples : {3, 5}) {
    spec.optimizer.capture_samples = samples;
    const std::vector<PoseVector> cross = CaptureCross(spec, prediction);
    const std::vector<double> t = samples == 3 ? std::vector<double>{-1, 1} : std::vector<double>{-1, -0.5, 0.5, 1};
    ASSERT_EQ(cross.size(), 1 + free.size() * t.size());
    EXPECT_EQ(cross[0], prediction);
    size_t i = 1;
    for (const Dof dof : free) {
      // The scene's gradient_step (file units): depth 0.25 mm, roll/pitch 5°, yaw 7.5°.
      const double s = dof == Dof::kZ ? 0.25 : (dof == Dof::kYaw ? 7.5 : 5.0) * M_PI / 180;
      for (const double ti : t) {
        PoseVector expected = prediction;
        expected[static_cast<int>(dof)] += ti * spec.optimizer.capture_scale * s;
        for (int d = 0; d < kNumDofs; ++d) EXPECT_NEAR(cross[i][d], expected[d], 1e-15) << samples << " " << i;
        ++i;
      }
    }
  }
}

}  // namespace
}  // namespace jointsynth
