// The resume state file (sim/run/run_files.h, state.txt). On success, writing the steps back and
// reading them again must give the same text (StateText is exact: hexadecimal floats).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/run/run_files.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const jointsynth::Expected<std::vector<jointsynth::StepRecord>> steps =
      jointsynth::ParseStateText(text, "state.txt");
  if (!steps.ok()) {
    JOINTSYNTH_FUZZ_CHECK(!steps.error().ToString().empty(), "an error has a message");
    return 0;
  }
  const std::string written = jointsynth::StateText(*steps);
  const jointsynth::Expected<std::vector<jointsynth::StepRecord>> again =
      jointsynth::ParseStateText(written, "state.txt");
  JOINTSYNTH_FUZZ_CHECK(again.ok(), "the written state parses again");
  JOINTSYNTH_FUZZ_CHECK(again->size() == steps->size(), "as many steps");
  JOINTSYNTH_FUZZ_CHECK(jointsynth::StateText(*again) == written, "writing is a fixed point");
  return 0;
}
