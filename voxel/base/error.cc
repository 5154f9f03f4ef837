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
namespace {
thread_local const ScopedDemandContext* t_innermost = nullptr;
}  // namespace

ScopedDemandContext::ScopedDemandContext(Print print, const void* data)
    : print_(print), data_(data), outer_(t_innermost) {
  t_innermost = this;
}

ScopedDemandContext::~ScopedDemandContext() { t_innermost = outer_; }

void ScopedDemandContext::PrintAll(std::FILE* out) {
  for (const ScopedDemandContext* c = t_innermost; c != nullptr; c = c->outer_) c->print_(c->data_, out);
}

void DemandFailed(const char* condition, const char* file, int line, const char* func) {
  std::fprintf(stderr, "jointsynth internal error: %s:%d in %s(): demand failed: %s\n", file, line,
               func, condition);
  ScopedDemandContext::PrintAll(stderr);
  std::fflush(stderr);
  std::abort();
}
}  // namespace internal

}  // namespace jointsynth
