#include "tests/support/warning_guard.h"

#include <array>
#include <string>

#include <gtest/gtest.h>

namespace jointsynth::testing {
namespace {

std::array<bool, kNumWarnings> g_allowed{};

class WarningGuard : public ::testing::EmptyTestEventListener {
 public:
  void OnTestStart(const ::testing::TestInfo&) override {
    g_allowed.fill(false);
    start_ = WarningTally();
  }
  // End events run in reverse registration order: this runs before the printer's, so a failure added
  // here is reported as the test's own.
  void OnTestEnd(const ::testing::TestInfo&) override {
    const WarningCounts now = WarningTally();
    for (int w = 0; w < kNumWarnings; ++w) {
      const int64_t raised = now.count[w] - start_.count[w];
      if (raised > 0 && !g_allowed[w])
        ADD_FAILURE() << "unexpected warning " << WarningName(Warning(w)) << " (" << WarningDescription(Warning(w))
                      << ") raised " << raised << " times; if the test means it, declare it with "
                      << "JOINTSYNTH_ALLOW_WARNINGS (tests/support/warning_guard.h)";
    }
  }

 private:
  WarningCounts start_;
};

// Registered before main() runs (gtest_main): UnitTest is a singleton that exists on first use.
const bool g_registered = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new WarningGuard);
  return true;
}();

}  // namespace

void AllowWarnings(std::initializer_list<Warning> allowed) {
  for (Warning w : allowed) g_allowed[static_cast<int>(w)] = true;
}

}  // namespace jointsynth::testing
