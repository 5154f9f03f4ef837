// state.txt (sim/run/run_files.h): the resume state, read back exactly; malformed counts are errors.
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/run/run_files.h"

namespace jointsynth {
namespace {

std::string Line(const std::string& counts) {
  return "0x1p+0 1 0x0p+0 0x1p+1 0x0p+0 0x0p+0 0x0p+0 0x0p+0 0x1p+0 0x1p+1 0x1p-1 0x1p+5 0x1p+2 0x1p+1 0x1p-4 " + counts +
         " converged tracked\n";
}

TEST(StateText, WrittenStateReadsBackExactly) {
  const Expected<std::vector<StepRecord>> steps = ParseStateText("# jointsynth run state v1\n" + Line("12 340 1020"), "state.txt");
  ASSERT_TRUE(steps.ok()) << steps.error().ToString();
  ASSERT_EQ(steps->size(), 1u);
  EXPECT_EQ((*steps)[0].step_value, 1.0);
  EXPECT_EQ((*steps)[0].measures.pose[1], 2.0);
  EXPECT_EQ((*steps)[0].measures.volume_mm3, 32.0);
  EXPECT_EQ((*steps)[0].iterations, 12);
  EXPECT_EQ((*steps)[0].evaluations, 340);
  EXPECT_EQ((*steps)[0].measures.overlap_evaluations, 1020);
  EXPECT_EQ((*steps)[0].stop_reason, "converged");
  const Expected<std::vector<StepRecord>> again = ParseStateText(StateText(*steps), "state.txt");
  ASSERT_TRUE(again.ok()) << again.error().ToString();
  EXPECT_EQ(StateText(*again), StateText(*steps));
}

// Counts that do not fit an int (1e300: a float-to-int overflow, undefined behaviour that UBSan
// reports in tests/fuzz's fuzz_state), negative or fractional counts: one error naming the line.
TEST(StateText, CountsOutOfRangeAreAnErrorNotUndefinedBehaviour) {
  for (const char* counts : {"1e300 340 1020", "12 -1 1020", "12 340 2147483648", "12 340 0.5", "12 0x1p+40 1"}) {
    const Expected<std::vector<StepRecord>> steps =
        ParseStateText("# jointsynth run state v1\n" + Line("1 2 3") + Line(counts), "run/state.txt");
    ASSERT_FALSE(steps.ok()) << counts;
    EXPECT_EQ(steps.error().file, "run/state.txt");
    EXPECT_EQ(steps.error().line, 3) << steps.error().ToString();
  }
  const std::string max = std::to_string(std::numeric_limits<int>::max());
  const Expected<std::vector<StepRecord>> ok = ParseStateText(Line(max + " 0 " + max), "state.txt");
  ASSERT_TRUE(ok.ok()) << ok.error().ToString();
  EXPECT_EQ((*ok)[0].iterations, std::numeric_limits<int>::max());
}

}  // namespace
}  // namespace jointsynth
