#include "sim/search/contact_evaluator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <utility>

#include "bridge/collision/broad_phase.h"
#include "bridge/collision/bullet_scene.h"
#include "sim/scene/scene_file.h"
#include "sim/search/placement.h"
#include "voxel/contact/overlap_volume.h"

namespace jointsynth {

// One FCL pass serves the poses within this many voxels of it (CullOptions::reuse_within_mm): a V0
// search's steps, a gradient's probes and a line search's trial points lie that close to each other.
// Measured on scenes/bench/jma_norm01_roll16.toml (whole process, user CPU): 16.2 s exact every time,
// 15.9 s at 1 voxel, 13.9 s at 2, 12.1–12.5 s at 4, 12.2 s at 8 (more bricks kept for the slab skip
// to drop); the results are bitwise the same at any margin.
constexpr double kCullReuseVox = 4.0;
// Along the press direction that pass serves this many voxels each way (CullOptions::reuse_along_F):
// a V0 search from a neighbouring pose's y travels about D (0.6–4 mm on Norm_01) along it. Measured
// on the same scene (whole process, 2 threads, paired medians of 5): 4.13 s without, 4.09 s at 4
// voxels, 4.07 s at 8, and noisy at 16; bitwise the same results at any reach.
constexpr double kCullAlongVox = 8.0;

// The congruence criterion's candidates (WinklerCandidates::margin_mm): the samples within
// h + kAlongReachMm + this of the layer at the last full pass. They serve any pass whose samples have
// all moved less than margin / (2 · 4.1) = 0.12 mm since, on a distance field: the load solve's steps
// after its first pass in most evaluations (on Norm_01, 0.5 mm served 62% of them, 1 mm 65%, and with
// the start predicted by the step search 1 mm leaves 0.12 full passes per evaluation beyond the
// first), and the first pass of about a fifth of the evaluations, a line search's trial close to the
// one before (0.89 full passes per evaluation in all).
constexpr double kCandidateMarginMm = 1.0;

// The press direction in the fixed grid frame: the motion frame's vertical (world R_WN column 1), or
// the load solve's load direction.
Eigen::Vector3d PressDirection_F(const ContactModel& model) {
  const Scene& scene = model.scene;
  const Eigen::Vector3d press_W = model.method.press == PressSolve::kLoad ? scene.congruence->load_direction_W : Eigen::Vector3d(scene.R_WN.col(1));
  return (scene.fixed.grid().X_WG().linear().transpose() * press_W).normalized();
}

struct ContactEvaluator::Impl {
  Impl(const ContactModel& m, const EvaluatorOptions& o)
      : model(m),
        options(o),
        broad_phase(m.scene.fixed, m.scene.moving,
                    CullOptions{.enabled = o.cull,
                                .reach_vox = m.reach_vox,
                                .reuse_within_mm = kCullReuseVox * m.scene.fixed.voxel_mm(),
                                .reuse_along_F = PressDirection_F(m),
                                .reuse_along_mm = kCullAlongVox * m.scene.fixed.voxel_mm()}),
        bullet(BulletScene::Create(m.scene.fixed, m.scene.moving).value()),
        vertical_F(m.scene.fixed.grid().X_WG().linear().transpose() * m.scene.R_WN.col(1)) {
    if (m.scene.congruence) {
      // The moving samples' bounding sphere, for SampleTravel_mm.
      Eigen::AlignedBox3d box;
      for (const Eigen::Vector3d& x : m.scene.congruence->moving_samples_M.points_G_mm()) box.extend(x);
      if (!box.isEmpty()) {
        samples_centre_G_mm = box.center();
        for (const Eigen::Vector3d& x : m.scene.congruence->moving_samples_M.points_G_mm())
          samples_radius_mm = std::max(samples_radius_mm, (x - samples_centre_G_mm).norm());
      }
    }
  }

