#pragma once
// ContactEvaluator: "the narrow phase at this pose". For a pose of the moving body it computes the
// kernel overlap volume (docs/method.md#overlap-volume), solves the volume constraint
// (docs/method.md#volume-constraint), and measures the contact area (docs/method.md#contact-area) and the
// criterion f (docs/method.md#criterion). The broad phase (bridge/collision/broad_phase.h: FCL brick culling)
// runs in front of every narrow-phase call unless culling is switched off; culled and unculled
// results are bitwise identical (tests/bridge).
//
// Threading: a ContactModel (sim/search/contact_model.h) is immutable and shared; each thread owns its
// own ContactEvaluator, which
// holds only that thread's data: the broad phase's mutable state, scratch buffers, a BulletScene and
// its warning counts.
//
// Placement (sim/search/placement.h): a pose is placed once, X_WM and X_FM; the V0 and load searches
// slide that placement along their press direction instead of rebuilding it from a changed pose.
// Bullet hosts the bodies (docs/method.md#broad-phase): each evaluator owns a BulletScene, and every
// placement the measures read is hosted there once (the load solve's passes host only the answer's).
// In the robust V0 search,
// wherever V = 0 Bullet sweeps the moving body's brick boxes (grown by the measures' reach) along
// the press direction against the fixed compound, and the search jumps to the first brick contact
// instead of stepping through the gap (EvaluatorOptions::bullet_sweep).

#include <memory>
#include <optional>
#include <string>

#include "sim/scene/pose.h"
#include "sim/scene/scene.h"
#include "sim/search/contact_model.h"
#include "sim/search/volume_constraint.h"
#include "voxel/support/parallel.h"
#include "voxel/base/warnings.h"

namespace jointsynth {

struct EvaluatorOptions {
  bool cull = true;  // --no-cull: the plain narrow phase, for comparison
  /// The robust V0 search starts its bracket at the first brick contact found by Bullet's convex
  /// sweep (BulletScene::FirstBrickContactAlong_mm) wherever V = 0; false: plain steps (the tests
  /// compare both).
  bool bullet_sweep = true;
};

/// The congruence criterion's measures at one pose (sim/search/load_solve.h,
/// voxel/contact/winkler_layer.h), at the load's balance; per unit foundation stiffness k.
struct CongruenceMeasures {
  double energy_mm4 = 0;          // U + the lateral spring: what the step search minimises
  double elastic_energy_mm4 = 0;  // U = ½ Σ a p²
  double spring_energy_mm4 = 0;   // ½·κ·(W/k)·|t⊥|²
  double contact_area_mm2 = 0;    // Σ a over the samples inside the layer
  double mean_penetration_mm = 0; // Σ a p / Σ a over them
  double peak_penetration_mm = 0;
  double load_residual_mm3 = 0;   // F − W/k at the balance
  double approach_mm = 0;         // along the load, from first touch of the layer to the balance
  double load_travel_mm = 0;      // τ: how far the load solve moved the given pose along the load
  int layer_evaluations = 0;      // exact layer passes of the load solve
  /// d(energy_mm4)/d(pose) (mm⁴ per mm or per rad), the total derivative: the balance τ*(pose) moves
  /// with the pose, dU/dq = ∂U/∂q + (∂U/∂τ)·(∂τ*/∂q), ∂τ*/∂q = −(∂²U/∂τ∂q)/(∂²U/∂τ²).
  PoseVector gradient = PoseVector::Zero();
  /// ∂τ*/∂q (mm per mm or per rad): how the balance along the load moves with the given pose; a search
  /// uses it to start a nearby pose's load solve close to that pose's balance.
  PoseVector balance_gradient = PoseVector::Zero();
};

/// The measures at one pose. When !feasible, only `reason` (and the pose as given) mean anything;
/// writers print them as null/empty, never as NaN.
struct PoseMeasures {
  bool feasible = false;
  std::string reason;
  PoseVector pose = PoseVector::Zero();  // y = y_contact when solved
  double y_contact_mm = 0, y_noncontact_mm = 0;
  double D_mm = 0, volume_mm3 = 0, area_mm2 = 0, f = 0;
  /// What the step search maximises: f (Hamilton's criterion, or the contact area), or −energy_mm4
  /// (the congruence criterion, which minimises the layer's energy).
  double objective = 0;
  std::optional<CongruenceMeasures> congruence;  // the congruence criterion only (V, D, A, f are 0)
  int overlap_evaluations = 0;           // kernel-overlap calls made by the V0 search
  int bullet_sweeps = 0;                 // Bullet brick sweeps made by the V0 search
  int layer_passes = 0;                  // exact layer passes of the load solve, feasible or not (congruence)
  /// Of them, the full passes: the others read only the candidates of an earlier pass of the same
  /// evaluator (WinklerCandidates), which give the same bits. This count alone depends on what the
  /// evaluator evaluated before, and so on the thread count.
  int full_layer_passes = 0;
};

/// The criterion's value as reported: f (Hamilton's A/D, or A) or the congruence criterion's layer
/// energy U (mm⁴, lower is better). Pre: m.feasible.
inline double ReportedCriterion(const PoseMeasures& m) { return m.congruence ? m.congruence->energy_mm4 : m.f; }

class ContactEvaluator {
 public:
  ContactEvaluator(const ContactModel& model, const EvaluatorOptions& options = {});
  ~ContactEvaluator();
  ContactEvaluator(ContactEvaluator&&) noexcept;
  ContactEvaluator& operator=(ContactEvaluator&&) = delete;

  /// Kernel overlap at exactly `pose` (method.volume; VolumeMeasure::kNone, the congruence
  /// criterion's, gives the one-sample thesis kernel's overlap).
  double Overlap_mm3(const PoseVector& pose);
  /// Contact area at exactly `pose` (over the body chosen by motion.area_over), by method.area
  /// (thesis voxel sets, or the smooth robust measure). Pre: not AreaMeasure::kLayer (the congruence
  /// criterion's area is PoseMeasures::congruence's).
  double Area_mm2(const PoseVector& pose);
  /// Measures at exactly `pose`; D and f are undefined (feasible = true only means V > 0 here;
  /// `f` is then A, `D_mm` 0).
  /// Pre: method.press is not kLoad (the congruence criterion's translation along the load is always solved).
  PoseMeasures EvaluateAtFixedY(const PoseVector& pose);
  /// Solves y for V0 starting from pose[1] (docs/method.md#volume-constraint), then measures A, D and f. Counts a D-floor
  /// clamp (D < the V0 search's accuracy) and non-finite measures (the pose is then infeasible) in
  /// warnings(). While it runs, an internal error (JOINTSYNTH_DEMAND) prints the pose and scene hash.
  PoseMeasures Evaluate(const PoseVector& pose);
  /// Helper threads for the smooth overlap's brick loop (nullptr: none). Results are bitwise the
  /// same with or without; the pool lends its team for a batch of one pose.
  void set_team(WorkerTeam* team);
  /// Forgets the candidates of its earlier layer passes (the congruence criterion), so that the next
  /// evaluation starts with a full pass, as a fresh evaluator's does: for timing a cold evaluation.
  /// No result depends on it.
  void ForgetEarlierPasses();

  /// Warnings counted by the evaluations since the last TakeWarnings().
  const WarningCounts& warnings() const;
  WarningCounts TakeWarnings();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jointsynth
