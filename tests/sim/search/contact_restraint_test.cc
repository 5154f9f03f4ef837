// The restraints of [motion]. The origin restraint (MotionSpec::restraint_mm): with the robust
// method f is multiplied by exp(−|t|²/(2σ²)) of the V0-solved pose's translation; the thesis method
// ignores it. Held DOFs (MotionSpec::held): not free, so the search never moves them.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sim/scene/scene.h"
#include "sim/scene/scene_file.h"
#include "sim/search/contact_evaluator.h"
#include "sim/search/path_search.h"

namespace jointsynth {
namespace {

Scene Cubes(const std::string& method, const std::string& restraint) {
  const std::string toml = "version = 1\nmethod = \"" + method + R"("
[[body]]
name = "lower"
fixed = true
voxel_mm = 1.0
shape = { box = [6, 6, 6] }
center_mm = [0.0, 0.0, 0.0]
[[body]]
name = "upper"
voxel_mm = 1.0
shape = { box = [4, 4, 4] }
center_mm = [0.0, 5.0, 0.0]
[motion]
step = "horizontal"
from = 0.0
to = 1.0
by = 0.5
)" + restraint + R"(
[contact_volume]
v0_mm3 = 2.0
)";
  Expected<SceneSpec> spec = ParseSceneString(toml, "cubes.toml");
  EXPECT_TRUE(spec.ok()) << spec.error().ToString();
  Expected<Scene> scene = BuildScene(std::move(spec).value());
  EXPECT_TRUE(scene.ok());
  return std::move(scene).value();
}

TEST(OriginRestraint, RobustFIsScaledByTheGaussianOfTheSolvedDisplacement) {
  PoseVector pose = PoseVector::Zero();
  pose << 0.7, 2.0, -0.4, 0.05, 0.02, -0.03;
  const Scene free_scene = Cubes("robust", "");
  const Scene held = Cubes("robust", "restraint_mm = 1.5");
  EXPECT_EQ(free_scene.spec.motion.restraint_mm, 0);
  EXPECT_EQ(held.spec.motion.restraint_mm, 1.5);
  const ContactModel free_model(free_scene), held_model(held);
  ContactEvaluator free_eval(free_model), held_eval(held_model);
  const PoseMeasures a = free_eval.Evaluate(pose), b = held_eval.Evaluate(pose);
  ASSERT_TRUE(a.feasible && b.feasible) << a.reason << b.reason;
  EXPECT_EQ(a.pose, b.pose);  // the restraint changes f, not the V0 search
  const double t2 = a.pose[0] * a.pose[0] + a.pose[1] * a.pose[1] + a.pose[2] * a.pose[2];
  EXPECT_GT(t2, 0.6);  // x and z alone give 0.65
  EXPECT_NEAR(b.f, a.f * std::exp(-t2 / (2 * 1.5 * 1.5)), 1e-12 * a.f);
  EXPECT_LT(b.f, a.f);
}

TEST(OriginRestraint, ThesisMethodIgnoresItAndNegativeIsAnError) {
  PoseVector pose = PoseVector::Zero();
  pose << 0.7, 2.0, -0.4, 0, 0, 0;
  const Scene plain = Cubes("thesis", ""), with = Cubes("thesis", "restraint_mm = 1.5");
  const ContactModel pm(plain), wm(with);
  ContactEvaluator pe(pm), we(wm);
  EXPECT_EQ(pe.Evaluate(pose).f, we.Evaluate(pose).f);
  Expected<SceneSpec> bad = ParseSceneString(
      "version = 1\n[[body]]\nname = \"a\"\nfixed = true\nvoxel_mm = 1.0\nshape = { box = [2, 2, 2] }\n"
      "[[body]]\nname = \"b\"\nvoxel_mm = 1.0\nshape = { box = [2, 2, 2] }\n"
      "[motion]\nstep = \"yaw\"\nfrom = 0.0\nto = 1.0\nby = 1.0\nrestraint_mm = -1.0\n",
      "bad.toml");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().ToString(), "bad.toml:16: motion.restraint_mm: expected a number >= 0 (0: off), got -1.0");
  // Printed and read back.
  const std::string printed = PrintSceneToml(with.spec);
  EXPECT_NE(printed.find("\nrestraint_mm = 1.5\n"), std::string::npos) << printed;
}


