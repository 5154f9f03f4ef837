// Tests sim/scene/joint_coordinates.h, the joint coordinate system of docs/coordinates.md.
//  - analytic poses on both sides: a rotation about each anatomical axis (built from the anatomy, not
//    from the code's basis) reads as that coordinate alone, with the sign of the anatomical sense it
//    names (the talus's anterior end up = dorsiflexion, superior side lateral = inversion, anterior end
//    medial = internal rotation), and a translation along each direction as that translation;
//  - the mirrored subject: a right foot and its mirror image (a left foot) moved by the mirrored
//    motion give the same six numbers, for random motions and for anatomy frames not aligned with
//    the world;
//  - the inverse, ISB's calcaneus-relative-to-talus angles (exactly the negatives), the Cardan order
//    (a brute-force product of the three rotations in the test), the side and the stepped-DOF alias.
#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sim/scene/joint_coordinates.h"
#include "sim/scene/pose.h"

namespace jointsynth {
namespace {

constexpr double kDeg = M_PI / 180.0;
// Round-off of a few rotations and a sum of 1e2 mm terms: 1e-12 rad and 1e-11 mm are ~1e4·ε.
constexpr double kAngleTol = 1e-10, kMmTol = 1e-10;

// A right foot in LPS-like scanner axes (medial = superior × anterior) and its mirror in x.
AnatomicalFrame RightFoot(const Eigen::Matrix3d& Q = Eigen::Matrix3d::Identity()) {
  const Eigen::Vector3d S = Q * Eigen::Vector3d(0, 0, 1), A = Q * Eigen::Vector3d(-0.2419858, -0.9702798, 0).normalized();
  return AnatomicalFrame{S, A, S.cross(A)};
}
Eigen::Matrix3d MirrorX() { return Eigen::Vector3d(-1, 1, 1).asDiagonal(); }
AnatomicalFrame Mirrored(const AnatomicalFrame& a) {
  return AnatomicalFrame{MirrorX() * a.superior_W, MirrorX() * a.anterior_W, MirrorX() * a.medial_W};
}

Eigen::Isometry3d TurnAbout(const Eigen::Vector3d& axis_W, double angle_rad, const Eigen::Vector3d& c) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle_rad, axis_W.normalized()).toRotationMatrix();
  X.translation() = c - X.linear() * c;
  return X;
}

TEST(JointCoordinatesTest, SideIsTheHandednessOfTheAnatomy) {
  EXPECT_EQ(SideOf(RightFoot()), FootSide::kRight);
  EXPECT_EQ(SideOf(Mirrored(RightFoot())), FootSide::kLeft);
  EXPECT_EQ(SideOf(AnatomicalFrame{}), FootSide::kLeft);  // the default: superior +y, anterior +z, medial −x
  EXPECT_EQ(FootSideName(FootSide::kRight), "right");
}

TEST(JointCoordinatesTest, ZeroAtTheScannedPose) {
  const Eigen::Vector3d c(-48.7, -149.7, -104.5);
  for (const AnatomicalFrame& a : {RightFoot(), Mirrored(RightFoot())})
    for (double v : JointCoordinatesOfMotion(Eigen::Isometry3d::Identity(), c, a)) EXPECT_EQ(v, 0.0);
}

// Each anatomical motion, built from the anatomical words and the foot's own directions, on both feet.
TEST(JointCoordinatesTest, AnalyticPosesReadAsTheirAnatomicalNamesOnBothSides) {
  const Eigen::Vector3d c(10, -20, 5);
  for (const bool left : {false, true}) {
    const AnatomicalFrame a = left ? Mirrored(RightFoot()) : RightFoot();
    const Eigen::Vector3d S = a.superior_W, A = a.anterior_W.normalized(), M = a.medial_W, L = -M;
    const double theta = 7.5 * kDeg;
    struct Case {
      const char* what;
      Eigen::Vector3d axis;  // the turn's axis, chosen so that the stated point moves the stated way
      Eigen::Vector3d from, towards;
      int coordinate;
    };
    // A positive turn about n carries u towards n × u. Dorsiflexion: anterior towards superior, so
    // n = A × S (lateral for a right foot). Inversion: superior towards lateral: n = S × L. Internal
    // rotation: anterior towards medial: n = A × M.
    const Case cases[] = {{"dorsiflexion", A.cross(S), A, S, 0},
                          {"inversion", S.cross(L), S, L, 1},
                          {"internal rotation", A.cross(M), A, M, 2}};
    for (const Case& k : cases) {
      const Eigen::Isometry3d X = TurnAbout(k.axis, theta, c);
      // The test's own check that the motion is what it is called: `from` turns towards `towards`.
      ASSERT_GT((X.linear() * k.from).dot(k.towards), 0.1) << k.what;
      const JointCoordinates q = JointCoordinatesOfMotion(X, c, a);
      for (int i = 0; i < 6; ++i)
        EXPECT_NEAR(q[i], i == k.coordinate ? 7.5 : 0.0, kAngleTol) << k.what << (left ? " left" : " right") << " " << i;
    }
    // Translations: 1.5 mm medial, −2 mm (posterior), 0.25 mm superior.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = 1.5 * M - 2.0 * A + 0.25 * S;
    const JointCoordinates q = JointCoordinatesOfMotion(T, c, a);
    EXPECT_NEAR(q[3], 1.5, kMmTol);
    EXPECT_NEAR(q[4], -2.0, kMmTol);
    EXPECT_NEAR(q[5], 0.25, kMmTol);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(q[i], 0.0, kAngleTol);
    // A turn about an axis through c leaves the origin in place: no translation.
    const JointCoordinates turned = JointCoordinatesOfMotion(TurnAbout(S + A, 0.3, c), c, a);
    for (int i = 3; i < 6; ++i) EXPECT_NEAR(turned[i], 0.0, kMmTol);
  }
}

