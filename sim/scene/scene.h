#pragma once
// Scene: a loaded scene, immutable after loading (MuJoCo's model/data split; the mutable state is
// just a PoseVector). It holds the resolved SceneSpec, both bodies voxelised and prepared for the
// narrow phase, the moving body's rotation origin and the motion frame.

#include <filesystem>

#include <Eigen/Core>

#include "sim/scene/joint_coordinates.h"
#include "sim/scene/scene_file.h"
#include "sim/scene/scene_spec.h"
#include "voxel/base/body.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct Scene {
  SceneSpec spec;
  VoxelBody fixed;               // the static body (calcaneus)
  VoxelBody moving;              // the moving body (talus), at its placed (zero-pose) position
  Eigen::Vector3d origin_W_mm;   // the moving body's rotation centre, world mm (docs/method.md#pose)
  Eigen::Matrix3d R_WN;          // the motion frame: columns horizontal, vertical, depth (world)
};

/// The scene's joint coordinate frame (sim/scene/joint_coordinates.h).
inline JointFrame JointFrameOf(const Scene& scene) { return {scene.origin_W_mm, scene.R_WN, scene.spec.anatomy}; }

/// Builds both bodies of `spec` (shapes, label maps or meshes). Errors name the scene file, the
/// body's line and the field (e.g. an empty shape, a missing label, an open mesh).
Expected<Scene> BuildScene(SceneSpec spec);

/// LoadSceneFile + BuildScene.
Expected<Scene> LoadScene(const std::filesystem::path& file, const SceneLoadOptions& options = {});

}  // namespace jointsynth