std::string CubesText(const std::string& method, const std::string& motion_extra) {
  return "version = 1\nmethod = \"" + method +
         "\"\n[[body]]\nname = \"a\"\nfixed = true\nvoxel_mm = 1.0\nshape = { box = [6, 6, 6] }\n"
         "[[body]]\nname = \"b\"\nvoxel_mm = 1.0\nshape = { box = [4, 4, 4] }\ncenter_mm = [0.0, 5.0, 0.0]\n"
         "[motion]\nstep = \"yaw\"\nfrom = 0.0\nto = 1.0\nby = 1.0\n" + motion_extra + "[contact_volume]\nv0_mm3 = 2.0\n";
}

TEST(HeldDofs, HeldDofsAreNotFreeAndPrintOnlyWhenGiven) {
  Expected<SceneSpec> spec = ParseSceneString(CubesText("robust", "held = [\"horizontal\", \"z\"]\n"), "held.toml");
  ASSERT_TRUE(spec.ok()) << spec.error().ToString();
  ASSERT_EQ(spec->motion.held.size(), 2u);
  // yaw stepped, y solved, x and z held: roll and pitch are what is left.
  EXPECT_EQ(FreeDofs(spec->motion), (std::vector<Dof>{Dof::kRoll, Dof::kPitch}));
  const std::string printed = PrintSceneToml(*spec);
  EXPECT_NE(printed.find("held = [\"horizontal\", \"depth\"]"), std::string::npos) << printed;
  Expected<SceneSpec> again = ParseSceneString(printed, "held.toml");
  ASSERT_TRUE(again.ok()) << again.error().ToString();
  EXPECT_EQ(again->motion.held, spec->motion.held);
  // Without the keys nothing about them is printed (older run folders still --resume).
  Expected<SceneSpec> plain = ParseSceneString(CubesText("robust", ""), "plain.toml");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(FreeDofs(plain->motion).size(), 4u);
  const std::string plain_text = PrintSceneToml(*plain);
  EXPECT_EQ(plain_text.find("held"), std::string::npos) << plain_text;
  EXPECT_EQ(plain_text.find("restraint_mm"), std::string::npos) << plain_text;
}

TEST(HeldDofs, EveryBadListIsAnErrorNamingTheKey) {
  const auto error = [](const std::string& method, const std::string& held) {
    Expected<SceneSpec> s = ParseSceneString(CubesText(method, "held = " + held + "\n"), "h.toml");
    return s.ok() ? std::string("(no error)") : s.error().ToString();
  };
  EXPECT_EQ(error("thesis", "[\"horizontal\"]"),
            "h.toml:18: motion.held: holding DOFs is not part of the thesis's method; remove it or use method = \"robust\"");
  EXPECT_NE(error("robust", "\"horizontal\"").find("motion.held: expected a list of DOF names"), std::string::npos);
  EXPECT_NE(error("robust", "[\"sideways\"]").find("motion.held: expected DOF names"), std::string::npos);
  EXPECT_NE(error("robust", "[\"yaw\"]").find("motion.held: yaw is the stepped DOF"), std::string::npos);
  EXPECT_NE(error("robust", "[\"vertical\"]").find("motion.held: vertical is solved by the V0 search"), std::string::npos);
  EXPECT_NE(error("robust", "[\"x\", \"horizontal\"]").find("listed twice"), std::string::npos);
  EXPECT_NE(error("robust", "[\"x\", \"z\", \"roll\", \"pitch\"]").find("holds every free DOF"), std::string::npos);
}

// A held DOF stays at its initial value through a whole robust path.
TEST(HeldDofs, TheRobustPathNeverMovesAHeldDof) {
  Expected<SceneSpec> spec = ParseSceneString(
      CubesText("robust", "held = [\"horizontal\", \"depth\"]\ninitial = { horizontal = 0.25, depth = -0.1 }\n"),
      "held.toml");
  ASSERT_TRUE(spec.ok()) << spec.error().ToString();
  Expected<Scene> scene = BuildScene(std::move(spec).value());
  ASSERT_TRUE(scene.ok());
  const ContactModel model(*scene);
  const std::vector<StepRecord> steps = RunPathSearch(model, PathSearchOptions{}, {});
  ASSERT_EQ(steps.size(), 2u);
  for (const StepRecord& step : steps) {
    ASSERT_TRUE(step.measures.feasible) << step.measures.reason;
    EXPECT_EQ(step.measures.pose[0], 0.25);
    EXPECT_EQ(step.measures.pose[2], -0.1);
  }
}

}  // namespace
}  // namespace jointsynth
