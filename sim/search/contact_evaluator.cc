#include "sim/search/contact_evaluator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <utility>

#include "bridge/collision/broad_phase.h"
#include "bridge/collision/bullet_scene.h"
#include "sim/scene/scene_file.h"
#include "voxel/support/hash.h"
#include "voxel/contact/overlap_volume.h"

namespace jointsynth {

ContactAreaOptions ThesisAreaOptions(const SceneSpec& spec) {
  ContactAreaOptions options;
  options.iso = spec.contact_area.iso;
  options.field_vox = spec.contact_area.field_vox;
  options.perimeter = spec.contact_area.perimeter;
  return options;
}

ContactModel::ContactModel(const Scene& s, int threads) : scene(s) {
  const SceneSpec& spec = scene.spec;
  area_options = ThesisAreaOptions(spec);
  const bool over_static = spec.motion.area_over == AreaOver::kStatic;
  const VoxelBody& measured = over_static ? scene.fixed : scene.moving;
  const VoxelBody& other = over_static ? scene.moving : scene.fixed;
  if (spec.contact_area.model == AreaModel::kThesis) {
    surface = ContactSurface::Build(measured, area_options);
  } else {
    SmoothContactOptions smooth;
    smooth.sigma_vox = spec.contact_area.smoothing_vox;
    smooth_surface = SmoothContactSurface::Build(measured, other, smooth, threads);
  }
  overlap_options.subsamples = spec.contact_volume.subsamples;
  // A sub-sample lies up to (n − 1)/(2n)·√3 voxel from its voxel's centre, and the kernel reaches one
  // voxel beyond it: the broad phase keeps everything within that reach.
  const int n = spec.contact_volume.subsamples;
  double volume_reach_vox = 1.0 + std::sqrt(3.0) * (n - 1) / (2.0 * n);
  if (spec.contact_volume.model == VolumeModel::kSmooth) {
    smooth_overlap = SmoothOverlap::Build(scene.fixed, scene.moving, spec.contact_volume.smoothing_vox, n, threads);
    volume_reach_vox = smooth_overlap.reach_vox();
  }
  reach_vox = std::max(area_options.field_vox, volume_reach_vox);
  volume_options.v0_mm3 = spec.contact_volume.v0_mm3;
  volume_options.step_mm = spec.ResolvedStep_mm();
  volume_options.maximum_mm = spec.contact_volume.maximum_mm;
  volume_options.accuracy_mm = spec.contact_volume.accuracy_mm;
  volume_options.noncontact_fraction = spec.contact_volume.noncontact_fraction;
  volume_options.volume_tolerance = spec.contact_volume.volume_tolerance;
  newton_v0 = spec.contact_volume.model == VolumeModel::kSmooth && volume_options.volume_tolerance > 0 &&
              volume_options.noncontact_fraction > 0 && volume_options.noncontact_fraction < 1;
  scene_hash = Fnv1a64(PrintSceneToml(spec));
}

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

// The press direction (the motion frame's vertical, world R_WN column 1) in the fixed grid frame.
Eigen::Vector3d PressDirection_F(const Scene& scene) {
  return (scene.fixed.grid().X_WG().linear().transpose() * scene.R_WN.col(1)).normalized();
}

struct ContactEvaluator::Impl {
  Impl(const ContactModel& m, const EvaluatorOptions& o)
      : model(m),
        options(o),
        broad_phase(m.scene.fixed, m.scene.moving,
                    CullOptions{.enabled = o.cull,
                                .reach_vox = m.reach_vox,
                                .reuse_within_mm = kCullReuseVox * m.scene.fixed.voxel_mm(),
                                .reuse_along_F = PressDirection_F(m.scene),
                                .reuse_along_mm = kCullAlongVox * m.scene.fixed.voxel_mm()}),
        bullet(BulletScene::Create(m.scene.fixed, m.scene.moving).value()) {}

