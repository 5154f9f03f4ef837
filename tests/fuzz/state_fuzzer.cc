// The resume state file (sim/run/run_files.h, state.txt). Every input is read twice:
//  - as a whole file, as a user's state.txt would be (header and checksum checks);
//  - as the lines between the header and the checksum, sealed here with the right checksum
//    (SealStateText), so that mutations reach the line parser behind the checksum instead of
//    stopping at "checksum mismatch".
// On success, writing the steps back and reading them again must give the same text (StateText is
// exact: hexadecimal floats).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/run/run_files.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

void CheckParse(const std::string& text) {
  const jointsynth::Expected<std::vector<jointsynth::StepRecord>> steps =
      jointsynth::ParseStateText(text, "state.txt");
  if (!steps.ok()) {
    JOINTSYNTH_FUZZ_CHECK(!steps.error().ToString().empty(), "an error has a message");
    return;
  }
  const std::string written = jointsynth::StateText(*steps);
  const jointsynth::Expected<std::vector<jointsynth::StepRecord>> again =
      jointsynth::ParseStateText(written, "state.txt");
  JOINTSYNTH_FUZZ_CHECK(again.ok(), "the written state parses again");
  JOINTSYNTH_FUZZ_CHECK(again->size() == steps->size(), "as many steps");
  JOINTSYNTH_FUZZ_CHECK(jointsynth::StateText(*again) == written, "writing is a fixed point");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  CheckParse(input);
  std::string body = std::string(jointsynth::kStateHeaderLine) + "\n" + input;
  if (!input.empty() && input.back() != '\n') body += '\n';
  const std::string sealed = jointsynth::SealStateText(body);
  const jointsynth::Expected<std::vector<jointsynth::StepRecord>> steps =
      jointsynth::ParseStateText(sealed, "state.txt");
  // Behind a correct header and checksum, an empty body is an empty state, and any refusal is a
  // step line's (line 2 or later: a field or a count), never the header's (line 1) or the checksum's
  // (line 0). A message may still quote a field that says "checksum" (a first fuzzing run found one).
  if (input.empty()) JOINTSYNTH_FUZZ_CHECK(steps.ok() && steps->empty(), "an empty sealed body is no steps");
  if (!steps.ok()) JOINTSYNTH_FUZZ_CHECK(steps.error().line >= 2, "a sealed body fails only on a step line");
  CheckParse(sealed);
  return 0;
}
