#pragma once
// ContactModel: what the measures need beyond the Scene, computed once per scene and shared,
// immutable, by every thread's ContactEvaluator (sim/search/contact_evaluator.h): the resolved method
// (sim/search/method.h) and the data of the measures it names (blurs, sub-samples, surfaces, the load
// solve's options).

#include <cstdint>

#include "sim/scene/scene.h"
#include "sim/search/load_solve.h"
#include "sim/search/method.h"
#include "sim/search/volume_constraint.h"
#include "voxel/contact/contact_area.h"
#include "voxel/contact/overlap_volume.h"
#include "voxel/contact/smooth_contact_area.h"
#include "voxel/contact/smooth_overlap_volume.h"

namespace jointsynth {

/// The load solve's model (sim/search/load_solve.h) collects the samples within this distance beyond
/// the layer (mm): a warm-started solve moves the body by a fraction of it. The broad phase keeps them.
inline constexpr double kAlongReachMm = 1.0;

/// The thesis contact-area options of a scene (iso, field distance, perimeter), whatever its area
/// model: the render and export surfaces (sim/run/body_surfaces.h) use them for both methods.
ContactAreaOptions ThesisAreaOptions(const SceneSpec& spec);

/// What the measures need beyond the Scene, computed once per scene. Every choice of what to measure
/// and how is read from `method` (ResolveMethod of the scene); the members below are the data of the
/// measures it names, and stay empty for those it does not.
struct ContactModel {
  /// The per-scene work (blurs, sub-samples, flags, surfaces) on `threads` workers; the model is
  /// bitwise the same whatever the count.
  explicit ContactModel(const Scene& scene, int threads = 1);
  const Scene& scene;
  /// ResolveMethod(scene.spec): the press solve, the volume, area and energy models, the objective
  /// and the restraint (sim/search/method.h). press_v0.h sets press to kV0Stepping for first touch.
  ResolvedMethod method;
  ContactAreaOptions area_options;
  ContactSurface surface;                // area kThesisVoxelSets: over the body chosen by motion.area_over
  SmoothContactSurface smooth_surface;   // area kSmooth
  OverlapOptions overlap_options;        // volume kThesisKernel (defaults with kNone)
  SmoothOverlap smooth_overlap;          // volume kSmooth
  VolumeConstraintOptions volume_options;
  double reach_vox = 1;                  // what the broad phase must keep: the measures' reach
  /// FNV-1a of the resolved scene text (PrintSceneToml): names the scene in internal-error reports.
  uint64_t scene_hash = 0;
  /// press kLoad (the congruence criterion, scene.congruence set): the load solve's options (W/k, h,
  /// the bracket) and the lateral spring κ (per mm).
  LoadSolveOptions load_options;
  double lateral_stiffness = 0;
};

}  // namespace jointsynth
