// Tests sim/scene/pose.h: the rotation order of docs/method.md#pose, the rotation about the origin, the motion frame,
// and the round trip between pose vectors and world motions.
#include "sim/scene/pose.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

TEST(Pose, NamesAndAxisAliases) {
  EXPECT_EQ(ParseDofName("ry"), Dof::kRoll);
  EXPECT_EQ(ParseDofName("rx"), Dof::kPitch);
  EXPECT_EQ(ParseDofName("rz"), Dof::kYaw);
  EXPECT_EQ(ParseDofName("depth"), Dof::kZ);
  EXPECT_EQ(ParseDofName("Roll"), std::nullopt);
  for (int d = 0; d < kNumDofs; ++d) EXPECT_EQ(ParseDofName(DofName(Dof(d))), Dof(d));
  EXPECT_DOUBLE_EQ(DofFromFileUnit(Dof::kYaw, 180.0), M_PI);
  EXPECT_DOUBLE_EQ(DofFromFileUnit(Dof::kX, 2.5), 2.5);
}

TEST(Pose, RollIsAboutVerticalPitchAboutHorizontalYawAboutDepth) {
  // A 90° roll takes +x (horizontal) to −z: rotation about +y.
  EXPECT_TRUE((PoseRotation(M_PI / 2, 0, 0) * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitZ()));
  // A 90° pitch takes +y to +z: about +x.
  EXPECT_TRUE((PoseRotation(0, M_PI / 2, 0) * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ()));
  // A 90° yaw takes +x to +y: about +z.
  EXPECT_TRUE((PoseRotation(0, 0, M_PI / 2) * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

TEST(Pose, OrderIsRollThenYawThenPitchFromTheLeft) {
  // R = R_y(roll)·R_z(yaw)·R_x(pitch): pitch acts first on a vector.
  const double r = 0.3, p = -0.4, y = 0.2;
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(r, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                   Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                   Eigen::AngleAxisd(p, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(PoseRotation(r, p, y).isApprox(expected, 1e-15));
}

TEST(Pose, RotationIsAboutTheOriginAndTheOriginOnlyTranslates) {
  const Eigen::Vector3d c(5, -2, 7);
  PoseVector pose;
  pose << 1, 2, 3, 0.5, 0.1, -0.2;
  const Eigen::Isometry3d m = PoseToWorldMotion(pose, c, Eigen::Matrix3d::Identity());
  EXPECT_TRUE((m * c).isApprox(c + Eigen::Vector3d(1, 2, 3)));
}

TEST(Pose, MotionFrameMapsPoseAxesToWorldDirections) {
  // Vertical = world +z, horizontal = world +x, so depth = z × x = +y.
  Eigen::Matrix3d R_WN;
  R_WN.col(0) = Eigen::Vector3d::UnitX();
  R_WN.col(1) = Eigen::Vector3d::UnitZ();
  R_WN.col(2) = Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d::UnitX());
  PoseVector pose = PoseVector::Zero();
  pose[1] = 2.0;  // vertical
  const Eigen::Isometry3d m = PoseToWorldMotion(pose, Eigen::Vector3d::Zero(), R_WN);
  EXPECT_TRUE(m.translation().isApprox(Eigen::Vector3d(0, 0, 2)));
  pose.setZero();
  pose[3] = M_PI / 2;  // roll: about vertical (world z): world x -> world y
  const Eigen::Isometry3d r = PoseToWorldMotion(pose, Eigen::Vector3d::Zero(), R_WN);
  EXPECT_TRUE((r.linear() * Eigen::Vector3d::UnitX()).isApprox(-R_WN.col(2)));
}

TEST(Pose, DofAxisIsWhereASmallChangeOfTheDofMovesOrTurnsTheBody) {
  // A tilted motion frame; the axis read off PoseToWorldMotion by central differences at the zero
  // pose: a translation's velocity, or a rotation's angular velocity (the skew part of dR/dθ).
  const Eigen::Matrix3d R_WN = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d c(3, -1, 4);
  const double e = 1e-6;
  for (int d = 0; d < kNumDofs; ++d) {
    PoseVector plus = PoseVector::Zero(), minus = PoseVector::Zero();
    plus[d] = e;
    minus[d] = -e;
    const Eigen::Isometry3d a = PoseToWorldMotion(plus, c, R_WN), b = PoseToWorldMotion(minus, c, R_WN);
    Eigen::Vector3d expected;
    if (IsAngular(Dof(d))) {
      const Eigen::Matrix3d W = (a.linear() - b.linear()) / (2 * e);
      expected = Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0));
    } else {
      expected = (a * c - b * c) / (2 * e);
    }
    EXPECT_LT((DofAxis_W(R_WN, Dof(d)) - expected).norm(), 1e-8) << DofName(Dof(d));
  }
}

TEST(Pose, WorldMotionRoundTrips) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  Eigen::Matrix3d R_WN = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (int t = 0; t < 100; ++t) {
    PoseVector pose;
    for (int i = 0; i < 6; ++i) pose[i] = u(rng);
    const Eigen::Vector3d c(u(rng), u(rng), u(rng));
    const PoseVector back = WorldMotionToPose(PoseToWorldMotion(pose, c, R_WN), c, R_WN);
    EXPECT_LT((back - pose).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace jointsynth
