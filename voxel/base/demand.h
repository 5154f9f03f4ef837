#pragma once
// JOINTSYNTH_DEMAND(cond): a check for our own bugs (broken preconditions, impossible states).
// It stays on in release builds and aborts with the condition, file and line. Bad *user input*
// never goes through here: loaders return jointsynth::Error (voxel/base/error.h) instead.
//
// ScopedDemandContext: while one is alive on a thread, a failed demand on that thread also prints
// what it describes (innermost first), e.g. the contact evaluator's full-precision pose and scene
// hash, so that the failure can be reproduced. Cheap: two pointers, nothing formatted unless it fails.

#include <cstdio>

namespace jointsynth::internal {
[[noreturn]] void DemandFailed(const char* condition, const char* file, int line, const char* func);

class ScopedDemandContext {
 public:
  using Print = void (*)(const void* data, std::FILE* out);
  ScopedDemandContext(Print print, const void* data);
  ~ScopedDemandContext();
  ScopedDemandContext(const ScopedDemandContext&) = delete;
  ScopedDemandContext& operator=(const ScopedDemandContext&) = delete;
  /// Prints every live context of this thread, innermost first (DemandFailed calls it).
  static void PrintAll(std::FILE* out);

 private:
  Print print_;
  const void* data_;
  const ScopedDemandContext* outer_;
};
}  // namespace jointsynth::internal

#define JOINTSYNTH_DEMAND(cond)                                                          \
  do {                                                                                   \
    if (!(cond)) [[unlikely]]                                                            \
      ::jointsynth::internal::DemandFailed(#cond, __FILE__, __LINE__, __func__);         \
  } while (false)