  // The shared, immutable model and options; everything below is this evaluator's (one thread's).
  const ContactModel& model;
  EvaluatorOptions options;
  BroadPhase broad_phase;
  BulletScene bullet;  // the bodies' world poses during a run live here
  Eigen::Vector3d vertical_F;  // the motion frame's vertical (world R_WN column 1) in F: the V0 search's press
  int sweeps = 0;
  ContactAreaScratch scratch;
  // The congruence criterion's candidates (WinklerCandidates), recorded by the last full layer pass at
  // the placement recorded_X_FM, of this evaluation or an earlier one. They decide only which passes
  // are full: a candidate pass gives the full pass's bits, so no result depends on what this
  // evaluator did before.
  WinklerCandidates candidates;
  Eigen::Isometry3d recorded_X_FM = Eigen::Isometry3d::Identity();
  // A sphere about every moving sample (moving grid frame).
  Eigen::Vector3d samples_centre_G_mm = Eigen::Vector3d::Zero();
  double samples_radius_mm = 0;
  int64_t full_passes = 0;  // full layer passes so far
  WorkerTeam* team = nullptr;
  WarningCounts warnings;

  // Bullet hosts `p`: once per placement, before the measures at it.
  const Placement& Host(const Placement& p) {
    bullet.SetMovingPose(p.X_WM);
    return p;
  }
  Placement Place(const PoseVector& pose) { return Host(PosePlacer(model.scene, pose).AtPose()); }

  // How far the moving body at the hosted placement can travel along the press direction with V
  // staying 0: the first brick contact of Bullet's sweep, the boxes grown by the measures' reach.
  double ClearTravel() {
    const Scene& scene = model.scene;
    const double dir = model.volume_options.step_mm > 0 ? 1.0 : -1.0;
    const double reach_mm = model.reach_vox * scene.fixed.voxel_mm();
    ++sweeps;
    const double travel = bullet.FirstBrickContactAlong_mm(dir * scene.R_WN.col(1), reach_mm,
                                                           model.volume_options.maximum_mm);
    return std::max(0.0, travel - 1e-6);  // Bullet's cast is exact to round-off; keep a margin
  }

  double Overlap(const Placement& p) {
    const Scene& scene = model.scene;
    const CullResult& cull = broad_phase.UpdateInFixedFrame(p.X_FM);
    if (!cull.near) return 0.0;
    if (model.method.volume == VolumeMeasure::kSmooth) {
      SmoothOverlap::Query query;
      query.moving_brick_mask = cull.moving_brick_mask;
      query.team = team;
      return model.smooth_overlap.Evaluate(p.X_FM, query).volume_mm3;
    }
    return ComputeOverlapVolume(scene.fixed, scene.moving, p.X_FM, cull.moving_brick_mask, model.overlap_options)
        .volume_mm3;
  }

  // The smooth overlap and its slope dV/dy (y: the motion frame's vertical).
  VolumeSample OverlapAndSlope(const Placement& p) {
    const CullResult& cull = broad_phase.UpdateInFixedFrame(p.X_FM);
    if (!cull.near) return {};
    SmoothOverlap::Query query;
    query.moving_brick_mask = cull.moving_brick_mask;
    query.slope_direction_F = &vertical_F;
    query.team = team;
    const SmoothOverlap::Result r = model.smooth_overlap.Evaluate(p.X_FM, query);
    return {r.volume_mm3, r.slope_mm2};
  }

  PoseMeasures EvaluateCongruence(const PoseVector& pose);

  // An upper bound on how far any moving sample lies from where it lay at X0 when placed at X1: a
  // turn by θ moves a point at r from the sphere's centre by 2·sin(θ/2)·r ≤ θ·r, and the centre moves
  // as it moves. (Inflated past the rounding of its terms.)
  double SampleTravel_mm(const Eigen::Isometry3d& X0_FM, const Eigen::Isometry3d& X1_FM) const {
    const double angle = Eigen::AngleAxisd(X0_FM.linear().transpose() * X1_FM.linear()).angle();
    const double centre = (X1_FM * samples_centre_G_mm - X0_FM * samples_centre_G_mm).norm();
    return (angle * samples_radius_mm + centre) * (1 + 1e-12) + 1e-12;
  }

