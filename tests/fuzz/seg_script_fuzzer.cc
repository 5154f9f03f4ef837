// The segmentation ops script (voxel/segmentation/seg_script.h). On success the documented round trip
// must hold: the formatted script reads back and formats to the identical text.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "tests/fuzz/fuzz_check.h"
#include "voxel/segmentation/seg_script.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const jointsynth::Expected<jointsynth::SegScript> script = jointsynth::ParseSegScript(text, "fuzz.toml");
  if (!script.ok()) {
    JOINTSYNTH_FUZZ_CHECK(!script.error().ToString().empty(), "an error has a message");
    return 0;
  }
  const std::string formatted = jointsynth::FormatSegScript(*script);
  const jointsynth::Expected<jointsynth::SegScript> again = jointsynth::ParseSegScript(formatted, "fuzz.toml");
  JOINTSYNTH_FUZZ_CHECK(again.ok(), "the formatted script parses again");
  JOINTSYNTH_FUZZ_CHECK(jointsynth::FormatSegScript(*again) == formatted, "formatting is a fixed point");
  return 0;
}
