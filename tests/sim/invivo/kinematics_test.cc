// Tests of sim/invivo/kinematics.h: the JMA and CSV readers against hand-written files (every bad-file
// case), the SO(3) projection against a polar decomposition built in the test, and the relative pose
// against motions chosen first and turned into lab kinematics here.
#include "sim/invivo/kinematics.h"

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sim/scene/scene_file.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

class KinematicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("jointsynth_kinematics_" + std::to_string(::getpid()) + "_" +
                                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // The one-line error of reading `text` from a file `name`.
  std::string ErrorOf(const std::string& name, const std::string& text) {
    const fs::path p = Write(name, text);
    Expected<PoseSeries> s = ReadPoseSeries(p);
    EXPECT_FALSE(s.ok()) << name;
    return s.ok() ? "" : s.error().ToString();
  }
  fs::path dir_;
};

// Row-major 16 numbers of a 4×4, comma-separated.
std::string Row(const Eigen::Matrix4d& m) {
  std::string s;
  char buf[64];
  for (int k = 0; k < 16; ++k) {
    std::snprintf(buf, sizeof buf, "%.17g", m(k / 4, k % 4));
    if (k) s += ',';
    s += buf;
  }
  return s;
}

Eigen::Isometry3d RandomRigid(std::mt19937& rng, double max_translation) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
                   .toRotationMatrix();
  X.translation() = max_translation * Eigen::Vector3d(u(rng), u(rng), u(rng));
  return X;
}

const std::string kIdentityJma = "1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1";
const std::string kCsvHeader = "frame,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33";

