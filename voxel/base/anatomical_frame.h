#pragma once
// The anatomical directions of a scene (scene `[anatomy]`, docs/method.md#axis-of-rotation, docs/scenes.md), in world coordinates:
// one struct for the scene spec (sim/scene), the axis fit's angles (sim/search/axis_fit.h) and the
// renderer's camera views (bridge/render/renderer.h). It lives here because bridge/ may not use sim/.
//
// The default is the world frame of docs/scenes.md: superior +y, anterior +z, medial −x.
// Who needs what: the scene file checks that the three are orthogonal; the axis fit demands unit,
// orthogonal vectors (to 1e-6); the renderer orthonormalises whatever it gets (superior first).

#include <Eigen/Core>

namespace jointsynth {

struct AnatomicalFrame {
  Eigen::Vector3d superior_W = Eigen::Vector3d::UnitY();
  Eigen::Vector3d anterior_W = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d medial_W = -Eigen::Vector3d::UnitX();
};

}  // namespace jointsynth
