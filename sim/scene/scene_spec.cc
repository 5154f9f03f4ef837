#include "sim/scene/scene_spec.h"

#include <algorithm>
#include <cstdlib>

#include <Eigen/Geometry>

#include "voxel/base/demand.h"
#include "voxel/support/format.h"

namespace jointsynth {

int MotionSpec::StepDecimals() const {
  if (value_decimals >= 0) return value_decimals;
  // 15 significant digits remove the degree/radian round trip's noise (−0.7° stays −0.7°).
  const auto file_unit = [&](double v) { return std::strtod(FormatShort(DofToFileUnit(step, v), 15).c_str(), nullptr); };
  return std::max(DecimalsOf(file_unit(from)), DecimalsOf(file_unit(by)));
}

double MotionSpec::StepValueInFileUnit(double value) const {
  return RoundToDecimals(DofToFileUnit(step, value), StepDecimals());
}

double OptimizerSpec::DefaultGradientStep(Dof dof) {
  return DofFromFileUnit(dof, IsAngular(dof) ? kDefaultGradientStepDeg : kDefaultGradientStepMm);
}

double OptimizerSpec::GradientStep(Dof dof) const {
  const auto it = gradient_step.find(dof);
  return it != gradient_step.end() ? it->second : DefaultGradientStep(dof);
}

const BodySpec& SceneSpec::FixedBody() const {
  JOINTSYNTH_DEMAND(bodies.size() == 2 && bodies[0].fixed != bodies[1].fixed);
  return bodies[0].fixed ? bodies[0] : bodies[1];
}

const BodySpec& SceneSpec::MovingBody() const {
  JOINTSYNTH_DEMAND(bodies.size() == 2 && bodies[0].fixed != bodies[1].fixed);
  return bodies[0].fixed ? bodies[1] : bodies[0];
}

double SceneSpec::ResolvedStep_mm() const {
  if (contact_volume.step_mm) return *contact_volume.step_mm;
  JOINTSYNTH_DEMAND(!bodies.empty());
  return -0.5 * bodies[0].voxel_mm;
}

Eigen::Matrix3d SceneSpec::R_WN() const {
  // The parser stores unit vectors orthogonal within 1e-6; Gram–Schmidt (vertical kept exactly)
  // makes the result orthonormal to round-off. Depth = horizontal × vertical: the columns
  // (horizontal, vertical, depth) are then right-handed, and the defaults give the identity.
  const Eigen::Vector3d v = frame.vertical.normalized();
  const Eigen::Vector3d h = (frame.horizontal - frame.horizontal.dot(v) * v).normalized();
  Eigen::Matrix3d R;
  R.col(0) = h;
  R.col(1) = v;
  R.col(2) = h.cross(v);
  return R;
}

void SceneSpec::ApplyMethodDefaults() {
  const RobustMethodDefaults robust;
  const ContactVolumeSpec thesis_volume;
  const ContactAreaSpec thesis_area;
  const OptimizerSpec thesis_optimizer;
  const bool r = method == Method::kRobust;
  contact_volume.subsamples = r ? robust.subsamples : thesis_volume.subsamples;
  contact_volume.noncontact_fraction = r ? robust.noncontact_fraction : thesis_volume.noncontact_fraction;
  contact_area.model = r ? robust.area_model : thesis_area.model;
  contact_volume.model = r ? robust.volume_model : thesis_volume.model;
  contact_volume.volume_tolerance = r ? robust.volume_tolerance : thesis_volume.volume_tolerance;
  optimizer.tracking = r ? robust.tracking : thesis_optimizer.tracking;
}

}  // namespace jointsynth
