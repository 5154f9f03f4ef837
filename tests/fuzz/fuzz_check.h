#pragma once
// What the fuzz targets check besides "no crash, no sanitizer report": the documented properties of
// each reader's result. A broken property aborts with a one-line reason, which libFuzzer reports as
// a crash (and saves the input).

#include <cstdio>
#include <cstdlib>

#define JOINTSYNTH_FUZZ_CHECK(condition, what)                                                   \
  do {                                                                                           \
    if (!(condition)) {                                                                          \
      std::fprintf(stderr, "fuzz check failed at %s:%d: %s (%s)\n", __FILE__, __LINE__, (what), \
                   #condition);                                                                  \
      std::abort();                                                                              \
    }                                                                                            \
  } while (0)