// The Cardan order against a brute-force product in the test: R_W = B·R_Y(ie_int)·R_X(inv)·R_Z(dp)·Bᵀ
// with B = [A S L] written out here.
TEST(JointCoordinatesTest, CardanOrderIsInternalThenInversionThenDorsiflexion) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-40, 40), mm(-5, 5);
  for (int trial = 0; trial < 50; ++trial) {
    const AnatomicalFrame a = trial % 2 ? Mirrored(RightFoot()) : RightFoot();
    Eigen::Matrix3d B;
    B << a.anterior_W.normalized(), a.superior_W, -a.medial_W;
    const double dp = angle(rng), inv = angle(rng), ir = angle(rng);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(ir * kDeg, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(inv * kDeg, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(dp * kDeg, Eigen::Vector3d::UnitZ())).toRotationMatrix();
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d c(3, 4, 5), t(mm(rng), mm(rng), mm(rng));
    X.linear() = B * R * B.transpose();
    X.translation() = c - X.linear() * c + t;
    const JointCoordinates q = JointCoordinatesOfMotion(X, c, a);
    EXPECT_NEAR(q[0], dp, 1e-9);
    EXPECT_NEAR(q[1], inv, 1e-9);
    EXPECT_NEAR(q[2], ir, 1e-9);
    EXPECT_NEAR(q[3], t.dot(a.medial_W), kMmTol);
    EXPECT_NEAR(q[4], t.dot(a.anterior_W.normalized()), kMmTol);
    EXPECT_NEAR(q[5], t.dot(a.superior_W), kMmTol);
    // The inverse gives the same motion back.
    const Eigen::Isometry3d back = MotionOfJointCoordinates(q, c, a);
    EXPECT_LT((back.matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// ISB reports the calcaneus relative to the talus. Reading the inverse motion (the calcaneus moved
// on a fixed talus) with the roles of the axes swapped (e1 stays on the talus, e3 on the calcaneus):
// R⁻¹ = R_Z(−dp)·R_X(−inv)·R_Y(−ir) exactly, so ISB's angles are the negatives of these.
TEST(JointCoordinatesTest, IsbCalcaneusRelativeToTalusAnglesAreTheNegatives) {
  const AnatomicalFrame a = RightFoot();
  const JointCoordinates q{12, -6, 4, 0, 0, 0};
  const Eigen::Isometry3d X = MotionOfJointCoordinates(q, Eigen::Vector3d::Zero(), a);
  Eigen::Matrix3d B;
  B << a.anterior_W.normalized(), a.superior_W, -a.medial_W;
  const Eigen::Matrix3d R_inv = B.transpose() * X.linear().transpose() * B;
  // Decompose R_inv as R_Z(α)·R_X(β)·R_Y(γ) (ISB's e1 = Z on the talus first): row 2 is
  // (−cos β sin γ, sin β, cos β cos γ), column 1 is (−sin α cos β, cos α cos β, sin β).
  const double beta = std::asin(R_inv(2, 1)) / kDeg;
  const double alpha = std::atan2(-R_inv(0, 1), R_inv(1, 1)) / kDeg;
  const double gamma = std::atan2(-R_inv(2, 0), R_inv(2, 2)) / kDeg;
  EXPECT_NEAR(alpha, -12, 1e-9);
  EXPECT_NEAR(beta, 6, 1e-9);
  EXPECT_NEAR(gamma, -4, 1e-9);
}

// The mirrored subject: the left foot is the right one reflected (x → −x), and so is its motion
// (X_left = M·X_right·M, its origin M·c). The six coordinates agree to round-off, signs included.
TEST(JointCoordinatesTest, MirroredSubjectGivesTheSameCoordinates) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Matrix3d M = MirrorX();
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Matrix3d Q = Eigen::AngleAxisd(u(rng) * M_PI, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
                                  .toRotationMatrix();
    const AnatomicalFrame right = RightFoot(trial % 3 ? Q : Eigen::Matrix3d::Identity());
    const AnatomicalFrame left = Mirrored(right);
    const Eigen::Vector3d c(u(rng) * 100, u(rng) * 100, u(rng) * 100);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::AngleAxisd(u(rng) * 0.6, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    X.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3;
    Eigen::Isometry3d X_left = Eigen::Isometry3d::Identity();
    X_left.linear() = M * X.linear() * M;
    X_left.translation() = M * X.translation();
    const JointCoordinates qr = JointCoordinatesOfMotion(X, c, right);
    const JointCoordinates ql = JointCoordinatesOfMotion(X_left, M * c, left);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(qr[i], ql[i], 1e-9) << "trial " << trial << " coordinate " << i;
  }
}

// Poses in the motion frame, as `joint-scene --frame anatomy` writes them: horizontal = medial,
// vertical = superior, so depth = medial × superior, which is +anterior for a right foot (M = S × A)
// and −anterior for a left one (M = A × S). Inversion (superior towards lateral) turns about S × L:
// +anterior on the right, −anterior on the left. So a positive yaw is inversion on both sides.
TEST(JointCoordinatesTest, AliasOfTheSteppedDofFollowsItsAxisAndSign) {
  for (const bool left : {false, true}) {
    const AnatomicalFrame a = left ? Mirrored(RightFoot()) : RightFoot();
    Eigen::Matrix3d R_WN;  // columns horizontal, vertical, depth
    R_WN.col(0) = a.medial_W;
    R_WN.col(1) = a.superior_W;
    R_WN.col(2) = a.medial_W.cross(a.superior_W);
    const std::optional<AnatomicalAlias> yaw = AnatomicalAliasOf(Dof::kYaw, R_WN, a);
    ASSERT_TRUE(yaw);
    EXPECT_EQ(yaw->coordinate, JointCoordinate::kInversionEversion);
    EXPECT_EQ(yaw->sign, 1) << (left ? "left" : "right");
    EXPECT_NEAR(yaw->off_axis_deg, 0, 1e-5);
    PoseVector pose = PoseVector::Zero();
    pose[5] = 3 * kDeg;
    const JointCoordinates q = JointCoordinatesOfPose(pose, Eigen::Vector3d::Zero(), R_WN, a);
    EXPECT_NEAR(q[1], 3.0, 1e-9);
    // Roll turns about +superior. Internal rotation (anterior towards medial) turns about A × M:
    // A × (S × A) = S on the right, A × (A × S) = −S on the left. So +roll is internal rotation on the
    // right and external on the left: this frame mirrors roll with the foot, not yaw.
    const std::optional<AnatomicalAlias> roll = AnatomicalAliasOf(Dof::kRoll, R_WN, a);
    ASSERT_TRUE(roll);
    EXPECT_EQ(roll->coordinate, JointCoordinate::kInternalExternal);
    EXPECT_EQ(roll->sign, left ? -1 : 1);
    const std::optional<AnatomicalAlias> x = AnatomicalAliasOf(Dof::kX, R_WN, a);
    ASSERT_TRUE(x);
    EXPECT_EQ(x->coordinate, JointCoordinate::kMedialLateral);
    EXPECT_EQ(x->sign, 1);
    const auto found = DofForCoordinate(JointCoordinate::kInversionEversion, R_WN, a);
    ASSERT_TRUE(found);
    EXPECT_EQ(found->first, Dof::kYaw);
    EXPECT_EQ(SteppedDofLabel(Dof::kYaw, R_WN, a), "yaw = inversion (+) / eversion (deg)");
    EXPECT_EQ(SteppedDofLabel(Dof::kRoll, R_WN, a),
              left ? "roll = external rotation (+) / internal rotation (deg)"
                   : "roll = internal rotation (+) / external rotation (deg)");
  }
  // 14° off (the JMA scenes' scanner frame): no alias, and the label is the DOF's own.
  const AnatomicalFrame a = RightFoot();
  Eigen::Matrix3d R_WN;
  R_WN << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // columns: horizontal +x, vertical +z, depth = x × z = −y
  ASSERT_NEAR(R_WN.determinant(), 1, 1e-12);
  EXPECT_FALSE(AnatomicalAliasOf(Dof::kYaw, R_WN, a));
  EXPECT_EQ(SteppedDofLabel(Dof::kYaw, R_WN, a), "yaw (deg)");
}

TEST(JointCoordinatesTest, NamesParseAndLabel) {
  EXPECT_EQ(ParseJointCoordinateName("inversion_eversion"), JointCoordinate::kInversionEversion);
  EXPECT_EQ(ParseJointCoordinateName("medial_lateral_mm"), JointCoordinate::kMedialLateral);
  EXPECT_FALSE(ParseJointCoordinateName("inversion"));
  EXPECT_EQ(JointCoordinateLabel(JointCoordinate::kInversionEversion, -1), "eversion (+) / inversion");
  EXPECT_EQ(std::string(kJointCoordinateColumns[2]), "internal_external_deg");
}

}  // namespace
}  // namespace jointsynth
