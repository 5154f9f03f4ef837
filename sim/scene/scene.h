#pragma once
// Scene: a loaded scene, immutable after loading (MuJoCo's model/data split; the mutable state is
// just a PoseVector). It holds the resolved SceneSpec, both bodies voxelised and prepared for the
// narrow phase, the moving body's rotation origin and the motion frame.

#include <filesystem>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "sim/scene/joint_coordinates.h"
#include "sim/scene/scene_file.h"
#include "sim/scene/scene_spec.h"
#include "voxel/base/body.h"
#include "voxel/base/error.h"
#include "voxel/contact/surface_samples.h"
#include "voxel/contact/winkler_layer.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

/// What the congruence criterion reads (criterion = "congruence"), prepared once with the bodies.
struct CongruenceBodies {
  /// Signed distance to the fixed body's surface (fixed_surface_W), in the fixed grid frame F. Shared
  /// by copies of the scene: it is immutable.
  std::shared_ptr<const DistanceField> fixed_field_F;
  SurfaceSamples moving_samples_M;          // the moving surface's samples, moving grid frame M
  Eigen::Vector3d load_direction_W = Eigen::Vector3d::Zero();  // unit: [load] direction, resolved
  /// The facets rule's sampled area (mm²) and sample count; 0 when the direction was given.
  double facet_area_mm2 = 0;
  int64_t facet_samples = 0;
  /// How far either surface sticks out of its voxel body's brick boxes (mm): the broad phase adds it.
  double slack_mm = 0;
  /// The layer's largest thickness over the samples (mm): the broad phase and the field's band reach
  /// it. The samples carry their own thicknesses when the layer fills the scanned joint space.
  double max_thickness_mm = 0;
};

struct Scene {
  SceneSpec spec;
  VoxelBody fixed;               // the static body (calcaneus)
  VoxelBody moving;              // the moving body (talus), at its placed (zero-pose) position
  Eigen::Vector3d origin_W_mm;   // the moving body's rotation centre, world mm (docs/method.md#pose)
  Eigen::Matrix3d R_WN;          // the motion frame: columns horizontal, vertical, depth (world)
  /// Each body's surface in world mm at its placed position: a mesh body's own triangles (its file,
  /// transformed into the world), or for a shape or a label map the marching-cubes surface of its
  /// occupancy at ½ (the voxels' boundary), welded, built only for the congruence criterion (empty
  /// otherwise). Closed and outward-facing when the source is.
  TriangleMesh fixed_surface_W, moving_surface_W;
  std::optional<CongruenceBodies> congruence;  // criterion = "congruence" only
};

/// The scene's joint coordinate frame (sim/scene/joint_coordinates.h).
inline JointFrame JointFrameOf(const Scene& scene) { return {scene.origin_W_mm, scene.R_WN, scene.spec.anatomy}; }

/// Builds both bodies of `spec` (shapes, label maps or meshes), and for the congruence criterion their
/// distance field, samples and load direction (sim/scene/congruence_bodies.h) on `threads` workers
/// (0: the hardware's; the scene is bitwise the same whatever the count). Errors name the scene file,
/// the body's line and the field (e.g. an empty shape, a missing label, an open mesh).
Expected<Scene> BuildScene(SceneSpec spec, int threads = 0);

/// What BuildScene does first: both bodies and their surfaces, without the congruence criterion's
/// preparation (scene.congruence stays empty). joint-scene derives the frame in between.
Expected<Scene> BuildSceneBodies(SceneSpec spec);

/// LoadSceneFile + BuildScene.
Expected<Scene> LoadScene(const std::filesystem::path& file, const SceneLoadOptions& options = {}, int threads = 0);

}  // namespace jointsynth
