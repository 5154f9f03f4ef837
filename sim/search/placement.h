#pragma once
// Placement: where the moving body is at one pose, in the two frames the measures read. X_WM is the
// moving grid's world pose (what Bullet hosts: sim/scene/pose.h's PoseToWorldMotion composed with the
// grid's X_WG); X_FM = X_WF⁻¹·X_WM is the same pose in the fixed body's grid frame F (what the narrow
// and broad phases read).
//
// A PosePlacer places one pose of the free DOFs and its slides: along the motion frame's vertical
// (the V0 search's y, AtVertical) and along a world direction (the load solve's τ, Slid). What does
// not change along a slide (the rotation, its trigonometry, the terms of the translation that do not
// hold the slid coordinate) is computed once, in the constructor. Each placement is bitwise the one
// that rebuilding the slid pose gives (the translation is summed in the same order as
// PoseToWorldMotion and Eigen's transform products sum it), so a search that slides reads exactly the
// values of one that rebuilds: the paths do not change.

#include <Eigen/Geometry>

#include "sim/scene/pose.h"
#include "sim/scene/scene.h"

namespace jointsynth {

struct Placement {
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_FM = Eigen::Isometry3d::Identity();
};

class PosePlacer {
 public:
  /// `pose` in the motion frame N of `scene` (mm and rad). The scene must outlive the placer.
  PosePlacer(const Scene& scene, const PoseVector& pose);

  /// The pose itself: PoseToWorldMotion(pose)·X_WG, bitwise.
  Placement AtPose() const { return AtVertical(pose_[1]); }
  /// The pose with its vertical component (pose[1], mm) set to y_mm, bitwise as if rebuilt.
  Placement AtVertical(double y_mm) const;
  /// `p` moved by tau_mm along the unit world direction d_W: X_WM = T(τ·d_W)·p.X_WM, X_FM = X_WF⁻¹·X_WM.
  Placement Slid(const Placement& p, const Eigen::Vector3d& d_W, double tau_mm) const;

  /// X_WF⁻¹ = X_FW (the fixed grid's world pose, inverted once).
  const Eigen::Isometry3d& X_FW() const { return X_FW_; }

 private:
  Placement Finish(const Eigen::Isometry3d& X_WM) const;

  PoseVector pose_;
  Eigen::Matrix3d R_WN_;
  Eigen::Isometry3d turn_W_;  // TurnAboutOrigin(pose): the rotation, translation c − R·c
  Eigen::Isometry3d X_WG_;    // the moving grid's placed pose
  Eigen::Isometry3d X_FW_;
};

}  // namespace jointsynth