  const ContactModel& model;
  EvaluatorOptions options;
  BroadPhase broad_phase;
  BulletScene bullet;  // the bodies' world poses during a run live here
  int sweeps = 0;
  ContactAreaScratch scratch;
  WorkerTeam* team = nullptr;
  WarningCounts warnings;

  // X_WM of the moving grid at `pose`: placed in the BulletScene, and read back from it.
  Eigen::Isometry3d MovingGridPose(const PoseVector& pose) {
    const Scene& scene = model.scene;
    bullet.SetMovingPose(PoseToWorldMotion(pose, scene.origin_W_mm, scene.R_WN) * scene.moving.grid().X_WG());
    return bullet.moving_pose();
  }

  // How far the moving body at `pose` can travel along the press direction with V staying 0: the
  // first brick contact of Bullet's sweep, the boxes grown by the measures' reach.
  double ClearTravel(const PoseVector& pose) {
    const Scene& scene = model.scene;
    MovingGridPose(pose);
    const double dir = model.volume_options.step_mm > 0 ? 1.0 : -1.0;
    const double reach_mm = model.reach_vox * scene.fixed.voxel_mm();
    ++sweeps;
    const double travel = bullet.FirstBrickContactAlong_mm(dir * scene.R_WN.col(1), reach_mm,
                                                           model.volume_options.maximum_mm);
    return std::max(0.0, travel - 1e-6);  // Bullet's cast is exact to round-off; keep a margin
  }

  double Overlap(const PoseVector& pose) {
    const Scene& scene = model.scene;
    const Eigen::Isometry3d X_WM = MovingGridPose(pose);
    const CullResult& cull = broad_phase.Update(X_WM);
    if (!cull.near) return 0.0;
    const Eigen::Isometry3d X_FM = scene.fixed.grid().X_WG().inverse() * X_WM;
    if (scene.spec.contact_volume.model == VolumeModel::kSmooth) {
      SmoothOverlap::Query query;
      query.moving_brick_mask = cull.moving_brick_mask;
      query.team = team;
      return model.smooth_overlap.Evaluate(X_FM, query).volume_mm3;
    }
    return ComputeOverlapVolume(scene.fixed, scene.moving, X_FM, cull.moving_brick_mask,
                                model.overlap_options)
        .volume_mm3;
  }

  // The smooth overlap and its slope dV/dy (y: the motion frame's vertical, world R_WN column 1).
  VolumeSample OverlapAndSlope(const PoseVector& pose) {
    const Scene& scene = model.scene;
    const Eigen::Isometry3d X_WM = MovingGridPose(pose);
    const CullResult& cull = broad_phase.Update(X_WM);
    if (!cull.near) return {};
    const Eigen::Isometry3d X_WF = scene.fixed.grid().X_WG();
    const Eigen::Isometry3d X_FM = X_WF.inverse() * X_WM;
    const Eigen::Vector3d vertical_F = X_WF.linear().transpose() * scene.R_WN.col(1);
    SmoothOverlap::Query query;
    query.moving_brick_mask = cull.moving_brick_mask;
    query.slope_direction_F = &vertical_F;
    query.team = team;
    const SmoothOverlap::Result r = model.smooth_overlap.Evaluate(X_FM, query);
    return {r.volume_mm3, r.slope_mm2};
  }

