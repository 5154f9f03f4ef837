#pragma once
// The step loop (docs/method.md#step-loop, thesis §4.2.1 Figure 20) and the exhaustive baseline (§5.1).
//
// One DOF (motion.step) is stepped from `from` to `to` by `by` (inclusive, to within half a step).
// Which of the searches below runs, and whether steps are predicted linearly or led in, is
// ResolveMethod's choice (sim/search/method.h: StepSearch, linear_prediction, lead_in).
// At each step the free DOFs (all but the stepped DOF and vertical) are optimised to maximise f,
// every evaluation solving y for V0 first:
//  - Fletcher–Reeves (sim/search/fletcher_reeves.h), warm-started from the previous step's solution (the
//    first step starts at motion.initial); the V0 search of a step starts at the previous step's y;
//  - with [optimizer] tracking (the robust method, docs/method.md#tracking): predict the step's pose by
//    linear extrapolation of the previous two steps (free DOFs and y), evaluate a capture cross of
//    capture_samples points along each free DOF spanning ±capture_scale·gradient_step around the
//    prediction (one parallel batch), polish the best point with Fletcher–Reeves within twice that
//    region (a trust region: the path is continuous), and keep the prediction if it
//    is better than the result (never worse than the prediction). `decision` records which won; a
//    polish that ends infeasible leaves the cross's best and says so (stop_reason kPolishFailed).
//    When the first stepped value is far from the stepped DOF's initial value, the tracker first
//    walks there from the initial (scanned) pose by |by| (a lead-in that is not part of the path);
//  - the congruence criterion (CongruenceSpec) steps outward from the scanned pose: the step nearest
//    the stepped DOF's initial value first, then the steps towards `from` one after another, then
//    those towards `to`, each predicted linearly from the steps before it on its side and polished by
//    Fletcher–Reeves on U's total derivative (no capture cross: U is smooth in the pose). So a step's
//    pose does not depend on where the range starts, only on its distance from the scan; path.csv
//    still lists the steps in stepped order;
//  - or the exhaustive baseline: every free DOF sampled on [min, max] × samples ([exhaustive]; a DOF
//    without a range is held at its initial value), keeping the best f (the first in sample order
//    on ties). Its stop_reason is kGrid.
// A step where nothing is feasible is recorded as infeasible with empty measures, and the loop goes on.
//
// Evaluations within a step are independent and run on `threads` workers, each with its own
// ContactEvaluator; results do not depend on the thread count.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/search/contact_evaluator.h"

namespace jointsynth {

/// Why a step's search stopped. Text only where files are written (sim/run/run_files.h: StepStopName).
enum class StepStop {
  kConverged,          // Fletcher–Reeves: |∇f| below gradient_tol
  kMaxIterations,      // Fletcher–Reeves: max_iterations line searches
  kLineSearchStalled,  // Fletcher–Reeves: a line search (after a restart) found nothing better
  kInfeasible,         // nothing feasible at this step: empty measures
  kGrid,               // the exhaustive search (it always evaluates its whole grid)
  kPolishFailed,       // tracking: the polish ended infeasible; the step keeps the capture cross's best
};

/// How the step's pose was chosen. Text only where files are written (StepDecisionName).
enum class StepDecision {
  kWarmStart,  // thesis FR from the previous step's pose
  kPolished,   // tracking: FR improved on the capture cross's best
  kCapture,    // tracking: the cross's best (FR found nothing better, or failed)
  kPredicted,  // tracking: the prediction itself
  kGrid,       // exhaustive
  kNone,       // infeasible
};

struct StepRecord {
  double step_value = 0;   // the stepped DOF's value, internal units (mm or rad)
  PoseMeasures measures;   // the best pose (y solved) and its V, D, A, f; measures.feasible
  int iterations = 0;      // Fletcher–Reeves line searches (0 for the exhaustive search)
  int evaluations = 0;     // V0-solved contact evaluations this step
  int64_t overlap_evaluations = 0;  // overlap calls of all their V0 searches (not saved in path.csv)
  int64_t layer_passes = 0;  // congruence: exact layer passes of all their load solves (not saved either)
  int64_t full_layer_passes = 0;  // of them, the full ones (PoseMeasures::full_layer_passes)
  StepStop stop_reason = StepStop::kInfeasible;
  StepDecision decision = StepDecision::kNone;
  double seconds = 0;      // wall time of this step
  /// What this step's evaluations clamped, rejected or could not compute (voxel/base/warnings.h);
  /// the lead-in's steps keep their own (they are not part of the path).
  WarningCounts warnings;
  /// Tracking only: f at the step's prediction (nullopt when the prediction was infeasible, or for
  /// the other searches). The tracker never returns a step with measures.f below it.
  std::optional<double> predicted_f;
};

/// Evaluates batches of poses on a fixed set of workers, one ContactEvaluator each.
class EvaluatorPool {
 public:
  EvaluatorPool(const ContactModel& model, int threads, const EvaluatorOptions& options = {});
  int threads() const { return static_cast<int>(evaluators_.size()); }
  /// Evaluate(pose) for each pose (V0 solved from each pose's y); result[i] belongs to poses[i].
  std::vector<PoseMeasures> Evaluate(const std::vector<PoseVector>& poses);
  ContactEvaluator& evaluator(int worker) { return evaluators_[worker]; }
  /// ContactEvaluator::ForgetEarlierPasses on every worker's evaluator.
  void ForgetEarlierPasses() {
    for (ContactEvaluator& e : evaluators_) e.ForgetEarlierPasses();
  }
  /// Overlap calls of every V0 search this pool has run.
  int64_t overlap_evaluations() const { return overlap_evaluations_; }
  /// Exact layer passes of every load solve this pool has run (the congruence criterion).
  int64_t layer_passes() const { return layer_passes_; }
  /// Of them, the full passes (PoseMeasures::full_layer_passes: this count depends on the thread count).
  int64_t full_layer_passes() const { return full_layer_passes_; }
  /// The warnings of every worker's evaluations since the last call (a sum: thread-count independent).
  WarningCounts TakeWarnings();

