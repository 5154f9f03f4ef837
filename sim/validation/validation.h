#pragma once
// Scripted validation on the thesis's synthetic cases (docs/method.md#synthetic-cases, thesis §5.1). Each case runs the
// scene as written (method = "thesis") with stepped Fletcher–Reeves and with the exhaustive baseline,
// then checks the thesis's expected behaviour with numbers. The thresholds are stated here and
// printed with every check.
//
// Cube over sphere (scenes/cube_over_sphere.toml):
//  - the cube's yaw moves in a staircase: at least kMinPlateaus frames change yaw by < 1° and at least
//    kMinJumps frames by ≥ 3°, and the yaw descends: the mean of the last four frames is at least 8°
//    below the mean of the first four;
//  - depth, roll and pitch stay small: |depth| ≤ 1 mm, |roll| and |pitch| ≤ 10° (the yaw moves by
//    tens of degrees).
// Ellipsoid in a track (scenes/ellipsoid_in_track.toml):
//  - yaw rises and falls: the largest yaw, ≥ 8°, is at an interior frame, and the last frame's yaw
//    is at least 8° below it;
//  - roll and pitch stay small (≤ 10°).
// Both cases:
//  - Fletcher–Reeves tracks the exhaustive search's f: f_FR ≥ (1 − kTrackingTolerance)·f_exhaustive
//    at each of the first ten frames (the thesis: "tracks the exhaustive search's f closely until
//    about frame 10"); later frames are printed, not checked. The tolerance is wide because the
//    exhaustive grid contains lattice-aligned poses whose aliased f is far above their neighbours'
//    (docs/method.md#why-the-thesis-method-fails), which a local search started elsewhere cannot find. On the ellipsoid this is
//    reported but not required: Table 7's grid holds the exactly aligned pose (depth 0.5 mm, all
//    angles 0), whose f is about twice that of any pose a few tenths of a degree away, so the
//    thesis-exact method reproduces the thesis's claim on the cube but not on the track — the
//    aliasing that docs/method.md#why-the-thesis-method-fails describes, shown here on the thesis's own case;
//  - Fletcher–Reeves is smoother: the total variation of its yaw is at most the exhaustive path's.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sim/search/path_search.h"

namespace jointsynth {

inline constexpr double kTrackingTolerance = 0.35;

struct ValidationCheck {
  std::string name;
  bool passed = false;
  bool required = true;  // false: reported (INFO) but not part of the verdict; the header says why
  std::string detail;  // the measured numbers against the threshold
};

struct ValidationCase {
  std::string name;                   // "cube_over_sphere" or "ellipsoid_in_track"
  std::vector<StepRecord> fletcher_reeves, exhaustive;
  std::vector<ValidationCheck> checks;
  double fr_seconds = 0, exhaustive_seconds = 0;
  bool passed() const;
};

struct ValidationOptions {
  std::filesystem::path scenes_dir;   // holds cube_over_sphere.toml and ellipsoid_in_track.toml
  std::filesystem::path out_dir;      // run folders are written under it (empty: none)
  int threads = 1;
  /// Asked before every step of every search (PathSearchOptions::stop_requested): true ends the
  /// validation there; the cases finished before it are returned (fewer than two), and the search it
  /// ended writes no run folder. Empty: never stop.
  std::function<bool()> stop_requested;
};

/// Runs both cases (fewer when stopped). Errors (a missing scene, an unwritable folder) name the file.
Expected<std::vector<ValidationCase>> RunSyntheticValidation(const ValidationOptions& options);

/// The per-frame table and the checks of one case, as text.
std::string FormatValidationCase(const ValidationCase& c, Dof step);

}  // namespace jointsynth
