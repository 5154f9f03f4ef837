// Tests of sim/invivo/invivo.h: the path's range, the Manter axis against the screw phantom's own
// axis convention, θ of baseline (b) against its defining equation and an analytic case, the
// refusals, the baselines' errors against motions built to match them, a mirrored subject (shapes,
// and Norm_01's meshes in the Real suite), and the synthetic round trip: kinematics computed
// analytically from a screw phantom's true motion (Validate suite: it runs the robust path).
#include "sim/invivo/invivo.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sim/scene/scene_file.h"
#include "sim/validation/screw_phantom.h"
#include "voxel/geometry/mesh_io.h"
#include "voxel/geometry/surface_io.h"

namespace jointsynth {
namespace {

// A worst case for the tests that do not look at frames without a prediction.
const InvivoWorstCase kWorst{180.0, 10.0};

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("jointsynth_invivo_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string JmaRow(const Eigen::Matrix4d& m) {
  std::string s;
  char buf[64];
  for (int k = 0; k < 16; ++k) {
    std::snprintf(buf, sizeof buf, "%.17g", m(k / 4, k % 4));
    if (k) s += ',';
    s += buf;
  }
  return s + "\n";
}

Eigen::Isometry3d RandomRigid(std::mt19937& rng, double max_translation) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
                   .toRotationMatrix();
  X.translation() = max_translation * Eigen::Vector3d(u(rng), u(rng), u(rng));
  return X;
}

TEST(InvivoPathMotion, RoundsTheMeasuredRangeOutwardsToMultiplesOfByAnchoredAtZero) {
  MotionSpec m;
  m.step = Dof::kYaw;
  m.from = -10 * kDeg;
  m.to = 10 * kDeg;
  m.by = 1 * kDeg;
  MotionSpec r = InvivoPathMotion(m, {-10.3 * kDeg, 4.2 * kDeg, 0.0});
  EXPECT_NEAR(r.from / kDeg, -11, 1e-12);
  EXPECT_NEAR(r.to / kDeg, 5, 1e-12);
  EXPECT_NEAR(r.by / kDeg, 1, 1e-12);
  m.by = -2.5 * kDeg;  // the sign of the scene's by does not matter: the path runs upwards
  r = InvivoPathMotion(m, {1.1 * kDeg, 11.3 * kDeg});
  EXPECT_NEAR(r.from / kDeg, 0, 1e-12);
  EXPECT_NEAR(r.to / kDeg, 12.5, 1e-12);
  EXPECT_GT(r.by, 0);
  r = InvivoPathMotion(m, {-5 * kDeg, 5 * kDeg});  // exact multiples stay
  EXPECT_NEAR(r.from / kDeg, -5, 1e-12);
  EXPECT_NEAR(r.to / kDeg, 5, 1e-12);
}

TEST(FixedAxis, ManterAxisIsTheScrewPhantomsAxisAt42And16) {
  // The phantom's convention (superior +y, anterior +z, medial +x) is an independent formula for the
  // same axis: a = (cos A sin B, sin A, cos A cos B).
  AnatomicalFrame anatomy;
  anatomy.superior_W = {0, 1, 0};
  anatomy.anterior_W = {0, 0, 1};
  anatomy.medial_W = {1, 0, 0};
  const Eigen::Vector3d expected = ScrewAxisDirection(42 * kDeg, 16 * kDeg);
  EXPECT_NEAR((ManterAxis_W(anatomy) - expected).norm(), 0, 1e-15);
}

TEST(FixedAxis, AngleSolvesItsEquationAndIsExactAboutTheSteppedAxis) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d c(1, 2, 3);
  // About the depth axis itself yaw is the rotation angle.
  for (double yaw : {-20.0, -3.0, 0.0, 7.5, 30.0})
    EXPECT_NEAR(*FixedAxisAngle(Eigen::Vector3d::UnitZ(), c, I, Dof::kYaw, yaw * kDeg) / kDeg, yaw, 1e-9);
  // An oblique axis: θ reproduces the stepped value (R_N(1,0) = sin yaw, the pose's definition) and is
  // the root nearest 0 (its sign follows d·z > 0 and it exceeds the stepped value, |d·z| < 1).
  const Eigen::Vector3d d = Eigen::Vector3d(0.5, 0.4, 0.7).normalized();
  for (double yaw : {-11.0, -2.0, 4.0, 11.0}) {
    const std::optional<double> theta = FixedAxisAngle(d, c, I, Dof::kYaw, yaw * kDeg);
    ASSERT_TRUE(theta);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(*theta, d).toRotationMatrix();
    EXPECT_NEAR(R(1, 0), std::sin(yaw * kDeg), 1e-12);
    EXPECT_GT(*theta * yaw, 0);
    EXPECT_GT(std::abs(*theta), std::abs(yaw * kDeg));
    EXPECT_LT(std::abs(*theta), 90 * kDeg);
  }
  // Roll about a vertical-ish axis, in a motion frame that is not the world's.
  Eigen::Matrix3d R_WN;
  R_WN << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // vertical = world z
  const std::optional<double> theta = FixedAxisAngle(Eigen::Vector3d(0.1, -0.2, 0.97).normalized(), c, R_WN,
                                                     Dof::kRoll, 5 * kDeg);
  ASSERT_TRUE(theta);
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = Eigen::AngleAxisd(*theta, Eigen::Vector3d(0.1, -0.2, 0.97).normalized()).toRotationMatrix();
  motion.translation() = c - motion.linear() * c;
  EXPECT_NEAR(WorldMotionToPose(motion, c, R_WN)[3] / kDeg, 5.0, 1e-9);
  // A yaw of 60° about an axis 78° from depth needs more than 90°: no root.
  EXPECT_FALSE(FixedAxisAngle(Eigen::Vector3d(0.2, 0.977, 0.2).normalized(), c, I, Dof::kYaw, 60 * kDeg));
}

