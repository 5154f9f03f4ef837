#pragma once
// `jointsynth validate --phantoms` (DESIGN §16, issue "make the model testable"): screw-joint
// phantoms with known axes (sim/screw_phantom.h), each run with method = "robust" and with
// method = "thesis" on the same scene, warm-started from the scanned pose. The axis fitted to the
// robust path must be within kPhantomAxisTolerance of the true axis for every phantom; the thesis
// method's error is printed beside it.

#include <filesystem>
#include <string>
#include <vector>

#include "sim/screw_phantom.h"
#include "voxel/error.h"

namespace jointsynth {

inline constexpr double kPhantomAxisTolerance_deg = 3.0;

struct PhantomCase {
  ScrewKind kind = ScrewKind::kBarrel;
  double inclination_deg = 42, deviation_deg = 16;
};

/// Barrel and torus, three axes each, inclinations 25–60°, deviations 5–30°.
std::vector<PhantomCase> DefaultPhantomCases();

struct PhantomMethodResult {
  bool axis_valid = false;
  double axis_error_deg = 180;        // angle between the fitted and the true axis lines
  double inclination_deg = 0, deviation_deg = 0, dispersion_deg = 0;
  int feasible_steps = 0, steps = 0;
  double evaluations_per_step = 0, seconds = 0, seconds_per_step = 0;
};

struct PhantomResult {
  PhantomCase phantom;
  int64_t static_voxels = 0, moving_voxels = 0;
  PhantomMethodResult robust, thesis;
  bool passed() const { return robust.axis_valid && robust.axis_error_deg <= kPhantomAxisTolerance_deg; }
};

struct PhantomValidationOptions {
  std::filesystem::path out_dir;  // phantoms and run folders go here (required)
  double voxel_mm = 0.5;
  int threads = 1;
  std::vector<PhantomCase> cases = DefaultPhantomCases();
};

Expected<std::vector<PhantomResult>> RunPhantomValidation(const PhantomValidationOptions& options);

/// The table of results, one row per phantom.
std::string FormatPhantomResults(const std::vector<PhantomResult>& results);

}  // namespace jointsynth
