// ResolveMethod (sim/search/method.h): a table of scene keys and the choices they resolve to, each
// row's expectation written out from docs/method.md and docs/scenes.md rather than from the code.
#include "sim/search/method.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/scene/scene_file.h"

namespace jointsynth {
namespace {

// Two boxes stepped in roll; `head` goes before [[body]] (method, ...), `tail` after [motion]'s range
// (more [motion] keys first, then any sections).
SceneSpec Parse(const std::string& head, const std::string& tail) {
  const std::string toml = "version = 1\n" + head + R"(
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
step = "roll"
from = 0.0
to = 2.0
by = 1.0
)" + tail;
  Expected<SceneSpec> spec = ParseSceneString(toml, "method_table.toml");
  EXPECT_TRUE(spec.ok()) << (spec.ok() ? "" : spec.error().ToString()) << "\n" << toml;
  return spec.ok() ? std::move(spec).value() : SceneSpec{};
}

struct Row {
  const char* what;
  std::string head, tail;
  SearchKind kind;
  StepSearch step_search;
  bool linear_prediction, lead_in;
  PressSolve press;
  VolumeMeasure volume;
  AreaMeasure area;
  EnergyModel energy;
  Objective objective;
  double restraint_mm;
  std::vector<Dof> free, held;
};

const std::vector<Dof> kAllFree = {Dof::kX, Dof::kZ, Dof::kPitch, Dof::kYaw};
constexpr SearchKind kFR = SearchKind::kFletcherReeves;
constexpr SearchKind kGrid = SearchKind::kExhaustive;
const std::string kThesis = "method = \"thesis\"", kRobust = "method = \"robust\"";
const std::string kCongruence = "criterion = \"congruence\"\n";

std::vector<Row> Table() {
  using S = StepSearch;
  using P = PressSolve;
  using V = VolumeMeasure;
  using A = AreaMeasure;
  using E = EnergyModel;
  using O = Objective;
  return {
      {"thesis defaults", kThesis, "", kFR, S::kWarmStart, false, false, P::kV0Stepping, V::kThesisKernel,
       A::kThesisVoxelSets, E::kNone, O::kAreaOverDepth, 0, kAllFree, {}},
      {"robust defaults", kRobust, "", kFR, S::kTracking, true, true, P::kV0Newton, V::kSmooth, A::kSmooth, E::kNone,
       O::kAreaOverDepth, 0, kAllFree, {}},
      {"robust, f = A", kRobust, "criterion = \"contact_area\"\n", kFR, S::kTracking, true, true, P::kV0Newton,
       V::kSmooth, A::kSmooth, E::kNone, O::kArea, 0, kAllFree, {}},
      {"thesis, f = A", kThesis, "criterion = \"contact_area\"\n", kFR, S::kWarmStart, false, false, P::kV0Stepping,
       V::kThesisKernel, A::kThesisVoxelSets, E::kNone, O::kArea, 0, kAllFree, {}},
      {"robust without tracking", kRobust, "[optimizer]\ntracking = false\n", kFR, S::kWarmStart, false, false,
       P::kV0Newton, V::kSmooth, A::kSmooth, E::kNone, O::kAreaOverDepth, 0, kAllFree, {}},
      {"thesis with tracking", kThesis, "[optimizer]\ntracking = true\n", kFR, S::kTracking, true, true,
       P::kV0Stepping, V::kThesisKernel, A::kThesisVoxelSets, E::kNone, O::kAreaOverDepth, 0, kAllFree, {}},
      {"robust, no volume tolerance: stepping", kRobust, "[contact_volume]\nvolume_tolerance = 0.0\n", kFR,
       S::kTracking, true, true, P::kV0Stepping, V::kSmooth, A::kSmooth, E::kNone, O::kAreaOverDepth, 0, kAllFree, {}},
      {"robust, first touch: stepping", kRobust, "[contact_volume]\nnoncontact_fraction = 0.0\n", kFR, S::kTracking,
       true, true, P::kV0Stepping, V::kSmooth, A::kSmooth, E::kNone, O::kAreaOverDepth, 0, kAllFree, {}},
      {"robust, thesis kernel: stepping", kRobust, "[contact_volume]\nmodel = \"thesis\"\n", kFR, S::kTracking, true,
       true, P::kV0Stepping, V::kThesisKernel, A::kSmooth, E::kNone, O::kAreaOverDepth, 0, kAllFree, {}},
      {"robust, thesis area", kRobust, "[contact_area]\nmodel = \"thesis\"\n", kFR, S::kTracking, true, true,
       P::kV0Newton, V::kSmooth, A::kThesisVoxelSets, E::kNone, O::kAreaOverDepth, 0, kAllFree, {}},
      {"thesis with the smooth volume, a tolerance and a far end: Newton", kThesis,
       "[contact_volume]\nmodel = \"smooth\"\nvolume_tolerance = 1e-5\nnoncontact_fraction = 0.1\n", kFR,
       S::kWarmStart, false, false, P::kV0Newton, V::kSmooth, A::kThesisVoxelSets, E::kNone, O::kAreaOverDepth, 0,
       kAllFree, {}},
      {"robust restraint", kRobust, "restraint_mm = 1.5\n", kFR, S::kTracking, true, true, P::kV0Newton, V::kSmooth,
       A::kSmooth, E::kNone, O::kAreaOverDepth, 1.5, kAllFree, {}},
      {"thesis ignores the restraint", kThesis, "restraint_mm = 1.5\n", kFR, S::kWarmStart, false, false,
       P::kV0Stepping, V::kThesisKernel, A::kThesisVoxelSets, E::kNone, O::kAreaOverDepth, 0, kAllFree, {}},
      {"robust, held depth and yaw", kRobust, "held = [\"depth\", \"yaw\"]\n", kFR, S::kTracking, true, true,
       P::kV0Newton, V::kSmooth, A::kSmooth, E::kNone, O::kAreaOverDepth, 0, {Dof::kX, Dof::kPitch},
       {Dof::kZ, Dof::kYaw}},
      {"robust, exhaustive", kRobust, "", kGrid, S::kExhaustive, false, false, P::kV0Newton, V::kSmooth, A::kSmooth,
       E::kNone, O::kAreaOverDepth, 0, kAllFree, {}},
      {"thesis, exhaustive", kThesis, "", kGrid, S::kExhaustive, false, false, P::kV0Stepping, V::kThesisKernel,
       A::kThesisVoxelSets, E::kNone, O::kAreaOverDepth, 0, kAllFree, {}},
      {"congruence", kRobust, kCongruence, kFR, S::kOutwardSweep, true, false, P::kLoad, V::kNone, A::kLayer,
       E::kWinklerLayer, O::kLayerEnergy, 0, kAllFree, {}},
      {"congruence without tracking: no prediction", kRobust, kCongruence + "[optimizer]\ntracking = false\n", kFR,
       S::kOutwardSweep, false, false, P::kLoad, V::kNone, A::kLayer, E::kWinklerLayer, O::kLayerEnergy, 0, kAllFree,
       {}},
      {"congruence, held horizontal", kRobust, kCongruence + "held = [\"horizontal\"]\n", kFR, S::kOutwardSweep, true,
       false, P::kLoad, V::kNone, A::kLayer, E::kWinklerLayer, O::kLayerEnergy, 0, {Dof::kZ, Dof::kPitch, Dof::kYaw},
       {Dof::kX}},
      {"congruence, exhaustive", kRobust, kCongruence, kGrid, S::kExhaustive, false, false, P::kLoad, V::kNone,
       A::kLayer, E::kWinklerLayer, O::kLayerEnergy, 0, kAllFree, {}},
  };
}

TEST(ResolveMethod, TableOfSceneKeys) {
  for (const Row& row : Table()) {
    SCOPED_TRACE(row.what);
    const ResolvedMethod m = ResolveMethod(Parse(row.head, row.tail), row.kind);
    EXPECT_EQ(m.step_search, row.step_search);
    EXPECT_EQ(m.linear_prediction, row.linear_prediction);
    EXPECT_EQ(m.lead_in, row.lead_in);
    EXPECT_EQ(m.press, row.press);
    EXPECT_EQ(m.volume, row.volume);
    EXPECT_EQ(m.area, row.area);
    EXPECT_EQ(m.energy, row.energy);
    EXPECT_EQ(m.objective, row.objective);
    EXPECT_EQ(m.restraint_mm, row.restraint_mm);
    EXPECT_EQ(m.free, row.free);
    EXPECT_EQ(m.held, row.held);
  }
}

TEST(ResolveMethod, SimulateIsTheDefaultKind) {
  const SceneSpec spec = Parse(kRobust, "");
  EXPECT_EQ(ResolveMethod(spec).step_search, ResolveMethod(spec, SearchKind::kFletcherReeves).step_search);
}

TEST(ResolveMethod, TomlCommentBlockNamesEveryChoice) {
  const std::string expected =
      "# resolved method (what this scene runs; comments, not keys):\n"
      "#   step_search = \"tracking\"\n"
      "#   linear_prediction = true\n"
      "#   lead_in = true\n"
      "#   press_solve = \"v0_newton\"\n"
      "#   volume = \"smooth\"\n"
      "#   area = \"smooth\"\n"
      "#   energy = \"none\"\n"
      "#   objective = \"area_over_depth\"\n"
      "#   restraint_mm = 1.5\n"
      "#   free = [\"horizontal\",\"pitch\"]\n"
      "#   held = [\"depth\",\"yaw\"]\n";
  EXPECT_EQ(MethodTomlComment(ResolveMethod(Parse(kRobust, "restraint_mm = 1.5\nheld = [\"depth\", \"yaw\"]\n"))),
            expected);
  EXPECT_EQ(MethodJson(ResolveMethod(Parse(kThesis, ""))),
            "{\"step_search\":\"warm_started_fletcher_reeves\",\"linear_prediction\":false,\"lead_in\":false,"
            "\"press_solve\":\"v0_stepping\",\"volume\":\"thesis_kernel\",\"area\":\"thesis_voxel_sets\","
            "\"energy\":\"none\",\"objective\":\"area_over_depth\",\"restraint_mm\":0,"
            "\"free\":[\"horizontal\",\"depth\",\"pitch\",\"yaw\"],\"held\":[]}");
}

// The printed scene with the block appended reads back to the same scene: the block is comments only.
TEST(ResolveMethod, CommentBlockKeepsThePrintedSceneReadable) {
  const SceneSpec spec = Parse(kRobust, kCongruence);
  const std::string printed = PrintSceneToml(spec);
  Expected<SceneSpec> again = ParseSceneString(printed + MethodTomlComment(ResolveMethod(spec)), "printed.toml");
  ASSERT_TRUE(again.ok()) << again.error().ToString();
  EXPECT_EQ(PrintSceneToml(*again), printed);
}

}  // namespace
}  // namespace jointsynth
