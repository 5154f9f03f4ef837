#pragma once
// JOINTSYNTH_DEMAND(cond): a check for our own bugs (broken preconditions, impossible states).
// It stays on in release builds and aborts with the condition, file and line. Bad *user input*
// never goes through here: loaders return jointsynth::Error (voxel/error.h) instead.

namespace jointsynth::internal {
[[noreturn]] void DemandFailed(const char* condition, const char* file, int line, const char* func);
}  // namespace jointsynth::internal

#define JOINTSYNTH_DEMAND(cond)                                                          \
  do {                                                                                   \
    if (!(cond)) [[unlikely]]                                                            \
      ::jointsynth::internal::DemandFailed(#cond, __FILE__, __LINE__, __func__);         \
  } while (false)