TEST_F(KinematicsTest, ReadsJmaLines) {
  // Two hand-written frames: a 90° turn about z with a translation, and the identity; a CRLF end and
  // a trailing blank line.
  const fs::path p = Write("walk.txt", "0,-1,0,15.5,1,0,0,-2,0,0,1,3.25,0,0,0,1\r\n" + kIdentityJma + "\n\n");
  Expected<PoseSeries> s = ReadPoseSeries(p);
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  EXPECT_EQ(s->format, KinematicsFormat::kJma);
  ASSERT_EQ(s->X_LF.size(), 2u);
  EXPECT_EQ(s->lines, (std::vector<int>{1, 2}));
  EXPECT_EQ(s->frame_labels, (std::vector<std::string>{"1", "2"}));
  const Eigen::Vector3d p_L = s->X_LF[0] * Eigen::Vector3d(1, 0, 0);  // x → y, then translated
  EXPECT_NEAR((p_L - Eigen::Vector3d(15.5, -1, 3.25)).norm(), 0, 1e-15);
  EXPECT_TRUE(s->X_LF[1].isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(s->max_orthonormality_error, 0);
}

TEST_F(KinematicsTest, ReadsCsvWithFrameLabels) {
  const fs::path p = Write("walk.csv", kCsvHeader + "\n10," + kIdentityJma + "\n11,1,0,0,5,0,1,0,6,0,0,1,7,0,0,0,1\n");
  Expected<PoseSeries> s = ReadPoseSeries(p);
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  EXPECT_EQ(s->format, KinematicsFormat::kCsv);
  EXPECT_EQ(s->frame_labels, (std::vector<std::string>{"10", "11"}));
  EXPECT_EQ(s->lines, (std::vector<int>{2, 3}));
  EXPECT_EQ(s->X_LF[1].translation(), Eigen::Vector3d(5, 6, 7));
}

TEST_F(KinematicsTest, ProjectsSlightlySkewedRotationsOntoTheirPolarFactor) {
  // m = R·S with S symmetric positive definite: the nearest rotation is R (polar decomposition).
  std::mt19937 rng(7);
  const Eigen::Matrix3d R = RandomRigid(rng, 0).linear();
  Eigen::Matrix3d S;
  S << 1.004, 0.001, -0.002, 0.001, 0.997, 0.0015, -0.002, 0.0015, 1.002;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = R * S;
  m.topRightCorner<3, 1>() = Eigen::Vector3d(1, 2, 3);
  Expected<PoseSeries> s = ParsePoseSeries(Row(m) + "\n", "skewed.txt");
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  EXPECT_NEAR((s->X_LF[0].linear() - R).cwiseAbs().maxCoeff(), 0, 1e-12);
  const Eigen::Matrix3d M = R * S;
  EXPECT_NEAR(s->max_orthonormality_error, (M.transpose() * M - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
              1e-15);
  EXPECT_GT(s->max_orthonormality_error, 5e-3);  // off by as much as JMA's worst, still accepted
}

TEST_F(KinematicsTest, EveryBadFileIsAOneLineErrorNamingFileLineAndField) {
  const std::string f = (dir_ / "k.txt").string();
  EXPECT_EQ(ErrorOf("k.txt", kIdentityJma + "\n1,0,0,0,0,1,0,0,0,0,1,0,0,0,0\n"),
            f + ":2: columns: expected 16 comma-separated values (a row-major 4x4), got 15");
  EXPECT_EQ(ErrorOf("k.txt", "1,0,0,0,0,1,0,x,0,0,1,0,0,0,0,1\n"), f + ":1: m13: expected a finite number, got 'x'");
  EXPECT_EQ(ErrorOf("k.txt", "1,0,0,nan,0,1,0,0,0,0,1,0,0,0,0,1\n"),
            f + ":1: m03: expected a finite number, got 'nan'");
  EXPECT_EQ(ErrorOf("k.txt", "1,0,0,0,0,1,0,0,0,0,1,inf,0,0,0,1\n"),
            f + ":1: m23: expected a finite number, got 'inf'");
  EXPECT_EQ(ErrorOf("k.txt", "1,0,0,0,0,1,0,0,0,0,1,0,0,0,,1\n"), f + ":1: m32: expected a finite number, got ''");
  EXPECT_EQ(ErrorOf("k.txt", "1,0,0,0,0,1,0,0,0,0,1,0,0,0,1,1\n"),
            f + ":1: m30: the last row must be 0,0,0,1 (a rigid transform)");
  // 1.02 on the diagonal: |RᵀR − I| = 0.0404 > 1e-2.
  EXPECT_EQ(ErrorOf("k.txt", kIdentityJma + "\n1.02,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1\n"),
            f + ":2: m00: the rotation is not orthonormal: |R^T R - I| = 0.0404 exceeds 0.01");
  EXPECT_EQ(ErrorOf("k.txt", "-1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1\n"),
            f + ":1: m00: the rotation is a reflection (det R <= 0)");
  EXPECT_EQ(ErrorOf("k.txt", ""), f + ":1: empty file; expected one 4x4 pose per line");
  EXPECT_EQ(ErrorOf("k.txt", "\n \n"), f + ":2: empty file; expected one 4x4 pose per line");
  const std::string c = (dir_ / "k.csv").string();
  EXPECT_EQ(ErrorOf("k.csv", kCsvHeader + "\n"), c + ":1: no frames after the header");
  EXPECT_EQ(ErrorOf("k.csv", "frame,m00,m01\n1,2,3\n"),
            c + ":1: columns: unexpected header; expected " + kCsvHeader);
  EXPECT_EQ(ErrorOf("k.csv", kCsvHeader + "\n1," + kIdentityJma + ",9\n"),
            c + ":2: columns: expected 17 comma-separated values (frame and a row-major 4x4), got 18");
  EXPECT_EQ(ErrorOf("k.csv", kCsvHeader + "\n," + kIdentityJma + "\n"),
            c + ":2: frame: expected a whole frame number >= 0, got ''");
  // The frame column: whole numbers, increasing (so each once).
  EXPECT_EQ(ErrorOf("k.csv", kCsvHeader + "\n2," + kIdentityJma + "\n1," + kIdentityJma + "\n"),
            c + ":3: frame: frame 1 after frame 2; expected increasing frame numbers, each once");
  EXPECT_EQ(ErrorOf("k.csv", kCsvHeader + "\n1," + kIdentityJma + "\n1," + kIdentityJma + "\n"),
            c + ":3: frame: frame 1 after frame 1; expected increasing frame numbers, each once");
  EXPECT_EQ(ErrorOf("k.csv", kCsvHeader + "\n1.5," + kIdentityJma + "\n"),
            c + ":2: frame: expected a whole frame number >= 0, got '1.5'");
  EXPECT_EQ(ErrorOf("k.csv", kCsvHeader + "\n-3," + kIdentityJma + "\n"),
            c + ":2: frame: expected a whole frame number >= 0, got '-3'");
  // A first line that is neither the header nor numbers is named as such, not as a bad number.
  EXPECT_EQ(ErrorOf("k.csv", "step,m00\n1," + kIdentityJma + "\n"),
            c + ":1: columns: expected the CSV header " + kCsvHeader + ", or a JMA line of 16 numbers; got 'step' first");
  // Magnitudes: a translation beyond 100 m in the lab.
  EXPECT_EQ(ErrorOf("k.txt", "1,0,0,1e300,0,1,0,0,0,0,1,0,0,0,0,1\n"),
            f + ":1: m03: a translation of 1e+300 mm is more than 100000 mm (100 m) from the lab's origin; expected "
                "millimetres");
}

TEST_F(KinematicsTest, AByteOrderMarkIsNotPartOfTheFirstField) {
  const fs::path file = Write("bom.csv", "\xEF\xBB\xBF" + kCsvHeader + "\n7," + kIdentityJma + "\n");
  Expected<PoseSeries> s = ReadPoseSeries(file);
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  EXPECT_EQ(s->frame_labels, (std::vector<std::string>{"7"}));
  Expected<PoseSeries> jma = ReadPoseSeries(Write("bom.txt", "\xEF\xBB\xBF" + kIdentityJma + "\n"));
  ASSERT_TRUE(jma.ok()) << jma.error().ToString();
}

TEST_F(KinematicsTest, RefusesMissingNonRegularAndOversizedFiles) {
  EXPECT_EQ(ReadPoseSeries(dir_ / "none.txt").error().ToString(), (dir_ / "none.txt").string() + ": no such file");
  EXPECT_EQ(ReadPoseSeries(dir_).error().ToString(),
            dir_.string() + ": not a regular file (a folder, device or pipe); expected a kinematics file");
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(ReadPoseSeries(fifo).error().message.find("not a regular file"), std::string::npos);
  const fs::path big = Write("big.txt", kIdentityJma + "\n");
  fs::resize_file(big, kMaxKinematicsFileBytes + 1);  // sparse: no 64 MiB written
  EXPECT_EQ(ReadPoseSeries(big).error().ToString(),
            big.string() + ": the file is 67108865 bytes; kinematics files are limited to 64 MiB");
}

// A scene of two boxes whose bodies are meshes placed by `transform`s (not loaded: MeasuredMotions
// reads only the spec's placements, the origin and the motion frame).
Scene SceneWithPlacements(const Eigen::Matrix4d& M_C, const Eigen::Matrix4d& M_T) {
  Scene scene;
  BodySpec fixed, moving;
  fixed.name = "calcaneus";
  fixed.fixed = true;
  fixed.source = MeshSource{"calcaneus.stl", M_C};
  moving.name = "talus";
  moving.source = MeshSource{"talus.stl", M_T};
  scene.spec.bodies = {fixed, moving};
  scene.origin_W_mm = Eigen::Vector3d(3, -40, 8);
  // A motion frame that is not the world's: vertical +z, horizontal +x (the JMA scenes').
  scene.R_WN << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return scene;
}

TEST(MeasuredMotions, RecoversChosenMotionsThroughLabKinematicsAndPlacements) {
  std::mt19937 rng(12);
  // Different rigid placements of the two files, with the same scale (metres → mm).
  Eigen::Matrix4d M_C = RandomRigid(rng, 50).matrix(), M_T = RandomRigid(rng, 50).matrix();
  M_C.topLeftCorner<3, 3>() *= 1000.0;
  M_T.topLeftCorner<3, 3>() *= 1000.0;
  const Scene scene = SceneWithPlacements(M_C, M_T);
  PoseSeries fixed, moving;
  fixed.file = "c.txt";
  moving.file = "t.txt";
  std::vector<Eigen::Isometry3d> chosen;
  for (int k = 0; k < 5; ++k) {
    // The world motion of the placed talus, then kinematics in file units (m) that imply it:
    // X_LT = X_LC · M_C⁻¹ · Q · M_T.
    Eigen::Isometry3d Q = Eigen::Isometry3d::Identity();
    Q.linear() = Eigen::AngleAxisd(0.1 * (k - 2), Eigen::Vector3d(0.3, 0.2, 0.9).normalized()).toRotationMatrix();
    Q.translation() = Eigen::Vector3d(0.5 * k, -0.3, 1.0);
    chosen.push_back(Q);
    const Eigen::Isometry3d X_LC = RandomRigid(rng, 2);
    const Eigen::Matrix4d X_LT = X_LC.matrix() * M_C.inverse() * Q.matrix() * M_T;
    fixed.X_LF.push_back(X_LC);
    Eigen::Isometry3d T;
    T.matrix() = X_LT;
    moving.X_LF.push_back(T);
    moving.frame_labels.push_back(std::to_string(k));
    moving.lines.push_back(k + 1);
  }
  Expected<std::vector<MeasuredFrame>> frames = MeasuredMotions(scene, fixed, moving);
  ASSERT_TRUE(frames.ok()) << frames.error().ToString();
  ASSERT_EQ(frames->size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(((*frames)[k].motion_W.matrix() - chosen[k].matrix()).cwiseAbs().maxCoeff(), 0, 1e-9) << k;
    // The pose reproduces the motion through PoseToWorldMotion.
    const Eigen::Isometry3d back = PoseToWorldMotion((*frames)[k].pose, scene.origin_W_mm, scene.R_WN);
    EXPECT_NEAR((back.matrix() - chosen[k].matrix()).cwiseAbs().maxCoeff(), 0, 1e-9) << k;
  }
  // The identity frame (both bones where the scan has them) is the zero pose.
  fixed.X_LF = {Eigen::Isometry3d::Identity()};
  Eigen::Isometry3d same;
  same.matrix() = M_C.inverse() * M_T;  // talus file in the calcaneus file's frame: the scanned pose
  moving.X_LF = {same};
  moving.lines = {1};
  moving.frame_labels = {"0"};
  frames = MeasuredMotions(scene, fixed, moving);
  ASSERT_TRUE(frames.ok());
  EXPECT_NEAR((*frames)[0].pose.norm(), 0, 1e-9);
}

TEST(MeasuredMotions, UnequalFrameCountsAndUnequalScalesAreErrors) {
  Eigen::Matrix4d M_T = Eigen::Matrix4d::Identity();
  M_T.topLeftCorner<3, 3>() *= 2.0;
  PoseSeries fixed, moving;
  fixed.file = "c.txt";
  moving.file = "t.txt";
  fixed.X_LF.assign(3, Eigen::Isometry3d::Identity());
  moving.X_LF.assign(2, Eigen::Isometry3d::Identity());
  moving.lines = {1, 2};
  moving.frame_labels = {"1", "2"};
  const Scene same = SceneWithPlacements(Eigen::Matrix4d::Identity(), Eigen::Matrix4d::Identity());
  EXPECT_EQ(MeasuredMotions(same, fixed, moving).error().ToString(),
            "t.txt:2: frames: 2 frames, but the fixed body's c.txt has 3; expected one pose per frame in each");
  fixed.X_LF.resize(2);
  EXPECT_TRUE(MeasuredMotions(same, fixed, moving).ok());
  const Scene scaled = SceneWithPlacements(Eigen::Matrix4d::Identity(), M_T);
  const Error e = MeasuredMotions(scaled, fixed, moving).error();
  EXPECT_EQ(e.file, "t.txt");
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("not rigid"), std::string::npos);
}

// The two files must list the same frames, and the moving bone must be within 1 m of the fixed one.
TEST(MeasuredMotions, OtherFramesAndBonesAMetreApartAreErrors) {
  PoseSeries fixed, moving;
  fixed.file = "c.csv";
  moving.file = "t.csv";
  fixed.X_LF.assign(2, Eigen::Isometry3d::Identity());
  moving.X_LF.assign(2, Eigen::Isometry3d::Identity());
  fixed.lines = moving.lines = {2, 3};
  fixed.frame_labels = {"1", "2"};
  moving.frame_labels = {"1", "3"};
  const Scene same = SceneWithPlacements(Eigen::Matrix4d::Identity(), Eigen::Matrix4d::Identity());
  EXPECT_EQ(MeasuredMotions(same, fixed, moving).error().ToString(),
            "t.csv:3: frame: frame 3 here, but frame 2 on line 3 of the fixed body's c.csv; expected the same frames in "
            "both files");
  moving.frame_labels = {"1", "2"};
  ASSERT_TRUE(MeasuredMotions(same, fixed, moving).ok());
  // 999 mm apart is a joint (if a loose one); 1001 mm is not.
  moving.X_LF[1].translation() = Eigen::Vector3d(0, 999, 0);
  EXPECT_TRUE(MeasuredMotions(same, fixed, moving).ok());
  fixed.X_LF[1].linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  moving.X_LF[1].translation() = Eigen::Vector3d(1001, 0, 0);  // in the fixed bone's frame: still 1001 mm
  const Error far = MeasuredMotions(same, fixed, moving).error();
  EXPECT_EQ(far.line, 3);
  EXPECT_EQ(far.field, "m03");
  EXPECT_NE(far.message.find("frame 2: the moving bone is 1001 mm from the fixed bone"), std::string::npos) << far.message;
}

TEST(MeasuredMotions, LabelAndShapeBodiesArePlacedByTheIdentity) {
  Expected<SceneSpec> spec = ParseSceneString(R"(version = 1
[[body]]
name = "a"
fixed = true
voxel_mm = 1.0
shape = { box = [4, 4, 4] }
[[body]]
name = "b"
voxel_mm = 1.0
shape = { box = [2, 2, 2] }
[motion]
step = "yaw"
from = 0.0
to = 1.0
by = 1.0
)", "inline.toml");
  ASSERT_TRUE(spec.ok()) << spec.error().ToString();
  EXPECT_EQ(BodyFileToWorld(spec->FixedBody()), Eigen::Matrix4d::Identity());
  EXPECT_EQ(BodyFileToWorld(spec->MovingBody()), Eigen::Matrix4d::Identity());
}

}  // namespace
}  // namespace jointsynth
