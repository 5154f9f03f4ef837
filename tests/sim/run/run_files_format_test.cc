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
  EXPECT_EQ(Column(PathCsv(m, Steps(m)), 0), expected);
}

TEST(StepValueFormat, BinaryFractionsPrintAsWritten) {
  // from −0.7 by 0.1 mm: −0.7 + 7·0.1 = 1.1102230246251565e-16, where 0 is meant.
  const MotionSpec m = Motion(Dof::kX, -0.7, 0.7, 0.1);
  const std::vector<std::string> got = Column(PathCsv(m, Steps(m)), 0);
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
  const std::string csv = ComparisonCsv(c, m);
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header,
            "step,thesis_x_mm,thesis_y_mm,thesis_z_mm,thesis_roll_deg,thesis_pitch_deg,thesis_yaw_deg,thesis_f,"
            "thesis_area_mm2,thesis_D_mm,thesis_decision,robust_x_mm,robust_y_mm,robust_z_mm,robust_roll_deg,"
            "robust_pitch_deg,robust_yaw_deg,robust_f,robust_area_mm2,robust_D_mm,robust_decision");
  // Every pose column name appears in path.csv's header.
  const std::string path_header = kPathCsvHeader;
  for (const char* column : kPoseColumns) EXPECT_NE(path_header.find(column), std::string::npos) << column;
  const std::vector<std::string> expected = {"-7.5", "-5", "-2.5", "0", "2.5", "5", "7.5"};
  EXPECT_EQ(Column(csv, 0), expected);
}

TEST(StepValueFormat, ProgressShowsSensibleDigits) {
  const MotionSpec m = Motion(Dof::kRoll, -7.5, 7.5, 2.5);
  StepRecord s;
  s.step_value = m.from + 4 * m.by;  // 2.5000000000000004 degrees
  s.measures.feasible = true;
  s.measures.f = 352.72000000000003;
  EXPECT_EQ(StepProgressText(m, s), "roll=2.5 deg  f=352.72");
  s.measures.feasible = false;
  EXPECT_EQ(StepProgressText(m, s), "roll=2.5 deg  infeasible");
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
