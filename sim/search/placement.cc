#include "sim/search/placement.h"

namespace jointsynth {

PosePlacer::PosePlacer(const Scene& scene, const PoseVector& pose)
    : pose_(pose),
      R_WN_(scene.R_WN),
      turn_W_(TurnAboutOrigin(pose, scene.origin_W_mm, scene.R_WN)),
      X_WG_(scene.moving.grid().X_WG()),
      X_FW_(scene.fixed.grid().X_WG().inverse()) {}

Placement PosePlacer::Finish(const Eigen::Isometry3d& X_WM) const { return {X_WM, X_FW_ * X_WM}; }

Placement PosePlacer::AtVertical(double y_mm) const {
  PoseVector at = pose_;
  at[1] = y_mm;
  return Finish(TranslatedBy(turn_W_, at, R_WN_) * X_WG_);
}

Placement PosePlacer::Slid(const Placement& p, const Eigen::Vector3d& d_W, double tau_mm) const {
  return Finish(Eigen::Translation3d(tau_mm * d_W) * p.X_WM);
}

}  // namespace jointsynth
