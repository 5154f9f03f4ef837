// Tests for sim/run/run_files.h and compare.csv (sim/run/method_comparison.h): how the stepped value
// is printed. The search computes each step as from + k·by (internal units); the degree/radian round
// trip and binary fractions add noise (−7.499999999999999, 1.1102230246251565e-16), which the files
// must not show: the step prints with the decimals `from` and `by` carry as written in the scene.
#include "sim/run/run_files.h"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/run/method_comparison.h"
#include "sim/search/path_search.h"
#include "voxel/support/format.h"

namespace jointsynth {
namespace {

std::vector<std::string> Column(const std::string& csv, size_t column) {
  std::vector<std::string> out;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string field;
    for (size_t i = 0; i <= column; ++i) std::getline(fields, field, ',');
    out.push_back(field);
  }
  return out;
}

// Infeasible steps (empty measures) at every stepped value of `motion`.
std::vector<StepRecord> Steps(const MotionSpec& motion) {
  std::vector<StepRecord> steps;
  for (double v : StepValues(motion)) {
    StepRecord s;
    s.step_value = v;
    s.stop_reason = StepStop::kInfeasible;
    s.decision = StepDecision::kNone;
    steps.push_back(s);
  }
  return steps;
}

MotionSpec Motion(Dof dof, double from, double to, double by) {
  MotionSpec m;
  m.step = dof;
  m.from = DofFromFileUnit(dof, from);
  m.to = DofFromFileUnit(dof, to);
  m.by = DofFromFileUnit(dof, by);
  return m;
}

TEST(StepValueFormat, DegreesPrintAsWrittenNotWithRadianNoise) {
  // roll from −7.5° to 7.5° by 2.5°: the radian values converted back give −7.499999999999999,
  // 2.5000000000000004 and 4.999999999999999 without rounding.
  const MotionSpec m = Motion(Dof::kRoll, -7.5, 7.5, 2.5);
  EXPECT_EQ(m.StepDecimals(), 1);
  const std::vector<std::string> expected = {"-7.5", "-5", "-2.5", "0", "2.5", "5", "7.5"};
  EXPECT_EQ(Column(PathCsv(m, JointFrame{}, Steps(m)), 0), expected);
}

TEST(StepValueFormat, BinaryFractionsPrintAsWritten) {
  // from −0.7 by 0.1 mm: −0.7 + 7·0.1 = 1.1102230246251565e-16, where 0 is meant.
  const MotionSpec m = Motion(Dof::kX, -0.7, 0.7, 0.1);
  const std::vector<std::string> got = Column(PathCsv(m, JointFrame{}, Steps(m)), 0);
  ASSERT_EQ(got.size(), 15u);
  for (size_t k = 0; k < got.size(); ++k) {
    // The independent number: the k-th decimal −0.7 + k/10, formatted by hand.
    const int tenths = -7 + static_cast<int>(k);
    // Appended, not "literal" + std::string (GCC 12 warns -Wrestrict on that, an error in CI).
    std::string want;
    if (tenths == 0) {
      want = "0";
    } else {
      if (tenths < 0) want.append("-");
      want.append("0.").append(std::to_string(std::abs(tenths)));
    }
    EXPECT_EQ(got[k], want) << "step " << k;
  }
}

TEST(StepValueFormat, DecimalsKeptFromTheSceneOverrideTheValues) {
  // Without a parsed count the values decide (by = 0.25: two decimals); the parser's count wins.
  MotionSpec m = Motion(Dof::kX, 0, 1, 0.25);
  EXPECT_EQ(m.StepDecimals(), 2);
  m.value_decimals = 1;
  EXPECT_EQ(FormatDouble(m.StepValueInFileUnit(0.30000000000000004)), "0.3");
  EXPECT_EQ(FormatDouble(m.StepValueInFileUnit(0.26)), "0.3");
  m.value_decimals = 3;
  EXPECT_EQ(FormatDouble(m.StepValueInFileUnit(0.1 + 0.2)), "0.3");
}

TEST(StepValueFormat, CompareCsvUsesPathCsvNamesAndStepFormat) {
  const MotionSpec m = Motion(Dof::kRoll, -7.5, 7.5, 2.5);
  MethodComparison c;
  c.thesis.steps = Steps(m);
  c.robust.steps = Steps(m);
  const std::string csv = ComparisonCsv(c, m, JointFrame{});
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header,
            "step,thesis_x_mm,thesis_y_mm,thesis_z_mm,thesis_roll_deg,thesis_pitch_deg,thesis_yaw_deg,thesis_f,"
            "thesis_area_mm2,thesis_D_mm,thesis_decision,robust_x_mm,robust_y_mm,robust_z_mm,robust_roll_deg,"
            "robust_pitch_deg,robust_yaw_deg,robust_f,robust_area_mm2,robust_D_mm,robust_decision,"
            "thesis_dorsi_plantar_deg,thesis_inversion_eversion_deg,thesis_internal_external_deg,"
            "thesis_medial_lateral_mm,thesis_anterior_posterior_mm,thesis_superior_inferior_mm,"
            "robust_dorsi_plantar_deg,robust_inversion_eversion_deg,robust_internal_external_deg,"
            "robust_medial_lateral_mm,robust_anterior_posterior_mm,robust_superior_inferior_mm");
  // Every pose column name appears in path.csv's header.
  const std::string path_header = kPathCsvHeader;
  for (const char* column : kPoseColumns) EXPECT_NE(path_header.find(column), std::string::npos) << column;
  const std::vector<std::string> expected = {"-7.5", "-5", "-2.5", "0", "2.5", "5", "7.5"};
  EXPECT_EQ(Column(csv, 0), expected);
}

