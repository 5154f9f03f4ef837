#pragma once
// What a scene's method runs, resolved once from its keys (docs/method.md#robust-method,
// docs/scenes.md): which step search chooses each step's pose, how the press direction's translation
// is solved, which volume, area and energy models measure a pose, what the step search maximises, the
// origin restraint and the held DOFs. ResolveMethod is the only place that combines scene keys
// (method, criterion, contact_volume.*, contact_area.model, optimizer.tracking, motion.restraint_mm,
// motion.held) into these choices; the contact model (sim/search/contact_evaluator.h) and the step
// loop (sim/search/path_search.h) take their decisions from the result, and `jointsynth scene --print`
// and run.json show it.

#include <string>
#include <string_view>
#include <vector>

#include "sim/scene/scene_spec.h"

namespace jointsynth {

/// Which command's search: the step loop's optimiser (`simulate`), or the exhaustive grid (`exhaustive`).
enum class SearchKind { kFletcherReeves, kExhaustive };

/// How each step's free DOFs are chosen (sim/search/path_search.h).
enum class StepSearch {
  kWarmStart,     // Fletcher–Reeves from the previous step's pose (the thesis)
  kTracking,      // capture cross around the prediction, polished within a trust region (docs/method.md#tracking)
  kOutwardSweep,  // the congruence criterion: outward from the scan, Fletcher–Reeves on U's total derivative
  kExhaustive,    // the [exhaustive] grid, every step from motion.initial
};

/// How a pose's translation along the press direction is solved before it is measured.
enum class PressSolve {
  kV0Stepping,  // SolveVolumeConstraint: steps along vertical, then bisection (the thesis)
  kV0Newton,    // SolveVolumeConstraintNewton: the smooth overlap's slope, to a volume tolerance
  kLoad,        // SolveLoad: along the load direction until the layer carries the load
};

/// How the overlap volume is measured (ContactEvaluator::Overlap_mm3 included).
enum class VolumeMeasure {
  kThesisKernel,  // the thesis kernel on the 0/1 lattice, contact_volume.subsamples per axis
  kSmooth,        // the smoothed field (voxel/contact/smooth_overlap_volume.h)
  kNone,          // no volume model (the congruence criterion): Overlap_mm3 gives the one-sample kernel's
};

/// How the contact area is measured.
enum class AreaMeasure {
  kThesisVoxelSets,  // marching cubes on the intersection set (voxel/contact/contact_area.h)
  kSmooth,           // the smoothed fields (voxel/contact/smooth_contact_area.h)
  kLayer,            // the elastic layer's samples in contact (voxel/contact/winkler_layer.h)
};

/// An energy beside the measures: none, or the congruence criterion's Winkler layer at the load with
/// its lateral spring (load.lateral_stiffness).
enum class EnergyModel { kNone, kWinklerLayer };

/// What the step search maximises (PoseMeasures::objective).
enum class Objective {
  kAreaOverDepth,  // f = A/D, D floored at the V0 search's accuracy (Hamilton's criterion)
  kArea,           // f = A
  kLayerEnergy,    // −U, U the layer's energy plus the lateral spring
};

struct ResolvedMethod {
  StepSearch step_search = StepSearch::kWarmStart;
  /// A step starts from the linear extrapolation of the previous two (optimizer.tracking, not the
  /// exhaustive search); otherwise from the previous feasible step's pose.
  bool linear_prediction = false;
  /// Tracking walks from the scanned pose to the first stepped value by |by| first (LeadInValues).
  bool lead_in = false;
  PressSolve press = PressSolve::kV0Stepping;
  VolumeMeasure volume = VolumeMeasure::kThesisKernel;
  AreaMeasure area = AreaMeasure::kThesisVoxelSets;
  EnergyModel energy = EnergyModel::kNone;
  Objective objective = Objective::kAreaOverDepth;
  /// σ of the origin restraint f·exp(−|t|²/(2σ²)) in mm; 0: off (always 0 for the thesis method and
  /// the congruence criterion).
  double restraint_mm = 0;
  std::vector<Dof> free;  // optimised at each step, in pose order
  std::vector<Dof> held;  // kept at their initial values (motion.held)
};

/// The free DOFs in pose order: every DOF except motion.step, vertical and motion.held.
std::vector<Dof> FreeDofs(const MotionSpec& motion);

/// The choices `spec` makes for a run of `kind`.
ResolvedMethod ResolveMethod(const SceneSpec& spec, SearchKind kind = SearchKind::kFletcherReeves);

/// The names the JSON object and the TOML comment block use, e.g. "tracking", "v0_newton".
std::string_view StepSearchName(StepSearch s);
std::string_view PressSolveName(PressSolve p);
std::string_view VolumeMeasureName(VolumeMeasure v);
std::string_view AreaMeasureName(AreaMeasure a);
std::string_view EnergyModelName(EnergyModel e);
std::string_view ObjectiveName(Objective o);

/// The resolved method as one JSON object (run.json's "method"; keys as in ResolvedMethod, DOFs by name).
std::string MethodJson(const ResolvedMethod& method);
/// The same as a block of TOML comments (`jointsynth scene --print`): "# resolved method:" and one
/// "#   key = value" line per choice, so that the printed scene still reads back to the same scene.
std::string MethodTomlComment(const ResolvedMethod& method);

}  // namespace jointsynth