// A small scene of shapes: a box under an ellipsoid (centre `moving_centre`), stepping `step`.
Scene ShapeScene(const std::string& step, const Eigen::Vector3d& moving_centre, const std::string& frame,
                 const std::string& anatomy) {
  char centre[128];
  std::snprintf(centre, sizeof centre, "[%.17g, %.17g, %.17g]", moving_centre.x(), moving_centre.y(),
                moving_centre.z());
  const std::string toml = R"(version = 1
[[body]]
name = "fixed"
fixed = true
voxel_mm = 1.0
shape = { box = [10, 4, 10] }
center_mm = [0.0, 0.0, 0.0]
[[body]]
name = "moving"
voxel_mm = 1.0
shape = { ellipsoid = [7, 5, 9] }
center_mm = )" + std::string(centre) + "\n" + frame + "\n" + anatomy + R"(
[motion]
step = ")" + step + R"("
from = -5.0
to = 5.0
by = 1.0
)";
  Expected<SceneSpec> spec = ParseSceneString(toml, "shapes.toml");
  EXPECT_TRUE(spec.ok()) << spec.error().ToString();
  Expected<Scene> scene = BuildScene(std::move(spec).value());
  EXPECT_TRUE(scene.ok()) << scene.error().ToString();
  return std::move(scene).value();
}

const char* kRightFrame = "[frame]\nvertical = [0.0, 0.0, 1.0]\nhorizontal = [1.0, 0.0, 0.0]";
const char* kRightAnatomy =
    "[anatomy]\nsuperior = [0.0, 0.0, 1.0]\nanterior = [-0.2420, -0.9703, 0.0]\nmedial = [0.9703, -0.2420, 0.0]";
// The same mirrored left to right (x → −x): depth = horizontal × vertical flips with it, and the medial
// of a left foot is anterior × superior.
const char* kLeftFrame = "[frame]\nvertical = [0.0, 0.0, 1.0]\nhorizontal = [-1.0, 0.0, 0.0]";
const char* kLeftAnatomy =
    "[anatomy]\nsuperior = [0.0, 0.0, 1.0]\nanterior = [0.2420, -0.9703, 0.0]\nmedial = [-0.9703, -0.2420, 0.0]";

std::vector<InvivoFrame> FramesFromPoses(const std::vector<PoseVector>& poses, Dof step) {
  std::vector<InvivoFrame> frames(poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    frames[k].label = std::to_string(k);
    frames[k].measured = poses[k];
    frames[k].step_value = poses[k][static_cast<int>(step)];
  }
  return frames;
}