// The stepped DOF's own pose column holds exactly from + k·by; converted from radians it reads
// −10.999999999999998 at yaw −11°. It prints like `step`.
TEST(StepValueFormat, SteppedPoseColumnPrintsWithoutRadianNoise) {
  const MotionSpec m = Motion(Dof::kYaw, -12, 12, 1);
  std::vector<StepRecord> steps = Steps(m);
  for (StepRecord& s : steps) {
    s.measures.feasible = true;
    s.measures.pose[5] = s.step_value;
    s.stop_reason = StepStop::kConverged;
  }
  ASSERT_EQ(FormatDouble(DofToFileUnit(Dof::kYaw, steps[1].step_value)), "-10.999999999999998");  // the noise
  const std::string csv = PathCsv(m, JointFrame{}, steps);
  const std::vector<std::string> yaw = Column(csv, 6);  // step,x,y,z,roll,pitch,yaw
  ASSERT_EQ(yaw.size(), 25u);
  for (int k = 0; k < 25; ++k) EXPECT_EQ(yaw[k], std::to_string(k - 12)) << k;
  // compare.csv's pose columns too.
  MethodComparison c;
  c.thesis.steps = steps;
  c.robust.steps = steps;
  EXPECT_EQ(Column(ComparisonCsv(c, m, JointFrame{}), 6)[1], "-11");
}

// The joint coordinates follow the congruence columns (empty here: a Hamilton row), one value per
// column, empty on an infeasible row.
TEST(StepValueFormat, PathCsvAppendsTheJointCoordinates) {
  const MotionSpec m = Motion(Dof::kRoll, 0, 10, 10);
  std::vector<StepRecord> steps = Steps(m);
  steps[1].measures.feasible = true;
  steps[1].measures.pose[3] = steps[1].step_value;  // a 10° roll about vertical = superior
  const std::string csv = PathCsv(m, JointFrame{}, steps);
  std::istringstream in(csv);
  std::string header, infeasible, feasible;
  std::getline(in, header);
  std::getline(in, infeasible);
  std::getline(in, feasible);
  EXPECT_EQ(header.substr(header.find(",decision,") + 10),
            "energy_mm4,elastic_energy_mm4,spring_energy_mm4,layer_area_mm2,mean_penetration_mm,"
            "peak_penetration_mm,load_residual_mm3,approach_mm,dorsi_plantar_deg,inversion_eversion_deg,internal_external_deg,medial_lateral_mm,"
            "anterior_posterior_mm,superior_inferior_mm");
  EXPECT_EQ(infeasible.substr(infeasible.size() - 6), ",,,,,,");
  // The default anatomy (superior +y, anterior +z, medial −x) is a left foot: a +10° turn about +y
  // carries anterior (+z) towards +x, lateral: external rotation, −10.
  EXPECT_EQ(Column(csv, 16)[1], "");  // energy_mm4: not a congruence row
  const std::vector<std::string> ir = Column(csv, 26);
  EXPECT_NEAR(std::stod(ir[1]), -10, 1e-12);
  EXPECT_NEAR(std::stod(Column(csv, 24)[1]), 0, 1e-12);
}

