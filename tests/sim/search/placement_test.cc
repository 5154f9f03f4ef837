// Tests sim/search/placement.h: a placement slid along the vertical or along a direction is bitwise the
// placement of the rebuilt pose (PoseToWorldMotion composed with the moving grid, X_FM = X_WF⁻¹·X_WM),
// so that the V0 and load searches read exactly what they read when they rebuilt each pose; and the
// placed pose moves the moving body's points as docs/method.md#pose says, c + R·(p − c) + t.
#include "sim/search/placement.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "sim/scene/scene_file.h"

namespace jointsynth {
namespace {

// The tilted motion frame and off-centre origin of a real scene make every product non-trivial.
Scene TiltedScene() {
  Expected<Scene> scene = LoadScene(std::filesystem::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "cube_over_sphere.toml");
  EXPECT_TRUE(scene.ok()) << scene.error().ToString();
  Scene s = *std::move(scene);
  s.R_WN = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1.0, -0.2).normalized()).toRotationMatrix();
  s.origin_W_mm = Eigen::Vector3d(1.7, -3.1, 2.3);
  return s;
}

TEST(Placement, SlidesAreBitwiseTheRebuiltPose) {
  const Scene scene = TiltedScene();
  PoseVector pose;
  pose << 0.3, -1.2, 0.7, 0.11, -0.23, 0.37;
  const PosePlacer placer(scene, pose);
  const Eigen::Isometry3d X_WF = scene.fixed.grid().X_WG();
  for (double y : {-1.2, -1.2 + 1e-9, 0.05, 3.75, -17.0}) {
    PoseVector q = pose;
    q[1] = y;
    const Eigen::Isometry3d X_WM = PoseToWorldMotion(q, scene.origin_W_mm, scene.R_WN) * scene.moving.grid().X_WG();
    const Placement p = placer.AtVertical(y);
    EXPECT_EQ(p.X_WM.matrix(), X_WM.matrix()) << y;
    EXPECT_EQ(p.X_FM.matrix(), (X_WF.inverse() * X_WM).matrix()) << y;
  }
  EXPECT_EQ(placer.AtPose().X_WM.matrix(), placer.AtVertical(pose[1]).X_WM.matrix());
  const Eigen::Vector3d d_W = Eigen::Vector3d(0.2, -0.9, 0.4).normalized();
  const Placement base = placer.AtPose();
  for (double tau : {0.0, 1e-7, 0.8, -2.5}) {
    const Eigen::Isometry3d X_WM = Eigen::Translation3d(tau * d_W) * base.X_WM;
    const Placement p = placer.Slid(base, d_W, tau);
    EXPECT_EQ(p.X_WM.matrix(), X_WM.matrix()) << tau;
    EXPECT_EQ(p.X_FM.matrix(), (X_WF.inverse() * X_WM).matrix()) << tau;
  }
}

TEST(Placement, MovesTheBodysPointsAboutItsOriginByThePose) {
  const Scene scene = TiltedScene();
  PoseVector pose;
  pose << 0.3, -1.2, 0.7, 0.11, -0.23, 0.37;
  const Placement p = PosePlacer(scene, pose).AtVertical(2.0);
  pose[1] = 2.0;
  // In the motion frame N: p' = c + R·(p − c) + t, R = R_y(roll)·R_z(yaw)·R_x(pitch).
  const Eigen::Matrix3d R_N = Eigen::AngleAxisd(pose[3], Eigen::Vector3d::UnitY()).toRotationMatrix() *
                              Eigen::AngleAxisd(pose[5], Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                              Eigen::AngleAxisd(pose[4], Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d& R_WN = scene.R_WN;
  const Eigen::Vector3d& c_W = scene.origin_W_mm;
  for (const Eigen::Vector3d& g : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, -2, 7), Eigen::Vector3d(-3, 5, 1)}) {
    const Eigen::Vector3d x_W = scene.moving.grid().X_WG() * g;  // the grid point at the zero pose
    const Eigen::Vector3d expected = c_W + R_WN * (R_N * (R_WN.transpose() * (x_W - c_W)) + pose.head<3>());
    EXPECT_LT((p.X_WM * g - expected).norm(), 1e-12);
    EXPECT_LT((scene.fixed.grid().X_WG() * (p.X_FM * g) - expected).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace jointsynth
