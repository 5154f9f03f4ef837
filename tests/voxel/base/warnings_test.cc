// Tests voxel/base/warnings.h (counts, names, the process-wide tally) and the test fixture that fails
// a test raising an undeclared warning (tests/support/warning_guard.h). The fixture's failure path is
// checked by ctest `warning_guard_fails_undeclared` (tests/CMakeLists.txt), which reruns this binary
// on WarningGuardSelfTest.RaisesUndeclared with JOINTSYNTH_WARNING_GUARD_SELF_TEST=1 and expects it to fail.
#include "voxel/base/warnings.h"

#include <cstdlib>

#include <gtest/gtest.h>

#include "tests/support/warning_guard.h"

namespace jointsynth {
namespace {

TEST(Warnings, CountsAddUpAndReachTheTally) {
  JOINTSYNTH_ALLOW_WARNINGS(Warning::kDFloor, Warning::kNonFinite);
  const WarningCounts before = WarningTally();
  WarningCounts a, b;
  a.Add(Warning::kDFloor);
  a.Add(Warning::kDFloor, 2);
  b.Add(Warning::kNonFinite);
  EXPECT_EQ(a[Warning::kDFloor], 3);
  EXPECT_EQ(a.total(), 3);
  a += b;  // merging does not tally again
  EXPECT_EQ(a[Warning::kNonFinite], 1);
  EXPECT_EQ(a.total(), 4);
  const WarningCounts after = WarningTally();
  EXPECT_EQ(after[Warning::kDFloor] - before[Warning::kDFloor], 3);
  EXPECT_EQ(after[Warning::kNonFinite] - before[Warning::kNonFinite], 1);
  EXPECT_EQ(after[Warning::kTrustRegion] - before[Warning::kTrustRegion], 0);
}

TEST(Warnings, NamesAreTheRunJsonKeys) {
  EXPECT_EQ(WarningName(Warning::kDFloor), "d_floor");
  EXPECT_EQ(WarningName(Warning::kTrustRegion), "trust_region");
  EXPECT_EQ(WarningName(Warning::kNonFinite), "non_finite");
}

TEST(WarningGuardSelfTest, RaisesUndeclared) {
  if (std::getenv("JOINTSYNTH_WARNING_GUARD_SELF_TEST") == nullptr) GTEST_SKIP() << "run by ctest warning_guard_fails_undeclared";
  WarningCounts c;
  c.Add(Warning::kTrustRegion);  // not declared: the guard must fail this test
}

TEST(WarningGuardSelfTest, DeclaredWarningPasses) {
  JOINTSYNTH_ALLOW_WARNINGS(Warning::kTrustRegion);
  WarningCounts c;
  c.Add(Warning::kTrustRegion);
}

}  // namespace
}  // namespace jointsynth