  // One layer pass of the load solve at the query's placement. It reads only the samples the last
  // full pass recorded as able to come near the layer (WinklerCandidates: bitwise the full pass's
  // result) while no sample has moved farther than their margin serves since that pass, within this
  // evaluation or since an earlier one (a line search's trials lie close together); otherwise, or when
  // such a pass finds no sample near the layer, a full pass, which records them anew.
  WinklerResult LayerPass(WinklerQuery& q) {
    const CongruenceBodies& bodies = *model.scene.congruence;
    const WinklerLayer& layer = model.load_options.layer;
    q.candidates = &candidates;
    if (!candidates.empty()) {
      const double travel_mm = SampleTravel_mm(recorded_X_FM, q.X_FM);
      if (2 * bodies.fixed_field_F->GradientBound() * travel_mm <= candidates.margin_mm) {
        q.candidates_travel_mm = travel_mm;
        const WinklerResult r = EvaluateWinklerLayer(*bodies.fixed_field_F, bodies.moving_samples_M, layer, q);
        if (r.min_gap_mm < kAlongReachMm) return r;
      }
    }
    q.candidates_travel_mm = -1;
    recorded_X_FM = q.X_FM;
    ++full_passes;
    return EvaluateWinklerLayer(*bodies.fixed_field_F, bodies.moving_samples_M, layer, q);
  }

