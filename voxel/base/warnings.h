#pragma once
// Warnings as data: what the method clamps, rejects or cannot compute is counted, not
// printed as it happens. Each ContactEvaluator and each step keeps WarningCounts (sim/search), the
// run folder writes them per step to run.json, and `simulate` summarises them once on stderr.
//
// Every Add() also bumps a process-wide tally (atomic; only its totals matter, so it is thread-count
// independent), which the test fixture (tests/support/warning_guard.h) reads to fail any test that raises a
// warning it did not declare.

#include <array>
#include <cstdint>
#include <string_view>

namespace jointsynth {

enum class Warning {
  kDFloor,       // D below the V0 search's accuracy: f = A / accuracy instead of A / D
  kTrustRegion,  // a tracking polish point outside the region around the prediction, rejected
  kNonFinite,    // a measure came out NaN or infinite: the pose is reported infeasible
};
inline constexpr int kNumWarnings = 3;

/// "d_floor", "trust_region", "non_finite": the keys of run.json's "warnings".
std::string_view WarningName(Warning warning);
/// One line for people: "D clamped to the V0 search's accuracy", ...
std::string_view WarningDescription(Warning warning);

struct WarningCounts {
  std::array<int64_t, kNumWarnings> count{};

  /// Counts one occurrence here and in the process-wide tally.
  void Add(Warning warning, int64_t n = 1);
  int64_t operator[](Warning warning) const { return count[static_cast<int>(warning)]; }
  int64_t total() const;
  /// Adds other's counts (no tally: they were tallied when first added).
  WarningCounts& operator+=(const WarningCounts& other);
  bool operator==(const WarningCounts&) const = default;
};

/// The process-wide tally of every WarningCounts::Add so far.
WarningCounts WarningTally();

}  // namespace jointsynth
