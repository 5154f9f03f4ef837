#pragma once
// Resolving the volume constraint (docs/method.md#volume-constraint, thesis §4.3.2 Figures 22–23): the vertical component
// of the pose is not optimised but solved so that the kernel overlap V(y) equals V0.
//
// The search, along the motion frame's vertical axis:
//  1. Start at y_start. If V(y_start) > 0, back off against `step_mm` until V = 0 (within
//     maximum_mm of the start), so that the contact boundary and V0 both lie ahead. With
//     noncontact_fraction ε > 0 the back-off stops once V < ε·V0 (only that level and V0 need to
//     lie ahead; a smoothed field's long tail need not clear).
//  2. Step by `step_mm` (signed; negative compresses downwards) until V ≥ V0, within maximum_mm of
//     where the stepping began. This brackets V0: V(y_lo) < V0 ≤ V(y_hi).
//  3. y_contact: refine the bracket by regula falsi with the Illinois safeguard until successive
//     estimates differ by less than accuracy_mm, or |V − V0| ≤ 1e-9·V0 (with volume_tolerance τ > 0:
//     until |V − V0| ≤ τ·V0).
//  4. y_noncontact: bisection between the last V = 0 and the first V > 0 position met, until the
//     interval is below accuracy_mm; y_noncontact is its V > 0 end (the first contact known).
//     With noncontact_fraction ε > 0 (jointsynth's robust method, docs/method.md#anti-aliased-measures: "D from a small
//     volume level rather than the very first contact"), y_noncontact is instead where V = ε·V0,
//     refined like y_contact: the first touch is set by a single voxel pair and jumps with sub-voxel
//     motion, a small volume level does not.
//  5. D = |y_contact − y_noncontact|.
// Infeasible (a result, never an exception or NaN): the overlap does not clear while backing off, the
// bodies never touch, or V0 is not reached, within maximum_mm.

#include <functional>
#include <string>

namespace jointsynth {

/// The most steps the V0 search takes over maximum_mm (a larger maximum_mm / |step_mm| is refused:
/// the scene reader rejects it, and SolveVolumeConstraint returns an infeasible result for it).
inline constexpr int kMaxVolumeSearchSteps = 1000000;

struct VolumeConstraintOptions {
  double v0_mm3 = 1.0;       // > 0
  double step_mm = -0.5;     // signed, ≠ 0
  double maximum_mm = 20.0;  // > 0
  double accuracy_mm = 0.005;  // > 0
  double noncontact_fraction = 0;  // 0: the thesis's first touch; in (0, 1): the level ε·V0
  /// 0: the refinements (steps 3, 4') stop on accuracy_mm (the thesis). > 0: they stop when
  /// |V − level| ≤ volume_tolerance·level instead, so that y_contact and y_noncontact, hence D and f,
  /// are smooth functions of the pose to that tolerance (a smooth V converges in a few steps).
  double volume_tolerance = 0;
};

struct VolumeConstraintResult {
  bool feasible = false;
  std::string reason;             // why infeasible; empty when feasible
  double y_contact_mm = 0;        // where V = V0 (within accuracy); meaningful only when feasible
  double y_noncontact_mm = 0;     // the first-touch boundary
  double D_mm = 0;                // |y_contact − y_noncontact|
  double volume_mm3 = 0;          // V(y_contact)
  int evaluations = 0;            // calls of V
};

/// volume(y) is the kernel overlap with the moving body's vertical pose component set to y (mm).
/// It must be ≥ 0 and non-decreasing along sign(step_mm).
VolumeConstraintResult SolveVolumeConstraint(const std::function<double(double)>& volume,
                                             double y_start_mm, const VolumeConstraintOptions& options);

/// V and dV/dy at one y (the robust overlap returns both from the same samples).
struct VolumeSample {
  double volume_mm3 = 0;
  double slope_mm2 = 0;  // dV/dy, mm³ per mm of y (signed like y)
};

/// The robust method's V0 search: the same two levels as SolveVolumeConstraint with
/// noncontact_fraction ε > 0 and volume_tolerance τ > 0 (both demanded), to the same stopping rule
/// |V − level| ≤ τ·level, found by safeguarded Newton steps on the slope instead of stepping:
///  1. y_contact: Newton from y_start (usually a neighbouring evaluation's solved y, a fraction of a
///     voxel away). Where the slope is 0 (no contact), step by |step_mm| towards the level, or jump
///     by clear_travel(y) when given: a travel along the press direction over which V stays 0
///     (Bullet's brick sweep, bridge/collision/bullet_scene.h). Before a bracket exists a Newton step
///     ahead (towards more overlap) is at most 4·|step_mm|, since a thin slope at first touch would
///     send it far past the level; a step backing off (V above the level) is taken whole, since a
///     non-decreasing V either stays above the level where it lands or brackets it. Once the level
///     is bracketed, a step leaving the bracket becomes regula falsi within it. Every step stays
///     within maximum_mm of y_start.
///  2. y_noncontact (V = ε·V0): from y_contact, the estimate of a quadratic V = a·s² through V0 with
///     the slope there (Δ = 2·V0/slope·(1 − √ε)), taken whole, then the same safeguarded Newton.
/// Every point evaluated brackets both levels (V non-decreasing along the press direction).
/// Infeasible as SolveVolumeConstraint: the overlap does not clear backing off maximum_mm, or the
/// bodies never touch / V0 is not reached within maximum_mm (travel measured from y_start).
VolumeConstraintResult SolveVolumeConstraintNewton(const std::function<VolumeSample(double)>& volume,
                                                   double y_start_mm, const VolumeConstraintOptions& options,
                                                   const std::function<double(double)>& clear_travel = {});

}  // namespace jointsynth