  double Area(const Placement& p) {
    const Scene& scene = model.scene;
    const bool over_static = scene.spec.motion.area_over == AreaOver::kStatic;
    JOINTSYNTH_DEMAND(model.method.area != AreaMeasure::kLayer);
    // The pose the measure takes maps the measured body's grid frame into the other body's: X_MF =
    // X_WM⁻¹·X_WF over the fixed body (area over "static"), X_FM over the moving one.
    const Eigen::Isometry3d X_WF = scene.fixed.grid().X_WG();
    if (model.method.area == AreaMeasure::kSmooth)
      return over_static ? model.smooth_surface.Area_mm2(p.X_WM.inverse() * X_WF, team) : model.smooth_surface.Area_mm2(p.X_FM, team);
    const CullResult& cull = broad_phase.UpdateInFixedFrame(p.X_FM);
    if (!cull.near) return 0.0;
    if (over_static)
      return ComputeContactArea(scene.fixed, model.surface, scene.moving, p.X_FM, scratch, cull.moving_brick_mask).area_mm2;
    return ComputeContactArea(scene.moving, model.surface, scene.fixed, p.X_WM.inverse() * X_WF, scratch,
                              cull.fixed_brick_mask)
        .area_mm2;
  }
};

namespace {

// The rotation axes of the pose's three angles in the motion frame N: for R = R_y(roll)·R_z(yaw)·R_x(pitch)
// (sim/scene/pose.h), ∂R/∂θ = [ω_θ]×·R with ω_roll = e_y, ω_yaw = R_y(roll)·e_z,
// ω_pitch = R_y(roll)·R_z(yaw)·e_x. Columns in pose order: roll, pitch, yaw.
Eigen::Matrix3d RotationAxes_N(const PoseVector& pose) {
  const Eigen::Matrix3d Ry = Eigen::AngleAxisd(pose[3], Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(pose[5], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Matrix3d axes;
  axes.col(0) = Eigen::Vector3d::UnitY();
  axes.col(1) = Ry * Rz * Eigen::Vector3d::UnitX();
  axes.col(2) = Ry * Eigen::Vector3d::UnitZ();
  return axes;
}

}  // namespace

// The congruence criterion at `pose` (sim/search/load_solve.h): the moving body slides along the load
// direction d from the given pose until the layer carries the load, then U, its spring and their
// total derivative are read off the last layer pass (voxel/contact/winkler_layer.h).
PoseMeasures ContactEvaluator::Impl::EvaluateCongruence(const PoseVector& pose) {
  const Scene& scene = model.scene;
  const CongruenceBodies& bodies = *scene.congruence;
  const double h = bodies.max_thickness_mm;
  const Eigen::Isometry3d X_WF = scene.fixed.grid().X_WG();
  const Eigen::Isometry3d X_FW = X_WF.inverse();
  const Eigen::Vector3d d_W = bodies.load_direction_W;
  const Eigen::Vector3d d_F = X_FW.linear() * d_W;
  // The placement at the given pose, slid along d by τ for each layer pass.
  const PosePlacer placer(scene, pose);
  const Placement base = placer.AtPose();
  const Eigen::Vector3d origin0_W = scene.origin_W_mm + scene.R_WN * pose.head<3>();
  const double reach_mm = model.reach_vox * scene.fixed.voxel_mm();
  WinklerResult last;
  candidates.margin_mm = kCandidateMarginMm;
  const LoadFunction layer_at = [&](double tau) {
    LoadEvaluation e;
    const Placement p = placer.Slid(base, d_W, tau);
    const CullResult& cull = broad_phase.UpdateInFixedFrame(p.X_FM);
    last = WinklerResult{};
    if (cull.near) {
      WinklerQuery q;
      q.X_FM = p.X_FM;
      q.origin_F_mm = X_FW * (origin0_W + tau * d_W);
      q.load_direction_F = d_F;
      q.moving_brick_mask = &cull.moving_brick_mask;
      q.along_reach_mm = kAlongReachMm;
      q.along = &e.along;
      q.team = team;
      last = LayerPass(q);
    }
    e.load_mm3 = last.load_mm3;
    e.slope_mm2 = last.load_slope_mm2;
    // Culled samples lie beyond the broad phase's reach (less the surfaces' slack) from the fixed body.
    const double culled_gap_mm = reach_mm - 2 * bodies.slack_mm - h;
    e.min_gap_mm = std::min(last.min_gap_mm, culled_gap_mm);
    if (!cull.bypassed && last.samples_visited == 0) e.min_gap_mm = culled_gap_mm;
    return e;
  };
  const int64_t full_before = full_passes;
  const LoadSolveResult solve = SolveLoad(layer_at, model.load_options);
  PoseMeasures m;
  m.pose = pose;
  m.layer_passes = solve.evaluations;
  m.full_layer_passes = static_cast<int>(full_passes - full_before);
  if (!solve.feasible) {
    m.reason = solve.reason;
    return m;
  }
  if (last.below_band) {
    m.reason = "layer_beyond_field";  // pressed deeper than the distance field's band
    return m;
  }
  if (!(last.load_slope_mm2 > 0)) {
    m.reason = "layer_degenerate";  // the balance has no stiffness along the load
    return m;
  }
  const Eigen::Vector3d d_N = scene.R_WN.transpose() * d_W;
  m.pose.head<3>() += solve.tau_mm * d_N;
  Host(placer.Slid(base, d_W, solve.tau_mm));  // Bullet hosts the answer's placement
  // The total derivative in pose parameters (translations in N, then roll, pitch, yaw).
  const Eigen::Matrix3d R_NF = scene.R_WN.transpose() * X_WF.linear();
  const Eigen::Matrix3d axes_F = X_FW.linear() * scene.R_WN * RotationAxes_N(m.pose);
  PoseVector dU, d2U_dtau;
  dU.head<3>() = -(R_NF * last.force_F_mm3);
  dU.tail<3>() = -(axes_F.transpose() * last.moment_F_mm4);
  d2U_dtau.head<3>() = R_NF * last.load_slope_force_F_mm2;
  d2U_dtau.tail<3>() = axes_F.transpose() * last.load_slope_moment_F_mm3;
  CongruenceMeasures c;
  c.gradient = dU - (last.load_mm3 / last.load_slope_mm2) * d2U_dtau;
  c.balance_gradient = -d2U_dtau / last.load_slope_mm2;
  // The lateral spring on t⊥ = (I − d dᵀ)·t (t: the origin's displacement, N): no τ in it.
  const double W = model.load_options.load_mm3, kappa = model.lateral_stiffness;
  const Eigen::Vector3d t_perp = m.pose.head<3>() - d_N.dot(m.pose.head<3>()) * d_N;
  c.spring_energy_mm4 = 0.5 * kappa * W * t_perp.squaredNorm();
  c.gradient.head<3>() += kappa * W * t_perp;
  c.elastic_energy_mm4 = last.energy_mm4;
  c.energy_mm4 = c.elastic_energy_mm4 + c.spring_energy_mm4;
  c.contact_area_mm2 = last.contact_area_mm2;
  c.mean_penetration_mm = last.contact_area_mm2 > 0 ? last.penetration_area_mm3 / last.contact_area_mm2 : 0.0;
  c.peak_penetration_mm = last.peak_penetration_mm;
  c.load_residual_mm3 = solve.residual_mm3;
  c.approach_mm = solve.approach_mm;
  c.load_travel_mm = solve.tau_mm;
  c.layer_evaluations = solve.evaluations;
  if (!std::isfinite(c.energy_mm4) || !c.gradient.allFinite() || !c.balance_gradient.allFinite()) {
    warnings.Add(Warning::kNonFinite);
    m.reason = "a measure is not finite (U or its gradient)";
    return m;
  }
  m.feasible = true;
  m.objective = -c.energy_mm4;
  m.congruence = c;
  return m;
}

ContactEvaluator::ContactEvaluator(const ContactModel& model, const EvaluatorOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}
ContactEvaluator::~ContactEvaluator() = default;
ContactEvaluator::ContactEvaluator(ContactEvaluator&&) noexcept = default;

void ContactEvaluator::set_team(WorkerTeam* team) { impl_->team = team; }

void ContactEvaluator::ForgetEarlierPasses() { impl_->candidates = WinklerCandidates{}; }

double ContactEvaluator::Overlap_mm3(const PoseVector& pose) { return impl_->Overlap(impl_->Place(pose)); }

double ContactEvaluator::Area_mm2(const PoseVector& pose) { return impl_->Area(impl_->Place(pose)); }

PoseMeasures ContactEvaluator::EvaluateAtFixedY(const PoseVector& pose) {
  JOINTSYNTH_DEMAND(impl_->model.method.press != PressSolve::kLoad);
  PoseMeasures m;
  m.pose = pose;
  const Placement placement = impl_->Place(pose);
  m.volume_mm3 = impl_->Overlap(placement);
  m.overlap_evaluations = 1;
  m.area_mm2 = impl_->Area(placement);
  m.y_contact_mm = pose[1];
  m.feasible = m.volume_mm3 > 0;
  if (!m.feasible) m.reason = "the bodies do not overlap at this pose";
  m.f = m.area_mm2;
  m.objective = m.f;
  return m;
}

namespace {
// What an internal error during an evaluation prints: enough to rerun exactly this evaluation.
struct EvaluationContext {
  const ContactModel* model;
  const PoseVector* pose;
};

void PrintEvaluationContext(const void* data, std::FILE* out) {
  const EvaluationContext& c = *static_cast<const EvaluationContext*>(data);
  const SceneSpec& spec = c.model->scene.spec;
  const PoseVector& p = *c.pose;
  std::fprintf(out, "  while evaluating scene %s (resolved-scene hash %016llx) at the pose\n", spec.file.c_str(),
               static_cast<unsigned long long>(c.model->scene_hash));
  std::fprintf(out, "    internal units (mm, rad), exact: %a %a %a %a %a %a\n", p[0], p[1], p[2], p[3], p[4], p[5]);
  std::fprintf(out, "  reproduce: jointsynth contact %s --pose %.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
               spec.file.c_str(), DofToFileUnit(Dof(0), p[0]), DofToFileUnit(Dof(1), p[1]),
               DofToFileUnit(Dof(2), p[2]), DofToFileUnit(Dof(3), p[3]), DofToFileUnit(Dof(4), p[4]),
               DofToFileUnit(Dof(5), p[5]));
}
}  // namespace

const WarningCounts& ContactEvaluator::warnings() const { return impl_->warnings; }

WarningCounts ContactEvaluator::TakeWarnings() { return std::exchange(impl_->warnings, WarningCounts{}); }

PoseMeasures ContactEvaluator::Evaluate(const PoseVector& pose) {
  const EvaluationContext context{&impl_->model, &pose};
  const internal::ScopedDemandContext scoped(&PrintEvaluationContext, &context);
  const ResolvedMethod& method = impl_->model.method;
  if (method.press == PressSolve::kLoad) return impl_->EvaluateCongruence(pose);
  PoseMeasures m;
  m.pose = pose;
  impl_->sweeps = 0;
  // The pose placed once; the search slides it along the vertical to each y it tries (bitwise the
  // rebuilt pose, sim/search/placement.h), and Bullet hosts each of those placements once (its sweep
  // reads the hosted one).
  const PosePlacer placer(impl_->model.scene, pose);
  const auto at_y = [&](double y) { return impl_->Host(placer.AtVertical(y)); };
  const std::function<double(double)> clear = [&](double y) {
    at_y(y);
    return impl_->ClearTravel();
  };
  const VolumeConstraintResult v =
      method.press == PressSolve::kV0Newton
          ? SolveVolumeConstraintNewton([&](double y) { return impl_->OverlapAndSlope(at_y(y)); }, pose[1],
                                        impl_->model.volume_options,
                                        impl_->options.bullet_sweep ? clear : std::function<double(double)>())
          : SolveVolumeConstraint([&](double y) { return impl_->Overlap(at_y(y)); }, pose[1],
                                  impl_->model.volume_options);
  m.overlap_evaluations = v.evaluations;
  m.bullet_sweeps = impl_->sweeps;
  if (!v.feasible) {
    m.reason = v.reason;
    return m;
  }
  m.feasible = true;
  m.pose[1] = v.y_contact_mm;
  m.y_contact_mm = v.y_contact_mm;
  m.y_noncontact_mm = v.y_noncontact_mm;
  m.volume_mm3 = v.volume_mm3;
  m.D_mm = v.D_mm;
  m.area_mm2 = impl_->Area(at_y(v.y_contact_mm));
  // D is only known to the search's accuracy; dividing by at least that keeps f = A/D finite.
  const bool hamilton = method.objective == Objective::kAreaOverDepth;
  const double accuracy_mm = impl_->model.volume_options.accuracy_mm;
  if (hamilton && v.D_mm < accuracy_mm) impl_->warnings.Add(Warning::kDFloor);
  const double D_floor_mm = std::max(v.D_mm, accuracy_mm);
  m.f = hamilton ? m.area_mm2 / D_floor_mm : m.area_mm2;
  // The origin restraint (ResolvedMethod::restraint_mm): a Gaussian well of width σ about the scanned
  // place, so that f keeps its unit and scale.
  if (method.restraint_mm > 0) {
    const double sigma = method.restraint_mm;
    m.f *= std::exp(-m.pose.head<3>().squaredNorm() / (2.0 * sigma * sigma));
  }
  if (!std::isfinite(m.f) || !std::isfinite(m.area_mm2) || !std::isfinite(m.volume_mm3) || !std::isfinite(m.D_mm)) {
    impl_->warnings.Add(Warning::kNonFinite);
    m.feasible = false;
    m.reason = "a measure is not finite (A, V, D or f)";
  }
  m.objective = m.f;
  return m;
}

}  // namespace jointsynth
