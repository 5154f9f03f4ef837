// The scene reader (sim/scene/scene_file.h) on arbitrary text. On success, the documented round trip
// must hold: the printed scene parses again and prints the identical text.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "sim/scene/scene_file.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  jointsynth::SceneLoadOptions options;
  options.data_dir = "/fuzz-data";  // `${JOINTSYNTH_DATA}` expands here; no file is read
  const jointsynth::Expected<jointsynth::SceneSpec> scene =
      jointsynth::ParseSceneString(text, "/fuzz/scene.toml", options);
  if (!scene.ok()) {
    JOINTSYNTH_FUZZ_CHECK(!scene.error().ToString().empty(), "an error has a message");
    return 0;
  }
  const std::string printed = jointsynth::PrintSceneToml(*scene);
  const jointsynth::Expected<jointsynth::SceneSpec> again =
      jointsynth::ParseSceneString(printed, "/fuzz/scene.toml", options);
  JOINTSYNTH_FUZZ_CHECK(again.ok(), "the printed scene parses again");
  JOINTSYNTH_FUZZ_CHECK(jointsynth::PrintSceneToml(*again) == printed, "printing is a fixed point");
  (void)jointsynth::SceneToJson(*scene);
  return 0;
}