 private:
  int64_t overlap_evaluations_ = 0;
  int64_t layer_passes_ = 0;
  int64_t full_layer_passes_ = 0;
  std::vector<ContactEvaluator> evaluators_;
  std::unique_ptr<WorkerTeam> team_;  // threads > 1: the workers of a batch, or of one pose's bricks and bins
};

/// The stepped values from..to by `by`, inclusive to within half a step.
std::vector<double> StepValues(const MotionSpec& motion);
/// The tracker's lead-in (tracking only): when the first stepped value is more than half a step from
/// the stepped DOF's initial value, the values initial ± k·|by| (k = 1, 2, …, towards `from`) that
/// are more than half a step short of it. Empty otherwise.
std::vector<double> LeadInValues(const MotionSpec& motion);
/// The tracker's capture cross: the prediction first, then capture_samples points along each free
/// DOF (pose order) at prediction + t·capture_scale·GradientStep, t evenly spaced on [−1, 1], leaving
/// out t = 0 (the prediction itself).
std::vector<PoseVector> CaptureCross(const SceneSpec& spec, const PoseVector& prediction);
/// The same over an explicit list of free DOFs (a range-of-motion map steps two DOFs).
std::vector<PoseVector> CaptureCross(const SceneSpec& spec, const std::vector<Dof>& free,
                                     const PoseVector& prediction);

struct PathSearchOptions {
  SearchKind kind = SearchKind::kFletcherReeves;
  int threads = 1;
  EvaluatorOptions evaluator;
  /// Called after each finished step (also for resumed ones: no), e.g. to write files and progress.
  std::function<void(const std::vector<StepRecord>& done, size_t total)> on_step;
  /// Progress within the congruence criterion's first sweep (the approach from the step nearest the
  /// scan to `from`), which becomes the path's prefix only when it is whole (one on_step after it):
  /// called after each of its steps with the sweep's steps so far, in the order computed (the step
  /// nearest the scan first), and the sweep's length. Other searches never call it. Empty: none.
  std::function<void(const std::vector<StepRecord>& sweep, size_t total)> on_sweep_step;
  /// Stop after this many *new* steps (−1: run to the end). The run can be resumed later. The
  /// congruence criterion's first sweep (from the step nearest the scan to `from`) is one unit: a
  /// smaller limit still runs it whole.
  int max_new_steps = -1;
  /// Asked before each new step (on the calling thread, after on_step of the step before): true
  /// stops the loop there, as max_new_steps does, leaving a prefix of the path that can be resumed.
  /// The outward sweep asks before each step of its first sweep back from the scan too: that sweep is
  /// the path's prefix only when whole, so a stop within it drops the sweep's steps (the path stops
  /// where it was before the sweep, and a resume computes the sweep again). Empty: never stop. The CLI connects it to SIGINT and SIGTERM, the Python
  /// module to Ctrl-C and to its progress callback.
  std::function<bool()> stop_requested;
};

/// The step loop's per-step optimiser on its own (the path calls it once per step; sim/rom calls it
/// once per node of a range-of-motion map, with two DOFs held): the DOFs in `free` are optimised from
/// `start`, every other DOF is held at start's value, and every evaluation solves y for V0 from
/// start's y. The step search is ResolveMethod(spec, kind)'s (sim/search/method.h): kTracking treats
/// `start` as the prediction (capture cross, polish within the trust region, never worse than the
/// prediction); kWarmStart warm-starts Fletcher–Reeves at `start`; kOutwardSweep polishes `start` by
/// Fletcher–Reeves on U's total derivative; kExhaustive samples the [exhaustive] ranges of the DOFs
/// in `free`. `free` must not hold vertical. step_value and seconds are left 0.
StepRecord OptimizeStep(const ContactModel& model, EvaluatorPool& pool, SearchKind kind,
                        const std::vector<Dof>& free, const PoseVector& start);

/// Runs the path from the step after `done` (a resumed run passes the steps already finished, which
/// must be a prefix of StepValues) to the end, and returns all steps.
std::vector<StepRecord> RunPathSearch(const ContactModel& model, const PathSearchOptions& options,
                                      std::vector<StepRecord> done = {});

/// The moving body's world motions of the feasible steps (for the axis fit and the renderer).
std::vector<Eigen::Isometry3d> FeasibleWorldMotions(const Scene& scene,
                                                    const std::vector<StepRecord>& steps);

}  // namespace jointsynth
