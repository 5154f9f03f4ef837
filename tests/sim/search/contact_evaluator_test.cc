// Tests sim/search/contact_evaluator.h in-process on the worked example of docs/method.md#volume-constraint (scenes/two_cubes.toml:
// two 2×2×2 unit cubes, thesis Table 2 kernel, V0 = 2.165911, start y = 3, step −0.25): y_c = 1.5,
// y_n = 2.0, D = 0.5, A = 1, f = 2; at y = 1.75 the overlap is Table 2's 1.124433 mm³. Also: the D
// floor is counted as a warning, and an internal error during an evaluation prints a reproduction.
// And on the congruence tests' plate phantom (tests/support/plate_phantom.h): an evaluator's later
// evaluations read the candidates of its earlier layer passes and give the bits of a fresh evaluator.
#include "sim/search/contact_evaluator.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "sim/scene/scene_file.h"
#include "tests/support/plate_phantom.h"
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

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool SameBits(const PoseVector& a, const PoseVector& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 6) == 0; }

// An evaluator keeps the candidates of its last full layer pass (WinklerCandidates) and reads only
// those at a later evaluation whose samples have all moved less than their margin serves
// (0.12 mm). Each of the poses below (a line search's trials and some jumps, at their balance) must give the bits of
// a fresh evaluator's full first pass, and the walk must have read candidates at some poses and made
// full passes at the jumps. The jumps include a 10° turn of pitch about the body's centre: its
// centre stays almost in place while its ends move by more than 1 mm, which a travel bound that
// forgot the turn would take for a small move.
TEST(ContactEvaluator, LaterEvaluationsReadEarlierCandidatesAndGiveAFreshEvaluatorsBits) {
  Expected<SceneSpec> spec = ParseSceneString(
      testing::PlatePhantomToml("-10.0", "10.0", "5.0", "", "direction = [0.0, -1.0, 0.0]\nlateral_stiffness = 0.1\n"),
      "plate.toml");
  ASSERT_TRUE(spec.ok()) << spec.error().ToString();
  Expected<Scene> scene = BuildScene(*std::move(spec));
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const ContactModel model(*scene);
  const double deg = M_PI / 180;
  std::vector<PoseVector> poses;
  // Each pose at its height of balance, as the step search starts its trials (so that a near pose's
  // first pass lies near the last one).
  const auto add = [&](double x, double z, double pitch_deg, double yaw_deg) {
    PoseVector q = PoseVector::Zero();
    q << x, 0.0, z, 0.0, pitch_deg * deg, yaw_deg * deg;
    const PoseMeasures balanced = ContactEvaluator(model).Evaluate(q);
    ASSERT_TRUE(balanced.feasible) << balanced.reason;
    poses.push_back(balanced.pose);
  };
  add(0.3, 0.3, 1.5, 0);  // a line search closing in
  add(0.25, 0.28, 1.2, 0);
  add(0.249, 0.279, 1.199, 0);
  add(0.2495, 0.2795, 1.1995, 0);
  add(0.2495, 0.2795, 1.1995, 0.05);
  add(0.2495, 0.2795, 11.1995, 0.05);  // the turn about the centre
  add(0.2496, 0.2796, 11.1996, 0.05);
  add(-2.0, 1.0, -3.0, 5.0);  // a jump
  add(-2.0001, 1.0001, -3.0001, 5.0);
  add(-2.0001, 1.0001, -3.0001, 5.0);  // the same pose again

  ContactEvaluator walker(model);
  int walk_passes = 0, walk_full = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    SCOPED_TRACE("pose " + std::to_string(i));
    const PoseMeasures a = walker.Evaluate(poses[i]);
    ContactEvaluator fresh(model);
    const PoseMeasures b = fresh.Evaluate(poses[i]);
    ASSERT_TRUE(a.feasible) << a.reason;
    ASSERT_TRUE(b.feasible) << b.reason;
    ASSERT_TRUE(a.congruence && b.congruence);
    EXPECT_GE(b.full_layer_passes, 1);  // a fresh evaluator has nothing to read
    walk_passes += a.layer_passes;
    walk_full += a.full_layer_passes;
    EXPECT_EQ(a.layer_passes, b.layer_passes);
    EXPECT_TRUE(SameBits(a.pose, b.pose));
    EXPECT_TRUE(SameBits(a.objective, b.objective));
    const CongruenceMeasures& ca = *a.congruence;
    const CongruenceMeasures& cb = *b.congruence;
    for (const auto& [name, x, y] : {std::tuple{"U", ca.energy_mm4, cb.energy_mm4},
                                     std::tuple{"elastic U", ca.elastic_energy_mm4, cb.elastic_energy_mm4},
                                     std::tuple{"area", ca.contact_area_mm2, cb.contact_area_mm2},
                                     std::tuple{"mean penetration", ca.mean_penetration_mm, cb.mean_penetration_mm},
                                     std::tuple{"peak penetration", ca.peak_penetration_mm, cb.peak_penetration_mm},
                                     std::tuple{"residual", ca.load_residual_mm3, cb.load_residual_mm3},
                                     std::tuple{"approach", ca.approach_mm, cb.approach_mm},
                                     std::tuple{"travel", ca.load_travel_mm, cb.load_travel_mm}})
      EXPECT_TRUE(SameBits(x, y)) << name << ": " << x << " against " << y;
    EXPECT_TRUE(SameBits(ca.gradient, cb.gradient));
    EXPECT_TRUE(SameBits(ca.balance_gradient, cb.balance_gradient));
    if (i == 5 || i == 7) {
      EXPECT_GE(a.full_layer_passes, 1) << "a jump must start with a full pass";
    }
    if (i == 3 || i == 9) {
      EXPECT_EQ(a.full_layer_passes, 0) << "a near pose must read the candidates";
    }
  }
  EXPECT_LT(walk_full, walk_passes);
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
