#include "sim/search/contact_model.h"

#include <cmath>

#include "sim/scene/scene_file.h"
#include "voxel/base/demand.h"
#include "voxel/support/hash.h"

namespace jointsynth {

ContactAreaOptions ThesisAreaOptions(const SceneSpec& spec) {
  ContactAreaOptions options;
  options.iso = spec.contact_area.iso;
  options.field_vox = spec.contact_area.field_vox;
  options.perimeter = spec.contact_area.perimeter;
  return options;
}

ContactModel::ContactModel(const Scene& s, int threads) : scene(s), method(ResolveMethod(s.spec)) {
  const SceneSpec& spec = scene.spec;
  scene_hash = Fnv1a64(PrintSceneToml(spec));
  if (method.press == PressSolve::kLoad) {
    JOINTSYNTH_DEMAND(scene.congruence.has_value());
    load_options.load_mm3 = spec.load.load_mm3;
    load_options.layer.thickness_mm = spec.congruence.cartilage_mm;
    load_options.layer.onset_mm = spec.congruence.onset_mm;
    load_options.maximum_mm = spec.load.maximum_mm;
    lateral_stiffness = spec.load.lateral_stiffness;
    // The broad phase keeps every moving brick that may hold a sample within the model's reach of
    // the fixed surface: the surfaces stick out of their brick boxes by at most slack_mm each.
    const double reach_mm = scene.congruence->max_thickness_mm + kAlongReachMm + 2 * scene.congruence->slack_mm;
    reach_vox = reach_mm / scene.fixed.voxel_mm() + 1.0;
    return;
  }
  area_options = ThesisAreaOptions(spec);
  const bool over_static = spec.motion.area_over == AreaOver::kStatic;
  const VoxelBody& measured = over_static ? scene.fixed : scene.moving;
  const VoxelBody& other = over_static ? scene.moving : scene.fixed;
  if (method.area == AreaMeasure::kThesisVoxelSets) {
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
  if (method.volume == VolumeMeasure::kSmooth) {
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
}

}  // namespace jointsynth
