#pragma once
// ContactEvaluator: "the narrow phase at this pose". For a pose of the moving body it computes the
// kernel overlap volume (docs/method.md#overlap-volume), solves the volume constraint
// (docs/method.md#volume-constraint), and measures the contact area (docs/method.md#contact-area) and the
// criterion f (docs/method.md#criterion). The broad phase (bridge/collision/broad_phase.h: FCL brick culling)
// runs in front of every narrow-phase call unless culling is switched off; culled and unculled
// results are bitwise identical (tests/bridge).
//
// Threading: a ContactModel is immutable and shared; each thread owns its own ContactEvaluator
// (which holds the broad phase's mutable state and scratch buffers, and a BulletScene).
//
// Bullet hosts the bodies (docs/method.md#broad-phase): each evaluator owns a BulletScene; every measure
// places the moving body there first and reads its world pose back from it. In the robust V0 search,
// wherever V = 0 Bullet sweeps the moving body's brick boxes (grown by the measures' reach) along
// the press direction against the fixed compound, and the search jumps to the first brick contact
// instead of stepping through the gap (EvaluatorOptions::bullet_sweep).

#include <memory>
#include <optional>
#include <string>

#include "sim/scene/pose.h"
#include "sim/scene/scene.h"
#include "sim/search/volume_constraint.h"
#include "voxel/support/parallel.h"
#include "voxel/contact/contact_area.h"
#include "voxel/contact/overlap_volume.h"
#include "voxel/contact/smooth_contact_area.h"
#include "voxel/base/warnings.h"
#include "voxel/contact/smooth_overlap_volume.h"

namespace jointsynth {

/// The thesis contact-area options of a scene (iso, field distance, perimeter), whatever its area
/// model: the render and export surfaces (sim/run/body_surfaces.h) use them for both methods.
ContactAreaOptions ThesisAreaOptions(const SceneSpec& spec);

/// What the measures need beyond the Scene, computed once per scene.
struct ContactModel {
  /// The per-scene work (blurs, sub-samples, flags, surfaces) on `threads` workers; the model is
  /// bitwise the same whatever the count.
  explicit ContactModel(const Scene& scene, int threads = 1);
  const Scene& scene;
  ContactAreaOptions area_options;
  ContactSurface surface;                // thesis area model: over the body chosen by motion.area_over
  SmoothContactSurface smooth_surface;   // smooth area model (the robust method)
  OverlapOptions overlap_options;
  SmoothOverlap smooth_overlap;          // smooth volume model (the robust method)
  VolumeConstraintOptions volume_options;
  double reach_vox = 1;                  // what the broad phase must keep: the measures' reach
  /// The robust V0 search (SolveVolumeConstraintNewton): the smooth volume model with a volume
  /// tolerance and a non-contact fraction (the robust method). The thesis keeps SolveVolumeConstraint.
  bool newton_v0 = false;
  /// FNV-1a of the resolved scene text (PrintSceneToml): names the scene in internal-error reports.
  uint64_t scene_hash = 0;
};

struct EvaluatorOptions {
  bool cull = true;  // --no-cull: the plain narrow phase, for comparison
  /// The robust V0 search starts its bracket at the first brick contact found by Bullet's convex
  /// sweep (BulletScene::FirstBrickContactAlong_mm) wherever V = 0; false: plain steps (the tests
  /// compare both).
  bool bullet_sweep = true;
};

/// The measures at one pose. When !feasible, only `reason` (and the pose as given) mean anything;
/// writers print them as null/empty, never as NaN.
struct PoseMeasures {
  bool feasible = false;
  std::string reason;
  PoseVector pose = PoseVector::Zero();  // y = y_contact when solved
  double y_contact_mm = 0, y_noncontact_mm = 0;
  double D_mm = 0, volume_mm3 = 0, area_mm2 = 0, f = 0;
  int overlap_evaluations = 0;           // kernel-overlap calls made by the V0 search
  int bullet_sweeps = 0;                 // Bullet brick sweeps made by the V0 search
};

class ContactEvaluator {
 public:
  ContactEvaluator(const ContactModel& model, const EvaluatorOptions& options = {});
  ~ContactEvaluator();
  ContactEvaluator(ContactEvaluator&&) noexcept;
  ContactEvaluator& operator=(ContactEvaluator&&) = delete;

  /// Kernel overlap at exactly `pose`.
  double Overlap_mm3(const PoseVector& pose);
  /// Contact area at exactly `pose` (over the body chosen by motion.area_over), by the scene's
  /// area model (thesis voxel sets, or the smooth robust measure).
  double Area_mm2(const PoseVector& pose);
  /// Measures at exactly `pose`; D and f are undefined (feasible = true only means V > 0 here;
  /// `f` is then A, `D_mm` 0).
  PoseMeasures EvaluateAtFixedY(const PoseVector& pose);
  /// Solves y for V0 starting from pose[1] (docs/method.md#volume-constraint), then measures A, D and f. Counts a D-floor
  /// clamp (D < the V0 search's accuracy) and non-finite measures (the pose is then infeasible) in
  /// warnings(). While it runs, an internal error (JOINTSYNTH_DEMAND) prints the pose and scene hash.
  PoseMeasures Evaluate(const PoseVector& pose);
  /// Helper threads for the smooth overlap's brick loop (nullptr: none). Results are bitwise the
  /// same with or without; the pool lends its team for a batch of one pose.
  void set_team(WorkerTeam* team);

  /// Warnings counted by the evaluations since the last TakeWarnings().
  const WarningCounts& warnings() const;
  WarningCounts TakeWarnings();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jointsynth
