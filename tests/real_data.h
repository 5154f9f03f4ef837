#pragma once
// The real-bone tests' data folder (JOINTSYNTH_DATA, ../shared/data in CI). Without it a test that
// needs it skips, except under CI=true, where every test must run: there it fails.
//
//   TEST(RealThing, Works) {
//     JOINTSYNTH_REQUIRE_DATA();
//     const char* data = std::getenv("JOINTSYNTH_DATA");  // set and non-empty from here on
//     ...

#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

namespace jointsynth::testing {

/// JOINTSYNTH_DATA, or nullptr when unset or empty.
inline const char* RealDataDir() {
  const char* d = std::getenv("JOINTSYNTH_DATA");
  return d != nullptr && *d != '\0' ? d : nullptr;
}

/// CI=true: .ci/run sets it.
inline bool UnderCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::strcmp(ci, "true") == 0;
}

}  // namespace jointsynth::testing

/// In a test body or SetUp(): skips without JOINTSYNTH_DATA, fails instead under CI=true.
#define JOINTSYNTH_REQUIRE_DATA()                                                                   \
  do {                                                                                              \
    if (::jointsynth::testing::RealDataDir() == nullptr) {                                          \
      if (::jointsynth::testing::UnderCi())                                                         \
        GTEST_FAIL() << "JOINTSYNTH_DATA is not set, and under CI=true the real-data tests must run " \
                        "(.ci/run sets it from ../shared/data)";                                    \
      GTEST_SKIP() << "JOINTSYNTH_DATA is not set: skipping real-data test";                        \
    }                                                                                               \
  } while (0)
