#pragma once
// The warning guard: linked into every gtest binary (tests/CMakeLists.txt), it fails any test during
// which a warning (voxel/base/warnings.h) was raised that the test did not declare. A test that may
// warn states it first thing:
//
//   TEST(Real, Norm01) {
//     JOINTSYNTH_ALLOW_WARNINGS(Warning::kTrustRegion, Warning::kDFloor);
//     ...
//
// The allowlist holds for the rest of that test only; the failure names each unexpected warning and
// how often it was raised.

#include <initializer_list>

#include "voxel/base/warnings.h"

namespace jointsynth::testing {
/// Adds to the current test's allowlist (cleared when the next test starts).
void AllowWarnings(std::initializer_list<Warning> allowed);
}  // namespace jointsynth::testing

#define JOINTSYNTH_ALLOW_WARNINGS(...) ::jointsynth::testing::AllowWarnings({__VA_ARGS__})