TEST(Baselines, ZeroErrorOnTheirOwnMotionsAndFixedAxisTranslationIsNoCouplings) {
  const Scene scene = ShapeScene("yaw", {1, 2, 6}, kRightFrame, kRightAnatomy);
  const Eigen::Vector3d d = ManterAxis_W(scene.spec.anatomy);
  // Measured = rotations about Manter's axis with a translation: the fixed axis's rotation error is 0.
  std::vector<PoseVector> poses;
  for (double theta : {-12.0, -4.0, 3.0, 9.0}) {
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    motion.linear() = Eigen::AngleAxisd(theta * kDeg, d).toRotationMatrix();
    motion.translation() = scene.origin_W_mm - motion.linear() * scene.origin_W_mm + Eigen::Vector3d(0.3, -0.4, 1.2);
    poses.push_back(WorldMotionToPose(motion, scene.origin_W_mm, scene.R_WN));
  }
  std::vector<InvivoFrame> frames = FramesFromPoses(poses, Dof::kYaw);
  PredictionSummary none, fixed;
  Eigen::Vector3d axis;
  ComputeBaselines(scene, frames, none, fixed, axis, kWorst);
  ASSERT_TRUE(fixed.available) << fixed.refusal;
  EXPECT_NEAR((axis - d).norm(), 0, 1e-15);
  EXPECT_NEAR(fixed.rotation_rmse_deg, 0, 1e-9);
  EXPECT_NEAR(fixed.translation_rmse_mm, none.translation_rmse_mm, 1e-9);
  EXPECT_NEAR(fixed.translation_rmse_mm, std::sqrt(0.3 * 0.3 + 0.4 * 0.4 + 1.2 * 1.2), 1e-9);
  EXPECT_GT(none.rotation_rmse_deg, 3.0);  // a rotation about an oblique axis is not a pure yaw
  for (const InvivoFrame& f : frames) {
    EXPECT_NEAR(*f.fixed_axis_theta_rad, 0, 13 * kDeg);
    // No coupling: its rotation error is the angle between R_z(yaw) and the measured rotation.
    const Eigen::Matrix3d R_Q = PoseRotation(f.measured[3], f.measured[4], f.measured[5]);
    const Eigen::Matrix3d R_P = PoseRotation(0, 0, f.step_value);
    EXPECT_NEAR(f.no_coupling_error.rotation_deg, Eigen::AngleAxisd(R_P.transpose() * R_Q).angle() / kDeg, 1e-9);
    EXPECT_NEAR(f.no_coupling_error.dof[5], 0, 1e-12);
  }
  // Measured = pure yaws: no coupling is exact; the fixed axis is not.
  for (PoseVector& p : poses) {
    const double yaw = p[5];
    p.setZero();
    p[5] = yaw;
  }
  frames = FramesFromPoses(poses, Dof::kYaw);
  ComputeBaselines(scene, frames, none, fixed, axis, kWorst);
  EXPECT_NEAR(none.rotation_rmse_deg, 0, 1e-9);
  EXPECT_NEAR(none.translation_rmse_mm, 0, 1e-12);
  EXPECT_GT(fixed.rotation_rmse_deg, 1.0);
}

TEST(Baselines, RefusesATranslationStepAndAnIllPosedAxis) {
  const Scene translation = ShapeScene("horizontal", {1, 2, 6}, kRightFrame, kRightAnatomy);
  std::vector<InvivoFrame> frames = FramesFromPoses({PoseVector::Zero()}, Dof::kX);
  PredictionSummary none, fixed;
  Eigen::Vector3d axis;
  ComputeBaselines(translation, frames, none, fixed, axis, kWorst);
  EXPECT_FALSE(fixed.available);
  EXPECT_NE(fixed.refusal.find("is a translation"), std::string::npos) << fixed.refusal;
  EXPECT_FALSE(frames[0].fixed_axis.available);
  // Pitch about a horizontal axis perpendicular to Manter's: |d · axis| = 0.
  AnatomicalFrame anatomy;
  anatomy.superior_W = {0, 0, 1};
  anatomy.anterior_W = {-0.2420, -0.9703, 0};
  anatomy.medial_W = {0.9703, -0.2420, 0};
  const Eigen::Vector3d h = ManterAxis_W(anatomy).cross(Eigen::Vector3d::UnitZ()).normalized();
  char frame[256];
  std::snprintf(frame, sizeof frame, "[frame]\nvertical = [0.0, 0.0, 1.0]\nhorizontal = [%.17g, %.17g, 0.0]", h.x(),
                h.y());
  const Scene pitch = ShapeScene("pitch", {1, 2, 6}, frame, kRightAnatomy);
  frames = FramesFromPoses({PoseVector::Zero()}, Dof::kPitch);
  ComputeBaselines(pitch, frames, none, fixed, axis, kWorst);
  EXPECT_FALSE(fixed.available);
  EXPECT_NE(fixed.refusal.find("ill-posed"), std::string::npos) << fixed.refusal;
  // The verdict never counts a refused baseline as beaten.
  PredictionSummary model;
  model.rotation_rmse_deg = 0;
  none.rotation_rmse_deg = 5;
  const InvivoVerdict v = JudgeVerdict(model, none, fixed);
  EXPECT_TRUE(v.beats_no_coupling);
  EXPECT_FALSE(v.beats_both());
  EXPECT_NE(v.text.find("does not beat"), std::string::npos);
}