TEST(StepValueFormat, ProgressShowsSensibleDigits) {
  const MotionSpec m = Motion(Dof::kRoll, -7.5, 7.5, 2.5);
  StepRecord s;
  s.step_value = m.from + 4 * m.by;  // 2.5000000000000004 degrees
  s.measures.feasible = true;
  s.measures.f = 352.72000000000003;
  s.measures.pose[3] = s.step_value;
  // Default anatomy (a left foot, superior +y): +2.5° roll is 2.5° of external rotation (above).
  EXPECT_EQ(StepProgressText(m, JointFrame{}, s), "roll=2.5 deg  f=352.7 mm  DF 0.0 INV 0.0 IR -2.5 deg");
  s.measures.feasible = false;
  EXPECT_EQ(StepProgressText(m, JointFrame{}, s), "roll=2.5 deg  infeasible");
}

// The time left from the steps' own times: finished 1, 2 and 3 s (mean 2 s), 10 planned: 7 × 2 = 14 s,
// however long loading took; nothing finished or nothing left: 0.
TEST(StepValueFormat, RemainingTimeCountsOnlyTheStepsOwnTimes) {
  const std::vector<double> seconds = {1, 2, 3};
  EXPECT_DOUBLE_EQ(RemainingSecondsEstimate(seconds, 10), 14.0);
  EXPECT_EQ(RemainingSecondsEstimate({}, 10), 0.0);
  EXPECT_EQ(RemainingSecondsEstimate(seconds, 3), 0.0);
}

// Without the items' own times: the rate between finishes after the first. The first item finished
// at 10 s (after 9 s of loading and its own 1 s), the fourth at 13 s: 1 s each, 6 of 10 left: 6 s
// (from the start instead: 13 s / 4 items x 6 = 19.5 s, the loading counted). Unknown (-1) after one
// finish; 0 with none left.
TEST(StepValueFormat, RemainingTimeBetweenFinishesLeavesOutWhatRanBefore) {
  EXPECT_DOUBLE_EQ(RemainingSecondsBetweenFinishes(1, 10.0, 4, 13.0, 10), 6.0);
  EXPECT_EQ(RemainingSecondsBetweenFinishes(1, 10.0, 1, 10.0, 10), -1.0);
  EXPECT_EQ(RemainingSecondsBetweenFinishes(1, 10.0, 10, 19.0, 10), 0.0);
  // A loop that reports several items at once (done jumps): the same rate per item.
  EXPECT_DOUBLE_EQ(RemainingSecondsBetweenFinishes(2, 4.0, 6, 8.0, 10), 4.0);
}

TEST(NumberFormat, OneFormatter) {
  EXPECT_EQ(FormatDouble(-0.0), "0");
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatTomlFloat(2), "2.0");
  EXPECT_EQ(FormatFloat(0.1f), "0.1");
  EXPECT_EQ(FormatShort(352.71999999, 5), "352.72");
  EXPECT_EQ(FormatFixed(-0.0001, 2), "0.00");
  EXPECT_EQ(DecimalsOf(1e-5), 5);
  EXPECT_EQ(DecimalsOf(-30), 0);
  EXPECT_EQ(DecimalsOf(2.25), 2);
  EXPECT_EQ(RoundToDecimals(-1e-17, 3), 0.0);
  EXPECT_FALSE(std::signbit(RoundToDecimals(-1e-17, 3)));
}

}  // namespace
}  // namespace jointsynth
