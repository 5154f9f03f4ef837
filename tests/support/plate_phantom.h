#pragma once
// The congruence tests' plate phantom as scene text: an ellipsoid (15 × 7 × 9 mm, long axis x, shortest
// y) resting on a flat plate (40 × 8 × 21 mm, top at y = 4 mm), stepped in yaw, its turn about the
// vertical held, on a uniform layer of 1.5 mm with a load of W/k = 20 mm³. Each test adds its own
// step range and the [motion] and [load] lines it needs (an initial pose off the known path, an
// explicit load direction, a lateral spring).

#include <string>
#include <string_view>

namespace jointsynth::testing {

/// The scene: `[motion]` steps yaw from `from` to `to` by `by` (degrees) with `motion_lines` added
/// (e.g. "initial = { ... }\n"), and `[load]` has `load_lines` added (e.g. "direction = [0.0, -1.0, 0.0]\n").
inline std::string PlatePhantomToml(std::string_view from, std::string_view to, std::string_view by,
                                    std::string_view motion_lines = "", std::string_view load_lines = "") {
  std::string text = R"(version = 1
method = "robust"

[[body]]
name = "plate"
fixed = true
voxel_mm = 0.5
shape = { box = [80, 16, 42] }
center_mm = [0.0, 0.0, 0.0]

[[body]]
name = "ellipsoid"
voxel_mm = 0.5
shape = { ellipsoid = [30, 14, 18] }
center_mm = [0.0, 6.5, 0.0]
origin = "centre_of_mass"

[motion]
step = "yaw"
)";
  text += "from = " + std::string(from) + "\nto = " + std::string(to) + "\nby = " + std::string(by) + "\n";
  text += "criterion = \"congruence\"\n";
  text += motion_lines;
  text += R"(held = ["roll"]

[congruence]
layer = "uniform"
cartilage_mm = 1.5

[load]
load_mm3 = 20.0
)";
  text += load_lines;
  return text;
}

}  // namespace jointsynth::testing
