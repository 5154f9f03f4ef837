#include "voxel/base/error.h"

#include <cstdio>
#include <cstdlib>

namespace jointsynth {

std::string Error::ToString() const {
  // Appends only: GCC 12's -Wrestrict misfires on `"literal" + std::string` at -O3.
  std::string out = file;
  if (line > 0) out.append(":").append(std::to_string(line));
  if (!out.empty()) out.append(": ");
  if (!field.empty()) out.append(field).append(": ");
  out.append(message);
  return out;
}

namespace internal {
void DemandFailed(const char* condition, const char* file, int line, const char* func) {
  std::fprintf(stderr, "jointsynth internal error: %s:%d in %s(): demand failed: %s\n", file, line,
               func, condition);
  std::fflush(stderr);
  std::abort();
}
}  // namespace internal

}  // namespace jointsynth
