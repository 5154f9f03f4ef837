#pragma once
// Placement: where the moving body is at one pose, in the two frames the measures read. X_WM is the
// moving grid's world pose (what Bullet hosts, sim/scene/pose.h's PoseToWorldMotion composed with
// the grid's X_WG); X_FM = X_WF⁻¹·X_WM is the same pose in the fixed body's grid frame F (what the
// narrow phase and the broad phase read). Both are computed once per pose of the free DOFs
// (PlaceAtPose); a V0 or load search that moves the body along its press direction slides the
// placement (Slid) instead of rebuilding it from a changed pose, since a translation along a fixed
// direction changes only the translation parts: X_WM(t) = T(t·d_W)·X_WM(0), X_FM(t) = T(t·d_F)·X_FM(0).
// The slid placement equals the rebuilt one up to rounding (a few 1e-16 relative).

#include <Eigen/Geometry>

#include "sim/scene/pose.h"
#include "sim/scene/scene.h"

namespace jointsynth {

/// A unit direction in both frames: d_W (world) and d_F = R_FW·d_W (the fixed grid frame).
struct SlideDirection {
  Eigen::Vector3d d_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d d_F = Eigen::Vector3d::Zero();
};

struct Placement {
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_FM = Eigen::Isometry3d::Identity();

  /// This placement moved by distance_mm along `direction`.
  Placement Slid(const SlideDirection& direction, double distance_mm) const {
    Placement p = *this;
    p.X_WM.translation() += distance_mm * direction.d_W;
    p.X_FM.translation() += distance_mm * direction.d_F;
    return p;
  }
};

/// The moving body of `scene` at `pose` (motion frame N: mm and rad, sim/scene/pose.h).
inline Placement PlaceAtPose(const Scene& scene, const PoseVector& pose) {
  Placement p;
  p.X_WM = PoseToWorldMotion(pose, scene.origin_W_mm, scene.R_WN) * scene.moving.grid().X_WG();
  p.X_FM = scene.fixed.grid().X_WG().inverse() * p.X_WM;
  return p;
}

/// The unit world direction d_W in both frames of `scene`.
inline SlideDirection SlideDirectionOf(const Scene& scene, const Eigen::Vector3d& d_W) {
  return {d_W, scene.fixed.grid().X_WG().linear().transpose() * d_W};
}

}  // namespace jointsynth