TEST(Verdict, MarginIsTheSmallerOfHalfADegreeAnd25Percent) {
  PredictionSummary model, none, fixed;
  none.rotation_rmse_deg = 2.6;  // margin 0.5
  fixed.rotation_rmse_deg = 1.4; // margin 0.35
  model.rotation_rmse_deg = 1.04;
  InvivoVerdict v = JudgeVerdict(model, none, fixed);
  EXPECT_DOUBLE_EQ(v.margin_no_coupling_deg, 0.5);
  EXPECT_DOUBLE_EQ(v.margin_fixed_axis_deg, 0.35);
  EXPECT_TRUE(v.beats_both());
  EXPECT_EQ(v.text.rfind("verdict: the model beats both", 0), 0u) << v.text;
  model.rotation_rmse_deg = 1.06;  // 1.4 − 0.35 = 1.05
  v = JudgeVerdict(model, none, fixed);
  EXPECT_TRUE(v.beats_no_coupling);
  EXPECT_FALSE(v.beats_fixed_axis);
  EXPECT_EQ(v.text.rfind("verdict: the model does not beat", 0), 0u) << v.text;
}

// A frame without a prediction scores the worst case in every figure (180 deg, the body's extent of
// translation, each DOF at its worst), counted and never dropped: no prediction never beats a poor one.
TEST(PredictionErrors, NoPredictionIsTheWorstCaseInEveryFigure) {
  std::vector<InvivoFrame> frames = FramesFromPoses({PoseVector::Zero(), PoseVector::Zero()}, Dof::kYaw);
  const InvivoWorstCase worst{180.0, 25.0};
  frames[0].model_error = PredictionErrors(FramePrediction{}, frames[0].measured, worst);
  PoseVector p = PoseVector::Zero();
  p[0] = 3;
  p[4] = 4 * kDeg;
  frames[1].model_error = PredictionErrors(FramePrediction{true, p}, frames[1].measured, worst);
  EXPECT_NEAR(frames[1].model_error.rotation_deg, 4, 1e-12);
  EXPECT_NEAR(frames[1].model_error.translation_mm, 3, 1e-12);
  const PredictionSummary s = Summarise("model", frames, &InvivoFrame::model_error);
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(s.frames_without_prediction, 1);
  EXPECT_NEAR(s.rotation_rmse_deg, std::sqrt((180.0 * 180.0 + 16.0) / 2), 1e-12);
  EXPECT_NEAR(s.rotation_max_deg, 180, 1e-12);
  EXPECT_NEAR(s.translation_rmse_mm, std::sqrt((25.0 * 25.0 + 9.0) / 2), 1e-12);
  EXPECT_NEAR(s.dof_rmse[0], std::sqrt((25.0 * 25.0 + 9.0) / 2), 1e-12);  // x: 25 mm, then 3 mm
  EXPECT_NEAR(s.dof_rmse[4], std::sqrt((180.0 * 180.0 + 16.0) / 2), 1e-12);  // pitch: 180 deg, then 4
  EXPECT_NEAR(s.dof_rmse[5], std::sqrt(180.0 * 180.0 / 2), 1e-12);           // yaw: 180, then 0
  // No frame with a prediction at all: the worst case itself, not a perfect 0.
  std::vector<InvivoFrame> none = FramesFromPoses({PoseVector::Zero()}, Dof::kYaw);
  none[0].model_error = PredictionErrors(FramePrediction{}, none[0].measured, worst);
  const PredictionSummary z = Summarise("model", none, &InvivoFrame::model_error);
  EXPECT_EQ(z.translation_rmse_mm, 25.0);
  EXPECT_EQ(z.rotation_rmse_deg, 180.0);
  for (int i = 0; i < 6; ++i) EXPECT_GT(z.dof_rmse[i], 0) << i;
}