  double Area(const PoseVector& pose) {
    const Scene& scene = model.scene;
    const Eigen::Isometry3d X_WM = MovingGridPose(pose);
    const Eigen::Isometry3d X_WF = scene.fixed.grid().X_WG();
    const bool over_static = scene.spec.motion.area_over == AreaOver::kStatic;
    if (scene.spec.contact_area.model == AreaModel::kSmooth) {
      // X_OM: measured grid frame → other grid frame.
      return over_static ? model.smooth_surface.Area_mm2(X_WM.inverse() * X_WF, team)
                         : model.smooth_surface.Area_mm2(X_WF.inverse() * X_WM, team);
    }
    const CullResult& cull = broad_phase.Update(X_WM);
    if (!cull.near) return 0.0;
    if (over_static) {
      return ComputeContactArea(scene.fixed, model.surface, scene.moving, X_WF.inverse() * X_WM,
                                scratch, cull.moving_brick_mask)
          .area_mm2;
    }
    return ComputeContactArea(scene.moving, model.surface, scene.fixed, X_WM.inverse() * X_WF,
                              scratch, cull.fixed_brick_mask)
        .area_mm2;
  }
};

ContactEvaluator::ContactEvaluator(const ContactModel& model, const EvaluatorOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}
ContactEvaluator::~ContactEvaluator() = default;
ContactEvaluator::ContactEvaluator(ContactEvaluator&&) noexcept = default;

void ContactEvaluator::set_team(WorkerTeam* team) { impl_->team = team; }

double ContactEvaluator::Overlap_mm3(const PoseVector& pose) { return impl_->Overlap(pose); }

double ContactEvaluator::Area_mm2(const PoseVector& pose) { return impl_->Area(pose); }

PoseMeasures ContactEvaluator::EvaluateAtFixedY(const PoseVector& pose) {
  PoseMeasures m;
  m.pose = pose;
  m.volume_mm3 = impl_->Overlap(pose);
  m.overlap_evaluations = 1;
  m.area_mm2 = impl_->Area(pose);
  m.y_contact_mm = pose[1];
  m.feasible = m.volume_mm3 > 0;
  if (!m.feasible) m.reason = "the bodies do not overlap at this pose";
  m.f = m.area_mm2;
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
  PoseMeasures m;
  m.pose = pose;
  PoseVector trial = pose;
  impl_->sweeps = 0;
  PoseVector swept = pose;
  const std::function<double(double)> clear = [&](double y) {
    swept[1] = y;
    return impl_->ClearTravel(swept);
  };
  const VolumeConstraintResult v =
      impl_->model.newton_v0
          ? SolveVolumeConstraintNewton(
                [&](double y) {
                  trial[1] = y;
                  return impl_->OverlapAndSlope(trial);
                },
                pose[1], impl_->model.volume_options,
                impl_->options.bullet_sweep ? clear : std::function<double(double)>())
          : SolveVolumeConstraint(
                [&](double y) {
                  trial[1] = y;
                  return impl_->Overlap(trial);
                },
                pose[1], impl_->model.volume_options);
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
  m.area_mm2 = impl_->Area(m.pose);
  // D is only known to the search's accuracy; dividing by at least that keeps f = A/D finite.
  const bool hamilton = impl_->model.scene.spec.motion.criterion == Criterion::kHamilton;
  const double accuracy_mm = impl_->model.volume_options.accuracy_mm;
  if (hamilton && v.D_mm < accuracy_mm) impl_->warnings.Add(Warning::kDFloor);
  const double D_floor_mm = std::max(v.D_mm, accuracy_mm);
  m.f = hamilton ? m.area_mm2 / D_floor_mm : m.area_mm2;
  // The origin restraint (MotionSpec::restraint_mm; robust method only): a Gaussian well of width σ
  // about the scanned place, so that f keeps its unit and scale.
  const SceneSpec& spec = impl_->model.scene.spec;
  if (spec.method == Method::kRobust && spec.motion.restraint_mm > 0) {
    const double sigma = spec.motion.restraint_mm;
    m.f *= std::exp(-m.pose.head<3>().squaredNorm() / (2.0 * sigma * sigma));
  }
  if (!std::isfinite(m.f) || !std::isfinite(m.area_mm2) || !std::isfinite(m.volume_mm3) || !std::isfinite(m.D_mm)) {
    impl_->warnings.Add(Warning::kNonFinite);
    m.feasible = false;
    m.reason = "a measure is not finite (A, V, D or f)";
  }
  return m;
}

}  // namespace jointsynth
