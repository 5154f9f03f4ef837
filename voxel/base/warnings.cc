#include "voxel/base/warnings.h"

#include <atomic>

#include "voxel/base/demand.h"

namespace jointsynth {
namespace {
std::array<std::atomic<int64_t>, kNumWarnings> g_tally{};
}  // namespace

std::string_view WarningName(Warning warning) {
  switch (warning) {
    case Warning::kDFloor: return "d_floor";
    case Warning::kTrustRegion: return "trust_region";
    case Warning::kNonFinite: return "non_finite";
  }
  JOINTSYNTH_DEMAND(false);
  return {};
}

std::string_view WarningDescription(Warning warning) {
  switch (warning) {
    case Warning::kDFloor: return "D below the V0 search's accuracy, f divided by the accuracy instead";
    case Warning::kTrustRegion: return "polish points outside the tracking region, rejected";
    case Warning::kNonFinite: return "non-finite measures, pose reported infeasible";
  }
  JOINTSYNTH_DEMAND(false);
  return {};
}

void WarningCounts::Add(Warning warning, int64_t n) {
  count[static_cast<int>(warning)] += n;
  g_tally[static_cast<int>(warning)].fetch_add(n, std::memory_order_relaxed);
}

int64_t WarningCounts::total() const {
  int64_t t = 0;
  for (int64_t c : count) t += c;
  return t;
}

WarningCounts& WarningCounts::operator+=(const WarningCounts& other) {
  for (int i = 0; i < kNumWarnings; ++i) count[i] += other.count[i];
  return *this;
}

WarningCounts WarningTally() {
  WarningCounts out;
  for (int i = 0; i < kNumWarnings; ++i) out.count[i] = g_tally[i].load(std::memory_order_relaxed);
  return out;
}

}  // namespace jointsynth
