// Tests sim/search/contact_evaluator.h in-process on the worked example of docs/method.md#volume-constraint (scenes/two_cubes.toml:
// two 2×2×2 unit cubes, thesis Table 2 kernel, V0 = 2.165911, start y = 3, step −0.25): y_c = 1.5,
// y_n = 2.0, D = 0.5, A = 1, f = 2; at y = 1.75 the overlap is Table 2's 1.124433 mm³. Also: the D
// floor is counted as a warning, and an internal error during an evaluation prints a reproduction.
#include "sim/search/contact_evaluator.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "sim/scene/scene_file.h"
#include "tests/support/warning_guard.h"

namespace jointsynth {
namespace {

const std::filesystem::path kTwoCubes = std::filesystem::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "two_cubes.toml";

Scene LoadTwoCubes(const std::string& replace = "", const std::string& with = "") {
  std::ifstream in(kTwoCubes);
  EXPECT_TRUE(in.good()) << kTwoCubes;
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!replace.empty()) {
    const size_t at = text.find(replace);
    EXPECT_NE(at, std::string::npos) << replace;
    text.replace(at, replace.size(), with);
  }
  Expected<SceneSpec> spec = ParseSceneString(text, kTwoCubes);
  EXPECT_TRUE(spec.ok()) << spec.error().ToString();
  Expected<Scene> scene = BuildScene(std::move(spec).value());
  EXPECT_TRUE(scene.ok()) << scene.error().ToString();
  return std::move(scene).value();
}

PoseVector Pose(double x, double y) {
  PoseVector p = PoseVector::Zero();
  p[0] = x;
  p[1] = y;
  return p;
}

TEST(ContactEvaluator, DesignSection6WorkedExample) {
  const Scene scene = LoadTwoCubes();
  const ContactModel model(scene);
  ContactEvaluator evaluator(model);
  const PoseMeasures m = evaluator.Evaluate(Pose(0, 3));
  ASSERT_TRUE(m.feasible) << m.reason;
  const double accuracy = scene.spec.contact_volume.accuracy_mm;  // 1e-4
  EXPECT_NEAR(m.y_contact_mm, 1.5, accuracy);
  EXPECT_EQ(m.pose[1], m.y_contact_mm);
  EXPECT_NEAR(m.y_noncontact_mm, 2.0, accuracy);
  EXPECT_NEAR(m.D_mm, 0.5, 2 * accuracy);
  EXPECT_NEAR(m.volume_mm3, 2.165911, 1e-3);
  EXPECT_NEAR(m.area_mm2, 1.0, 1e-9);
  EXPECT_NEAR(m.f, 2.0, 0.01);
  EXPECT_EQ(m.f, m.area_mm2 / m.D_mm);  // D above the accuracy: no floor
  EXPECT_GT(m.overlap_evaluations, 2);
  EXPECT_EQ(evaluator.warnings().total(), 0);
  // Thesis Table 2: V at y = 1.75 (a quarter voxel of penetration) is 1.124433 mm³.
  const PoseMeasures fixed = evaluator.EvaluateAtFixedY(Pose(0, 1.75));
  EXPECT_TRUE(fixed.feasible);
  EXPECT_NEAR(fixed.volume_mm3, 1.124433, 1e-6);
  EXPECT_EQ(fixed.pose[1], 1.75);
}

TEST(ContactEvaluator, BodiesThatNeverTouchAreInfeasibleNotNaN) {
  const Scene scene = LoadTwoCubes();
  const ContactModel model(scene);
  ContactEvaluator evaluator(model);
  const PoseMeasures m = evaluator.Evaluate(Pose(30, 3));  // 30 mm aside: the downward search meets nothing
  EXPECT_FALSE(m.feasible);
  EXPECT_FALSE(m.reason.empty());
}

TEST(ContactEvaluator, DFloorIsCountedAsAWarning) {
  JOINTSYNTH_ALLOW_WARNINGS(Warning::kDFloor);
  // An accuracy of 0.6 mm is coarser than the example's D = 0.5 mm: f = A / 0.6, and one D-floor warning.
  const Scene scene = LoadTwoCubes("accuracy_mm = 0.0001", "accuracy_mm = 0.6");
  const ContactModel model(scene);
  ContactEvaluator evaluator(model);
  const PoseMeasures m = evaluator.Evaluate(Pose(0, 3));
  ASSERT_TRUE(m.feasible) << m.reason;
  ASSERT_LT(m.D_mm, 0.6);
  EXPECT_EQ(m.f, m.area_mm2 / 0.6);
  EXPECT_EQ(evaluator.warnings()[Warning::kDFloor], 1);
  EXPECT_EQ(evaluator.TakeWarnings()[Warning::kDFloor], 1);
  EXPECT_EQ(evaluator.warnings().total(), 0);
}

TEST(ContactEvaluatorDeathTest, InternalErrorPrintsThePoseAndSceneHash) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const Scene scene = LoadTwoCubes();
  ContactModel model(scene);
  model.volume_options.v0_mm3 = 0;  // breaks SolveVolumeConstraint's precondition: our bug, a demand
  ContactEvaluator evaluator(model);
  char hash[32];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(model.scene_hash));
  EXPECT_DEATH(evaluator.Evaluate(Pose(0.25, 3)),
               std::string("demand failed: options.v0_mm3 > 0\n.*resolved-scene hash ") + hash +
                   ".*exact: 0x1p-2 0x1.8p\\+1 0x0p\\+0.*reproduce: jointsynth contact .*two_cubes.toml --pose "
                   "0.25,3,0,0,0,0");
}

}  // namespace
}  // namespace jointsynth
