#pragma once
// The congruence criterion's contact measure: both cartilages as one Winkler elastic layer
// (Conconi & Parenti-Castelli, "A sound and efficient measure of joint congruence", Proc IMechE H
// 2014), between the fixed body's signed distance field s (negative inside) and the moving body's
// surface samples (voxel/contact/surface_samples.h).
//
// At sample i (point x_i, area a_i) the layer of total thickness h is compressed by
//   p_i = max(0, h − s(x_i))                      (mm; s measured from the fixed bone's surface)
// and the elastic energy per unit foundation stiffness k is
//   U = Σ a_i e(p_i)                              (mm⁴; times k in N/mm³ it is N·mm)
// with the Winkler energy density e(p) = ½p² (pressure k·e'(p) = k·p), given a soft onset over the
// first ε = onset_mm of compression (WinklerLayer below): e″ rises linearly from 0 to 1 over p ∈ [0, ε],
//   e(p) = p³/(6ε) for p < ε,   e(p) = ½p² − ½εp + ε²/6 beyond,
// so that beyond ε the layer is the Winkler layer of thickness h − ε/2. Why: with e = ½p² the load
// F = ∂U/∂τ is only C⁰ in the pose — each discrete sample that enters the layer switches on its
// stiffness at once — so the load solve's balance τ*(q), and with it the total derivative of U at the
// load, jump at every entry (measured on Norm_01: the total derivative changed by 30–60% within
// 10⁻⁵ rad). With the onset e is C², F is C¹ and U at the load is C¹ in the pose. ε = 0 is the
// plain Winkler layer (the analytic tests).
// Pressure k·e'(p_i) acts on the moving body along ∇s (out of the fixed body), so per unit stiffness
//   force  F = Σ a_i e'(p_i) ∇s_i                 (mm³)
//   moment M = Σ a_i e'(p_i) (x_i − c) × ∇s_i      (mm⁴, about the point c)
// and moving the body by a translation v and a rotation ω about c changes U by −F·v − M·ω.
//
// Along the load direction d (unit: the way the load pushes the moving body, into the fixed one),
// with τ the translation along d:
//   ∂U/∂τ   = −F·d                                              (the load the layer carries, mm³)
//   ∂²U/∂τ² = Σ a_i [ e″(p_i) (∇s_i·d)² − e'(p_i) dᵀH_i d ]       (mm²; H_i the Hessian of s)
// and the mixed second derivative with the body's motion, for the implicit derivative of the load
// solve (sim/search/load_solve.h), is that of the vectors v_i = a_i [ e″(p_i)(∇s_i·d)∇s_i − e'(p_i) H_i d ]:
//   ∂²U/∂τ∂v = Σ v_i,   ∂²U/∂τ∂ω = Σ (x_i − c) × v_i.
// U is C¹ in the pose when s is C¹ (voxel/distance/signed_distance_field.h); the field's Hessian,
// exact for its tricubic interpolant, jumps across lattice cells, which leaves the load's derivative
// with jumps far smaller than the entry jumps the onset removes.
//
// Frames: the field and every output vector are in the fixed body's frame F; the samples are in the
// moving body's grid frame M, placed by X_FM. Culling, in two stages, neither of which changes a
// result: a brick mask over the moving body's bricks (bridge/collision/broad_phase.h) skips samples
// that cannot reach the layer, and within a visited brick a sample whose field lower bound
// (DistanceField::DistanceLowerBound_mm: one stored float per lattice cell) already puts it beyond
// h + along_reach_mm is not interpolated (on Norm_01, 5,000 of the 7,400 visited at the scanned
// pose, six in seven over a path). Such samples add nothing to any sum; the smallest gap is exact all
// the same (when no interpolated sample is nearer than a skipped sample's bound, those samples are
// interpolated afterwards). A third stage serves later passes at nearby placements (the load solve's
// slides along d, a line search's close trials): a full pass records the samples that can come near
// the layer while no sample moves far (WinklerCandidates), and a pass over those alone gives the
// same bits. The sums run brick by brick
// in brick order (on a WorkerTeam: per-brick partial sums, the bricks handed out in runs of
// consecutive ones, added in brick order), so the result is bitwise the same whatever the team's size
// and whatever bricks the mask keeps beyond those that contribute.

#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "voxel/support/parallel.h"
#include "voxel/contact/surface_samples.h"
#include "voxel/distance/signed_distance_field.h"  // DistanceSample

