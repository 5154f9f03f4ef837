#pragma once
// `jointsynth validate --phantoms` (docs/method.md#robust-method): screw-joint
// phantoms with known axes (sim/validation/screw_phantom.h), each run with method = "robust" and with
// method = "thesis" on the same scene, warm-started from the scanned pose, and with the congruence
// criterion twice: at the defaults written for real joints (reported, not judged) and in its ideal
// form for a screw joint (LoadPhantomAsCongruence). The axes fitted to the robust path and to the
// ideal-form congruence path must be within kPhantomAxisTolerance of the true axis for every phantom;
// the thesis method's error and the default congruence error are printed beside them.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sim/scene/scene.h"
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

/// A phantom's scene (its scene.toml) with the congruence criterion instead of Hamilton's (robust method).
///  - Without uniform_mm: every [congruence] and [load] key at its default, so the load follows the
///    facets' normal and the layer fills the scanned gap, as joint-scene writes a real joint.
///  - With uniform_mm (the phantom's gap g, ScrewPhantom::gap_mm): the criterion's ideal form for a
///    screw joint, a uniform layer of thickness g and no lateral spring. Every pose on the true path is
///    then exactly as congruent as the scanned one: the rotation about the axis maps the groove, and a
///    uniform layer on the moving surface, onto themselves. Neither default keeps that: the scan-gap
///    layer's thickness belongs to the moving samples, so a barrel turning in its groove carries the
///    samples beside the groove's lip (whose scanned gap is their distance to the lip, up to
///    joint_space_max_mm) into the groove; and the spring pulls the origin back to its scanned place,
///    which a torus arc's true path moves. The onset stays at its default unless that exceeds 0.4·g
///    (it must stay below half the layer).
Expected<Scene> LoadPhantomAsCongruence(const std::filesystem::path& scene_file, int threads,
                                       std::optional<double> uniform_mm);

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
  /// The congruence criterion in its ideal form for a screw joint: a uniform layer as thick as the
  /// phantom's gap and no lateral spring, under which every pose on the true path is exactly as
  /// congruent as the scanned one (phantom_validation.cc, LoadAsCongruence). Part of the verdict.
  PhantomMethodResult congruence_uniform;
  TruePathProfile robust_true_path, thesis_true_path;  // f along the true path, each method's measures
  /// The robust method (Hamilton's criterion) and the ideal-form congruence criterion both recover the
  /// axis within kPhantomAxisTolerance_deg.
  bool passed() const {
    return robust.axis_valid && robust.axis_error_deg <= kPhantomAxisTolerance_deg && congruence_uniform.axis_valid &&
           congruence_uniform.axis_error_deg <= kPhantomAxisTolerance_deg;
  }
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
