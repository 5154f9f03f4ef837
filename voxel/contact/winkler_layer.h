#pragma once
// The congruence criterion's contact measure: both cartilages as one Winkler elastic layer
// (Conconi & Parenti-Castelli, "A sound and efficient measure of joint congruence", Proc IMechE H
// 2014), between the fixed body's signed distance field s (negative inside) and the moving body's
// surface samples (voxel/contact/surface_samples.h).
//
// At sample i (point x_i, area a_i) the layer of total thickness h is compressed by
//   p_i = max(0, h − s(x_i))                      (mm; s measured from the fixed bone's surface)
// and the elastic energy per unit foundation stiffness k is
//   U = ½ Σ a_i p_i²                              (mm⁴; times k in N/mm³ it is N·mm).
// Pressure k·p_i acts on the moving body along ∇s (out of the fixed body), so per unit stiffness
//   force  F = Σ a_i p_i ∇s_i                     (mm³)
//   moment M = Σ a_i p_i (x_i − c) × ∇s_i          (mm⁴, about the point c)
// and moving the body by a translation v and a rotation ω about c changes U by −F·v − M·ω.
//
// Along the load direction d (unit: the way the load pushes the moving body, into the fixed one),
// with τ the translation along d:
//   ∂U/∂τ   = −F·d                                              (the load the layer carries, mm³)
//   ∂²U/∂τ² = Σ a_i [ [p_i > 0] (∇s_i·d)² − p_i dᵀH_i d ]        (mm²; H_i the Hessian of s)
// and the mixed second derivative with the body's motion, for the implicit derivative of the load
// solve (sim/search/load_solve.h), is that of the vectors v_i = a_i [ [p_i > 0](∇s_i·d)∇s_i − p_i H_i d ]:
//   ∂²U/∂τ∂v = Σ v_i,   ∂²U/∂τ∂ω = Σ (x_i − c) × v_i.
// U is C¹ in the pose (p² has a continuous derivative at p = 0) as long as s is, which is why the
// field's interpolant must be C¹ (voxel/distance/signed_distance_field.h).
//
// Frames: the field and every output vector are in the fixed body's frame F; the samples are in the
// moving body's grid frame M, placed by X_FM. Culling: a brick mask over the moving body's bricks
// (bridge/collision/broad_phase.h) skips samples that cannot reach the layer; the sums run brick by
// brick in brick order (on a WorkerTeam: per-brick partial sums added in brick order), so the result
// is bitwise the same whatever the team's size and whatever bricks the mask keeps beyond those that
// contribute.

#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "voxel/base/parallel.h"
#include "voxel/contact/surface_samples.h"

namespace jointsynth {

/// The value, gradient and Hessian of a signed distance field at a point (its own frame, mm).
struct DistanceSample {
  double distance_mm = 0;
  Eigen::Vector3d gradient_F = Eigen::Vector3d::Zero();
  Eigen::Matrix3d hessian_F = Eigen::Matrix3d::Zero();  // filled only when asked for
  bool in_band = false;  // false: beyond the field's band, where distance_mm is a clamped bound
};

/// What the layer reads: a signed distance function s (negative inside), C¹ with a Hessian.
class DistanceField {
 public:
  virtual ~DistanceField() = default;
  /// s at p_F; gradient always, Hessian when want_hessian.
  virtual DistanceSample Evaluate(const Eigen::Vector3d& p_F_mm, bool want_hessian) const = 0;
  /// s at p_F alone. Beyond the band: a value ≤ the true distance outside and ≥ it inside (clamped).
  virtual double Distance_mm(const Eigen::Vector3d& p_F_mm) const = 0;
  /// The band where s is exact: [−band_inside_mm, band_outside_mm].
  virtual double band_inside_mm() const = 0;
  virtual double band_outside_mm() const = 0;
};

/// One sample near the layer, for the load solve's local model along d (sim/search/load_solve.h).
struct LayerSampleAlong {
  double area_mm2 = 0;
  double distance_mm = 0;    // s
  double slope = 0;          // ∇s·d (negative where pressing along d closes the gap)
  double curvature_mm = 0;   // dᵀHd, 1/mm
};

struct WinklerQuery {
  Eigen::Isometry3d X_FM = Eigen::Isometry3d::Identity();
  Eigen::Vector3d origin_F_mm = Eigen::Vector3d::Zero();  // c, the moment's reference point
  Eigen::Vector3d load_direction_F = Eigen::Vector3d::Zero();  // d, unit
  /// Brick mask over the moving body's bricks (1 = visit); empty = every brick.
  const std::vector<uint8_t>* moving_brick_mask = nullptr;
  /// The second derivatives along d (load_slope_*) and the Hessian they need.
  bool want_second = true;
  /// ≥ 0: collect into *along every sample with s < h + along_reach_mm (the load solve's model).
  double along_reach_mm = -1;
  std::vector<LayerSampleAlong>* along = nullptr;
  WorkerTeam* team = nullptr;
};

struct WinklerResult {
  double energy_mm4 = 0;                                   // U
  Eigen::Vector3d force_F_mm3 = Eigen::Vector3d::Zero();   // F
  Eigen::Vector3d moment_F_mm4 = Eigen::Vector3d::Zero();  // M about the query's origin
  double load_mm3 = 0;                                     // ∂U/∂τ = −F·d
  double load_slope_mm2 = 0;                               // ∂²U/∂τ²
  Eigen::Vector3d load_slope_force_F_mm2 = Eigen::Vector3d::Zero();   // Σ v_i
  Eigen::Vector3d load_slope_moment_F_mm3 = Eigen::Vector3d::Zero();  // Σ (x_i − c) × v_i
  double contact_area_mm2 = 0;                             // Σ a_i over p_i > 0
  double penetration_area_mm3 = 0;                         // Σ a_i p_i (mean penetration = this / area)
  double peak_penetration_mm = 0;                          // max p_i
  /// The smallest s over the visited samples (+inf when none was visited): the layer is first touched
  /// where this equals h.
  double min_distance_mm = std::numeric_limits<double>::infinity();
  int64_t samples_visited = 0, samples_in_contact = 0;
  /// Some sample lies deeper inside the fixed body than the field's band: the measures there use a
  /// clamped distance and are not to be trusted (the evaluator reports the pose infeasible).
  bool below_band = false;
};

/// The layer of thickness thickness_mm > 0 at the query's pose.
WinklerResult EvaluateWinklerLayer(const DistanceField& field, const SurfaceSamples& samples,
                                   double thickness_mm, const WinklerQuery& query);

}  // namespace jointsynth