// The measured-function bound by hand: frames at yaw 0, 0.2 and 3 degrees (by = 1: the first two
// share a bin, the third is alone). Frames 0 and 1 differ by ±1 mm in x and ±2° in pitch about their
// bin's mean, so each is 1 mm and 2° from its prediction; frame 2 is its own bin's mean (error 0).
TEST(MeasuredFunctionBound, BinnedMeansOfTheMeasurementByHand) {
  PoseVector a = PoseVector::Zero(), b = PoseVector::Zero(), c = PoseVector::Zero();
  a[5] = 0;
  b[5] = 0.2 * kDeg;
  c[5] = 3 * kDeg;
  a[0] = 1;
  b[0] = -1;
  a[4] = 2 * kDeg;
  b[4] = -2 * kDeg;
  c[0] = 5;  // alone in its bin: predicted exactly
  std::vector<InvivoFrame> frames = FramesFromPoses({a, b, c}, Dof::kYaw);
  const PredictionSummary s = MeasuredFunctionBound(frames, Dof::kYaw, 1 * kDeg, kWorst);
  EXPECT_EQ(s.name, "measured_function");
  EXPECT_NEAR(frames[0].measured_function.pose[0], 0, 1e-12);
  EXPECT_NEAR(frames[0].measured_function.pose[5], 0, 1e-15);         // its own stepped value
  EXPECT_NEAR(frames[1].measured_function.pose[5], 0.2 * kDeg, 1e-15);
  EXPECT_NEAR(frames[2].measured_function_error.rotation_deg, 0, 1e-9);
  EXPECT_NEAR(frames[2].measured_function_error.translation_mm, 0, 1e-12);
  EXPECT_NEAR(frames[0].measured_function_error.translation_mm, 1, 1e-12);
  // Frames 0 and 1: the prediction keeps their own yaw and has pitch 0, so the error is the 2° pitch
  // seen through the yaw (exactly 2° for frame 0, within 1e-3° for the 0.2° yaw of frame 1).
  EXPECT_NEAR(frames[0].measured_function_error.rotation_deg, 2, 1e-9);
  EXPECT_NEAR(frames[1].measured_function_error.rotation_deg, 2, 1e-3);
  EXPECT_NEAR(s.translation_rmse_mm, std::sqrt(2.0 / 3.0), 1e-12);
  EXPECT_NEAR(s.rotation_rmse_deg, std::sqrt(8.0 / 3.0), 1e-3);
}

// Mirrors a JMA series left to right: X' = P·X·P with P = diag(−1, 1, 1).
std::string MirroredJma(const std::vector<Eigen::Matrix4d>& series) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  P(0, 0) = -1;
  std::string text;
  for (const Eigen::Matrix4d& X : series) text += JmaRow(P * X * P);
  return text;
}

