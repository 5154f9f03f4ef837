#include "sim/scene/congruence_bodies.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "voxel/support/format.h"
#include "voxel/contact/signed_distance_field_view.h"
#include "voxel/contact/surface_samples.h"

namespace jointsynth {

namespace {

Error SceneError(const Scene& scene, std::string field, std::string message) {
  return Error{scene.spec.file.string(), 0, std::move(field), std::move(message)};
}

TriangleMesh InFrame(const TriangleMesh& mesh_W, const Eigen::Isometry3d& X_GW) {
  TriangleMesh out = mesh_W;
  for (Eigen::Vector3d& v : out.vertices) v = X_GW * v;
  return out;
}

}  // namespace

Expected<CongruenceBodies> PrepareCongruenceBodies(const Scene& scene, int threads) {
  const SceneSpec& spec = scene.spec;
  CongruenceBodies out;
  const Eigen::Isometry3d X_WF = scene.fixed.grid().X_WG();
  const Eigen::Isometry3d X_WM = scene.moving.grid().X_WG();
  const double h = spec.congruence.cartilage_mm;

  const bool scan_gap = spec.congruence.layer == CongruenceSpec::Layer::kScanGap;
  out.max_thickness_mm = scan_gap ? std::max(0.0, spec.congruence.joint_space_max_mm + spec.congruence.thickness_offset_mm) : h;
  SignedDistanceFieldOptions field_options;
  field_options.spacing_mm = spec.congruence.FieldSpacing_mm(scene.fixed.voxel_mm());
  field_options.band_inside_mm = kFieldInsideMm;
  field_options.band_outside_mm = std::max(out.max_thickness_mm, spec.load.facet_gap_mm) + kFieldOutsidePastLayerMm;
  const TriangleMesh fixed_F = InFrame(scene.fixed_surface_W, X_WF.inverse());
  Expected<SignedDistanceField> field = SignedDistanceField::FromMesh(fixed_F, field_options, threads);
  if (!field.ok())
    return SceneError(scene, "body[fixed].surface",
                      "the congruence criterion's distance field of " + scene.fixed.name() + ": " + field.error().ToString());
  out.fixed_field_F = std::make_shared<const SignedDistanceFieldView>(std::move(field).value());

  const TriangleMesh moving_M = InFrame(scene.moving_surface_W, X_WM.inverse());
  // A mesh vertex lies within about a voxel of the voxelised body's occupied cubes; two voxels is the
  // most a matching surface can stick out.
  const double max_slack_mm = 2 * scene.moving.voxel_mm();
  Expected<SurfaceSamples> samples = SurfaceSamples::Build(moving_M, scene.moving, max_slack_mm);
  if (!samples.ok())
    return SceneError(scene, "body[moving].surface", scene.moving.name() + "'s " + samples.error().message);
  out.moving_samples_M = std::move(samples).value();
  out.slack_mm = std::max(out.moving_samples_M.slack_mm(), MeshSlackFromBricks_mm(fixed_F, scene.fixed));
  const Eigen::Isometry3d X_FM_scan = X_WF.inverse() * X_WM;  // the moving body at its placed position
  if (scan_gap) {
    // The layer fills the scanned joint space (scene_spec.h, CongruenceSpec::Layer).
    const SurfaceSamples& s = out.moving_samples_M;
    std::vector<double> thickness(static_cast<size_t>(s.size()), 0.0);
    double thickest = 0;
    for (int64_t i = 0; i < s.size(); ++i) {
      const double gap = out.fixed_field_F->Distance_mm(X_FM_scan * s.points_G_mm()[i]);
      if (gap > spec.congruence.joint_space_max_mm) continue;
      thickness[static_cast<size_t>(i)] = std::max(0.0, std::max(0.0, gap) + spec.congruence.thickness_offset_mm);
      thickest = std::max(thickest, thickness[static_cast<size_t>(i)]);
    }
    out.moving_samples_M.SetLayerThickness(std::move(thickness));
    out.max_thickness_mm = std::max(thickest, 1e-3);
  }

  if (spec.load.direction_W) {
    out.load_direction_W = spec.load.direction_W->normalized();
  } else {
    // The facets rule at the scanned pose.
    const Eigen::Isometry3d& X_FM = X_FM_scan;
    const SurfaceSamples& s = out.moving_samples_M;
    Eigen::Vector3d sum_M = Eigen::Vector3d::Zero();
    double nearest_mm = std::numeric_limits<double>::infinity();
    for (int64_t i = 0; i < s.size(); ++i) {
      const double d = out.fixed_field_F->Distance_mm(X_FM * s.points_G_mm()[i]);
      nearest_mm = std::min(nearest_mm, d);
      if (d > spec.load.facet_gap_mm) continue;
      sum_M += s.areas_mm2()[i] * s.normals_G()[i];
      out.facet_area_mm2 += s.areas_mm2()[i];
      ++out.facet_samples;
    }
    if (out.facet_samples == 0 || !(sum_M.norm() > 0))
      return SceneError(scene, "load.direction",
                        "\"facets\": no surface of " + scene.moving.name() + " lies within facet_gap_mm = " +
                            FormatDouble(spec.load.facet_gap_mm) + " mm of " + scene.fixed.name() +
                            " at the scanned pose (nearest " + FormatShort(nearest_mm, 3) +
                            " mm); give the load's direction as [x, y, z] or a larger facet_gap_mm");
    out.load_direction_W = (X_WM.linear() * sum_M).normalized();
  }
  const double vertical = std::abs(out.load_direction_W.dot(scene.R_WN.col(1)));
  if (vertical < kMinLoadVertical)
    return SceneError(scene, "load.direction",
                      "the load direction (" + FormatShort(out.load_direction_W.x(), 4) + ", " +
                          FormatShort(out.load_direction_W.y(), 4) + ", " + FormatShort(out.load_direction_W.z(), 4) +
                          ") lies within 11.5 degrees of [frame]'s horizontal plane (|d . vertical| = " +
                          FormatShort(vertical, 3) + " < 0.2); the load solve replaces the vertical translation, so "
                          "choose a [frame] vertical nearer to the load");
  return out;
}

}  // namespace jointsynth
