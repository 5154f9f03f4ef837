#pragma once
// `jointsynth validate --phantoms` (docs/method.md#robust-method): screw-joint
// phantoms with known axes (sim/validation/screw_phantom.h), each run with method = "robust" and with
// method = "thesis" on the same scene, warm-started from the scanned pose, and with the congruence
// criterion (reported, not judged). The axis fitted to the
// robust path must be within kPhantomAxisTolerance of the true axis for every phantom; the thesis
// method's error is printed beside it.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sim/search/contact_evaluator.h"
#include "sim/scene/scene_spec.h"
#include "sim/validation/screw_phantom.h"
#include "voxel/base/error.h"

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

/// The measures along a phantom's true path (the contract of docs/method.md#anti-aliased-measures): every sample is a true
/// pose (a rotation about the known axis, sim/validation/screw_phantom.h TruePoseForRoll) with y solved for V0
/// by the scene's measures. Every true pose is congruent, so an ideal criterion is constant here.
struct TruePathProfile {
  std::vector<double> roll_deg;           // the samples, ascending; one of them is 0 (the scanned pose)
  std::vector<PoseMeasures> measures;     // one per sample
  /// Largest |f_{k+1} − f_k| / min(f_k, f_{k+1}) between neighbouring samples (∞ when one is infeasible).
  double max_step_variation = 0;
  /// (max f − min f) / mean f over the samples.
  double spread = 0;
  /// f at roll 0 divided by the larger f of its two neighbours (> 1: the aligned pose scores higher).
  double aligned_ratio = 0;
};

struct PhantomResult {
  PhantomCase phantom;
  int64_t static_voxels = 0, moving_voxels = 0;
  PhantomMethodResult robust, thesis;
  /// The same scene with criterion = "congruence" at its defaults (robust method): reported beside the
  /// Hamilton methods, not part of the verdict (whether the congruence criterion recovers a screw axis
  /// is a measurement, docs/validation.md#screw-joint-phantoms).
  PhantomMethodResult congruence;
  TruePathProfile robust_true_path, thesis_true_path;  // f along the true path, each method's measures
  bool passed() const { return robust.axis_valid && robust.axis_error_deg <= kPhantomAxisTolerance_deg; }
};

struct PhantomValidationOptions {
  std::filesystem::path out_dir;  // phantoms and run folders go here (required)
  double voxel_mm = 0.5;
  int threads = 1;
  std::vector<PhantomCase> cases = DefaultPhantomCases();
  double true_path_by_deg = 0.5;
  bool run_paths = true;          // false: only the true-path profiles (no path synthesis, no axes)  // sampling of the true-path profile (DIR/<phantom>/true_path.csv)
  /// Asked before each phantom and before every step of its paths: true ends the validation there;
  /// the phantoms finished before it are returned (fewer than `cases`), and the path it ended writes
  /// no run folder. Empty: never stop.
  std::function<bool()> stop_requested;
};

Expected<std::vector<PhantomResult>> RunPhantomValidation(const PhantomValidationOptions& options);

/// Samples the true path of `phantom` from roll_from_deg to roll_to_deg by `by_deg`, with the
/// measures of its scene file (as written by WriteScrewPhantom) loaded as if it said `method`.
Expected<TruePathProfile> MeasureTruePath(const ScrewPhantom& phantom, const std::filesystem::path& scene_file,
                                          Method method, double by_deg, int threads = 1);

/// DIR/<phantom>/true_path.csv: roll and both methods' f, A, D and y per sample.
std::string TruePathCsv(const TruePathProfile& robust, const TruePathProfile& thesis);

/// The table of results, one row per phantom, then the true-path table (f's variation, both methods).
std::string FormatPhantomResults(const std::vector<PhantomResult>& results);

}  // namespace jointsynth