namespace jointsynth {

/// What the layer reads: a signed distance function s (negative inside), C¹ with a Hessian; the fixed
/// body's SignedDistanceField (voxel/contact/signed_distance_field_view.h), or an analytic field.
class DistanceField {
 public:
  virtual ~DistanceField() = default;
  /// s at p_F; gradient always, Hessian when want_hessian.
  virtual DistanceSample Evaluate(const Eigen::Vector3d& p_F_mm, bool want_hessian) const = 0;
  /// s at p_F alone. Beyond the band: a value ≤ the true distance outside and ≥ it inside (clamped).
  virtual double Distance_mm(const Eigen::Vector3d& p_F_mm) const = 0;
  /// A cheap lower bound of Distance_mm(p_F) (a field may bound a neighbourhood of p_F at once);
  /// by default Distance_mm itself.
  virtual double DistanceLowerBound_mm(const Eigen::Vector3d& p_F_mm) const { return Distance_mm(p_F_mm); }
  /// A bound L on |∇s| over the whole field (s changes by at most L·|Δp|), for culling a later pass
  /// by how far the samples have moved (WinklerCandidates); +inf, the default, disables that culling.
  virtual double GradientBound() const { return std::numeric_limits<double>::infinity(); }
  /// The band where s is exact: [−band_inside_mm, band_outside_mm].
  virtual double band_inside_mm() const = 0;
  virtual double band_outside_mm() const = 0;
};

/// The layer: its total thickness h (unless the samples carry their own, SurfaceSamples::
/// layer_thickness_mm: the layer that fills the scanned joint space) and the soft onset ε (the header).
/// Pre: thickness_mm > 0, 0 ≤ onset_mm < thickness_mm.
struct WinklerLayer {
  double thickness_mm = 1.5;
  double onset_mm = 0.1;
  /// e(p), e'(p) and e″(p) for the compression p (mm); all 0 for p ≤ 0.
  double Energy(double p) const {
    if (!(p > 0)) return 0;
    if (p < onset_mm) return p * p * p / (6 * onset_mm);
    return 0.5 * p * p - 0.5 * onset_mm * p + onset_mm * onset_mm / 6;
  }
  double Pressure(double p) const {
    if (!(p > 0)) return 0;
    if (p < onset_mm) return p * p / (2 * onset_mm);
    return p - 0.5 * onset_mm;
  }
  double Stiffness(double p) const {
    if (!(p > 0)) return 0;
    return p < onset_mm ? p / onset_mm : 1.0;
  }
};

/// One sample near the layer, for the load solve's local model along d (sim/search/load_solve.h).
struct LayerSampleAlong {
  double area_mm2 = 0;
  double thickness_mm = 0;   // the layer's thickness at this sample
  double distance_mm = 0;    // s
  double slope = 0;          // ∇s·d (negative where pressing along d closes the gap)
  double curvature_mm = 0;   // dᵀHd, 1/mm
};

/// The samples a later pass at a nearby placement needs: a full pass records every sample whose
/// distance s, or its cell bound when s was not read, lay below h + along_reach_mm + margin_mm, with
/// that value less h. With no sample moved farther than t since (WinklerQuery::candidates_travel_mm:
/// the caller's bound over every sample, for a slide along d or any rigid motion), a sample's s has
/// fallen by at most L·t (L = DistanceField::GradientBound()), so while L·t ≤ margin_mm
/// no other sample can have come within h + along_reach_mm: a pass that reads only these (those whose
/// recorded value less L·t is still below along_reach_mm) gives bitwise the full pass's sums, model
/// samples and counts of contact — the samples it leaves out contribute nothing in the full pass
/// either, and it adds the rest brick by brick in the same order. It is used only while 2·L·t ≤
/// margin_mm: the other half of the margin covers the small steps a clamped field may take where its
/// band ends (voxel/distance/signed_distance_field.h). Its smallest gap is the full pass's
/// when it is below along_reach_mm (the nearest sample is then a candidate); otherwise it is not to be
/// used (the caller makes a full pass). samples_visited counts the candidates it examined.
struct WinklerCandidates {
  double margin_mm = 0.5;
  std::vector<int32_t> index;        // the samples, ascending
  std::vector<double> floor_mm;      // each one's recorded s − h (or cell bound − h)
  std::vector<int32_t> group_brick;  // candidates [group_first[g], group_first[g + 1]) lie in brick group_brick[g]
  std::vector<int32_t> group_first;
  bool empty() const { return group_brick.empty(); }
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
  /// Not null: with candidates_travel_mm < 0 a full pass that records the candidates here; with
  /// candidates_travel_mm = t ≥ 0 a pass over these alone, no sample moved farther than t since they
  /// were recorded (pre: 2·GradientBound()·t ≤ margin_mm; the same field, samples, layer and
  /// along_reach_mm as when they were recorded).
  WinklerCandidates* candidates = nullptr;
  double candidates_travel_mm = -1;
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
  double penetration_area_mm3 = 0;                         // Σ a_i p_i over p_i > 0 (mean = this / area)
  double peak_penetration_mm = 0;                          // max p_i
  /// The smallest gap s − h over the visited samples (+inf when none was visited): the layer is first
  /// touched where this is 0.
  double min_gap_mm = std::numeric_limits<double>::infinity();
  int64_t samples_visited = 0, samples_in_contact = 0;
  /// Some sample lies deeper inside the fixed body than the field's band: the measures there use a
  /// clamped distance and are not to be trusted (the evaluator reports the pose infeasible).
  bool below_band = false;
};

/// The layer at the query's pose.
WinklerResult EvaluateWinklerLayer(const DistanceField& field, const SurfaceSamples& samples,
                                   const WinklerLayer& layer, const WinklerQuery& query);

}  // namespace jointsynth