TEST(Baselines, MirroredSubjectGivesTheSameErrors) {
  // A right "foot" of shapes and its mirror image (scene, bodies and kinematics), the left foot's
  // medial = anterior × superior: the fixed axis mirrors with the foot, so every error is the same.
  const Scene right = ShapeScene("yaw", {1.5, 2, 6}, kRightFrame, kRightAnatomy);
  const Scene left = ShapeScene("yaw", {-1.5, 2, 6}, kLeftFrame, kLeftAnatomy);
  std::mt19937 rng(3);
  std::vector<Eigen::Matrix4d> calc, talus;
  for (int k = 0; k < 12; ++k) {
    const Eigen::Isometry3d L = RandomRigid(rng, 100);
    Eigen::Isometry3d rel = Eigen::Isometry3d::Identity();
    rel.linear() = (Eigen::AngleAxisd((k - 6) * kDeg, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(0.4 * k * kDeg, Eigen::Vector3d(0.3, 1, 0.2).normalized()))
                       .toRotationMatrix();
    rel.translation() = Eigen::Vector3d(0.1 * k, -0.5, 0.2);
    calc.push_back(L.matrix());
    talus.push_back((L * rel).matrix());
  }
  std::string right_c, right_t;
  for (int k = 0; k < 12; ++k) {
    right_c += JmaRow(calc[k]);
    right_t += JmaRow(talus[k]);
  }
  const auto baselines = [](const Scene& scene, const std::string& c, const std::string& t) {
    const PoseSeries fixed = ParsePoseSeries(c, "c.txt").value(), moving = ParsePoseSeries(t, "t.txt").value();
    const std::vector<MeasuredFrame> measured = MeasuredMotions(scene, fixed, moving).value();
    std::vector<PoseVector> poses;
    for (const MeasuredFrame& m : measured) poses.push_back(m.pose);
    std::vector<InvivoFrame> frames = FramesFromPoses(poses, Dof::kYaw);
    PredictionSummary none, fixed_axis;
    Eigen::Vector3d axis;
    ComputeBaselines(scene, frames, none, fixed_axis, axis, kWorst);
    return frames;
  };
  const std::vector<InvivoFrame> r = baselines(right, right_c, right_t);
  const std::vector<InvivoFrame> l = baselines(left, MirroredJma(calc), MirroredJma(talus));
  ASSERT_EQ(r.size(), l.size());
  for (size_t k = 0; k < r.size(); ++k) {
    EXPECT_NEAR(r[k].step_value, l[k].step_value, 1e-12) << k;  // yaw keeps its sign under the mirror
    ASSERT_TRUE(r[k].fixed_axis_error.available && l[k].fixed_axis_error.available);
    EXPECT_NEAR(r[k].fixed_axis_error.rotation_deg, l[k].fixed_axis_error.rotation_deg, 1e-9) << k;
    EXPECT_NEAR(r[k].fixed_axis_error.translation_mm, l[k].fixed_axis_error.translation_mm, 1e-9) << k;
    EXPECT_NEAR(*r[k].fixed_axis_theta_rad, -*l[k].fixed_axis_theta_rad, 1e-12) << k;  // mirrored rotation
    EXPECT_NEAR(r[k].no_coupling_error.rotation_deg, l[k].no_coupling_error.rotation_deg, 1e-9) << k;
    EXPECT_NEAR(r[k].no_coupling_error.translation_mm, l[k].no_coupling_error.translation_mm, 1e-9) << k;
    EXPECT_GT(r[k].fixed_axis_error.rotation_deg, 0.1);  // a test that can fail: the errors are not 0
  }
}

// ------------------------------------------------------------------------------------------------
// The synthetic round trip (Validate: it runs the robust path on a screw phantom, ~10 s).

TEST(ValidateInvivo, ScrewPhantomRoundTripModelBelowOneDegreeNoCouplingSeveral) {
  ScrewPhantomOptions o;  // barrel, 42° / 16°, h = 0.5 mm, roll −10…10 by 2.5 in its scene
  Expected<ScrewPhantom> phantom = MakeScrewPhantom(o);
  ASSERT_TRUE(phantom.ok()) << phantom.error().ToString();
  const fs::path dir = TempDir("roundtrip");
  ASSERT_TRUE(WriteScrewPhantom(*phantom, dir, true).ok());
  Expected<Scene> scene = LoadScene(dir / "scene.toml");
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  // Kinematics from the true screw motion (analytic, not a run): the moving body rotates about the
  // phantom's axis; both bones are carried by a random lab motion per frame, as a fluoroscope sees them.
  std::mt19937 rng(5);
  std::string calc, talus;
  std::vector<double> rolls;
  for (double roll = -6.3; roll <= 6.8; roll += 0.65) rolls.push_back(roll);
  for (double roll : rolls) {
    const PoseVector truth = TruePoseForRoll(phantom->axis_direction_W, phantom->axis_point_W_mm,
                                             scene->origin_W_mm, roll * kDeg);
    const Eigen::Isometry3d Q = PoseToWorldMotion(truth, scene->origin_W_mm, scene->R_WN);
    const Eigen::Isometry3d L = RandomRigid(rng, 200);
    calc += JmaRow(L.matrix());
    talus += JmaRow((L * Q).matrix());
  }
  std::ofstream(dir / "calc.txt") << calc;
  std::ofstream(dir / "talus.txt") << talus;
  const PoseSeries fixed = ReadPoseSeries(dir / "calc.txt").value();
  const PoseSeries moving = ReadPoseSeries(dir / "talus.txt").value();
  const std::vector<MeasuredFrame> measured = MeasuredMotions(*scene, fixed, moving).value();
  for (size_t k = 0; k < rolls.size(); ++k) EXPECT_NEAR(measured[k].pose[3] / kDeg, rolls[k], 1e-9);
  InvivoOptions options;
  options.threads = 2;
  const InvivoResult result = RunInvivo(*scene, measured, options);
  EXPECT_NEAR(result.path_motion.from / kDeg, -7.5, 1e-9);
  EXPECT_NEAR(result.path_motion.to / kDeg, 7.5, 1e-9);
  ASSERT_EQ(result.steps.size(), 7u);
  std::printf("round trip: model %.3f deg RMS (max %.3f, %.3f mm), no coupling %.3f deg, fixed axis %.3f deg\n",
              result.model.rotation_rmse_deg, result.model.rotation_max_deg, result.model.translation_rmse_mm,
              result.no_coupling.rotation_rmse_deg, result.fixed_axis.rotation_rmse_deg);
  EXPECT_EQ(result.model.frames_without_prediction, 0);
  EXPECT_LT(result.model.rotation_rmse_deg, 1.0);
  EXPECT_LT(result.model.rotation_max_deg, 1.5);
  EXPECT_GT(result.no_coupling.rotation_rmse_deg, 3.0);
  // The phantom's axis is Manter's (42° / 16° in its anatomy), so the fixed axis is exact here.
  EXPECT_NEAR(result.fixed_axis.rotation_rmse_deg, 0, 1e-6);
  EXPECT_TRUE(result.verdict.beats_no_coupling);
  for (const InvivoFrame& f : result.frames) EXPECT_TRUE(f.measured_f.has_value()) << f.label;
  // The folder.
  const fs::path out = dir / "out";
  InvivoRunInfo info;
  info.scene_file = (dir / "scene.toml").string();
  Expected<std::vector<fs::path>> written = WriteInvivoFolder(out, *scene, result, info);
  ASSERT_TRUE(written.ok()) << written.error().ToString();
  for (const char* name : {"invivo.json", "invivo.csv", "invivo.md", "dofs.svg", "f.svg", "run/path.csv",
                           "run/transforms.csv", "run/run.json"})
    EXPECT_TRUE(fs::exists(out / name)) << name;
  fs::remove_all(dir);
}

// ------------------------------------------------------------------------------------------------
// Real data: Norm_01 mirrored left to right (meshes and kinematics).

std::optional<fs::path> DataDir() {
  const char* env = std::getenv("JOINTSYNTH_DATA");
  if (!env || !fs::exists(fs::path(env) / "jma-subtalar-walk/Norm_01")) return std::nullopt;
  return fs::path(env);
}

std::vector<Eigen::Matrix4d> ReadJmaMatrices(const fs::path& file) {
  const PoseSeries series = ReadPoseSeries(file).value();
  std::vector<Eigen::Matrix4d> out;
  for (const Eigen::Isometry3d& X : series.X_LF) out.push_back(X.matrix());
  return out;
}

TEST(RealInvivo, MirroredNorm01GivesTheSameBaselineErrors) {
  const std::optional<fs::path> data = DataDir();
  if (!data) GTEST_SKIP() << "JOINTSYNTH_DATA with jma-subtalar-walk/Norm_01 not set";
  const fs::path n01 = *data / "jma-subtalar-walk/Norm_01";
  const fs::path dir = TempDir("mirror");
  // Mirrored meshes: x → −x, and each triangle's winding reversed so that it still faces outwards.
  for (const char* name : {"Norm_01_Calcaneus_Right.stl", "Norm_01_Talus.stl"}) {
    TriangleMesh mesh = ReadMesh(n01 / name).value();
    for (Eigen::Vector3d& v : mesh.vertices) v.x() = -v.x();
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    ASSERT_TRUE(WriteStl((dir / name).string(), mesh).ok());
  }
  std::ofstream(dir / "calc.txt") << MirroredJma(ReadJmaMatrices(n01 / "Norm_01_Walk_Calcaneus.txt"));
  std::ofstream(dir / "talus.txt") << MirroredJma(ReadJmaMatrices(n01 / "Norm_01_Walk_Talus.txt"));
  const auto scene_text = [](const fs::path& folder, const char* frame, const char* anatomy) {
    return "version = 1\n[[body]]\nname = \"calcaneus\"\nfixed = true\nvoxel_mm = 0.5\nmesh = { file = \"" +
           (folder / "Norm_01_Calcaneus_Right.stl").string() +
           "\" }\n[[body]]\nname = \"talus\"\nvoxel_mm = 0.5\nmesh = { file = \"" +
           (folder / "Norm_01_Talus.stl").string() + "\" }\norigin = \"centre_of_mass\"\n" + frame + "\n" +
           anatomy + "\n[motion]\nstep = \"yaw\"\nfrom = -11.0\nto = 11.0\nby = 1.0\n[contact_volume]\nv0_mm3 = 39.0\n";
  };
  const auto run = [&](const std::string& toml, const fs::path& calc, const fs::path& talus) {
    Expected<SceneSpec> spec = ParseSceneString(toml, dir / "scene.toml");
    EXPECT_TRUE(spec.ok()) << spec.error().ToString();
    Scene scene = BuildScene(std::move(spec).value()).value();
    const std::vector<MeasuredFrame> measured =
        MeasuredMotions(scene, ReadPoseSeries(calc).value(), ReadPoseSeries(talus).value()).value();
    std::vector<PoseVector> poses;
    for (const MeasuredFrame& m : measured) poses.push_back(m.pose);
    std::vector<InvivoFrame> frames = FramesFromPoses(poses, Dof::kYaw);
    PredictionSummary none, fixed_axis;
    Eigen::Vector3d axis;
    ComputeBaselines(scene, frames, none, fixed_axis, axis, kWorst);
    return std::make_pair(none, fixed_axis);
  };
  const auto [right_none, right_fixed] = run(scene_text(n01, kRightFrame, kRightAnatomy),
                                             n01 / "Norm_01_Walk_Calcaneus.txt", n01 / "Norm_01_Walk_Talus.txt");
  const auto [left_none, left_fixed] = run(scene_text(dir, kLeftFrame, kLeftAnatomy), dir / "calc.txt", dir / "talus.txt");
  std::printf("Norm_01 right: no coupling %.3f deg / %.3f mm, fixed axis %.3f deg; mirrored left: %.3f / %.3f, %.3f\n",
              right_none.rotation_rmse_deg, right_none.translation_rmse_mm, right_fixed.rotation_rmse_deg,
              left_none.rotation_rmse_deg, left_none.translation_rmse_mm, left_fixed.rotation_rmse_deg);
  ASSERT_TRUE(right_fixed.available && left_fixed.available);
  EXPECT_NEAR(right_fixed.rotation_rmse_deg, left_fixed.rotation_rmse_deg, 1e-6);
  EXPECT_NEAR(right_fixed.rotation_max_deg, left_fixed.rotation_max_deg, 1e-6);
  EXPECT_NEAR(right_none.rotation_rmse_deg, left_none.rotation_rmse_deg, 1e-6);
  // Translations go through the voxel centre of mass, which a mirrored lattice moves by round-off
  // of the voxelisation only.
  EXPECT_NEAR(right_fixed.translation_rmse_mm, left_fixed.translation_rmse_mm, 0.02);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace jointsynth

namespace jointsynth {
namespace {

// The worst case is the moving body's grid diagonal, and the subject check refuses kinematics that
// keep the moving body far from its scanned pose (by distance or by angle), with both means named.
TEST(SubjectMatch, MeansFromTheScanAgainstTheThresholds) {
  const Scene scene = ShapeScene("yaw", {1, 2, 6}, kRightFrame, kRightAnatomy);
  const VoxelGrid& g = scene.moving.grid();
  EXPECT_NEAR(WorstCaseFor(scene).translation_mm, (g.dims().cast<double>() * g.voxel_mm()).norm(), 1e-12);
  EXPECT_EQ(WorstCaseFor(scene).rotation_deg, 180.0);
  const auto frames = [&](const Eigen::Vector3d& t, double angle_deg) {
    std::vector<MeasuredFrame> out(4);
    for (MeasuredFrame& f : out) {
      // About the moving body's origin: the origin moves by t exactly.
      f.motion_W.linear() = Eigen::AngleAxisd(angle_deg * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
      f.motion_W.translation() = scene.origin_W_mm - f.motion_W.linear() * scene.origin_W_mm + t;
    }
    return out;
  };
  const MeasuredOffset near = MeanOffsetFromScan(scene, frames({3, 4, 0}, 10));
  EXPECT_NEAR(near.mean_distance_mm, 5, 1e-9);
  EXPECT_NEAR(near.mean_angle_deg, 10, 1e-9);
  EXPECT_FALSE(CheckSubjectMatch(scene, frames({3, 4, 0}, 10), "t.csv").has_value());
  EXPECT_FALSE(CheckSubjectMatch(scene, frames({0, 19.9, 0}, 29.9), "t.csv").has_value());
  const std::optional<Error> far = CheckSubjectMatch(scene, frames({0, 0, 21}, 0), "t.csv");
  ASSERT_TRUE(far.has_value());
  EXPECT_EQ(far->file, "t.csv");
  EXPECT_NE(far->message.find("on average 21.0 mm and 0.0 deg from its scanned pose"), std::string::npos) << far->message;
  EXPECT_NE(far->message.find("--allow-far"), std::string::npos);
  EXPECT_TRUE(CheckSubjectMatch(scene, frames({0, 0, 0}, 31), "t.csv").has_value());
}

}  // namespace
}  // namespace jointsynth
