// End-to-end tests of `jointsynth invivo`: the real binary (JOINTSYNTH_EXE) on hand-written
// kinematics (usage, one-line errors for bad files, the output folder and its formats, --force), and
// in the Real suite on Norm_03 stepped in yaw: the baselines against an in-test computation to 0.01°,
// and the printed verdict against the numbers (it never asserts that the model wins).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

extern char** environ;

namespace jointsynth {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

const fs::path kSourceDir = JOINTSYNTH_SOURCE_DIR;

std::string Slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Outcome {
  int exit_code = -1;
  std::string out, err;
};

class InvivoCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("jointsynth_invivo_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  Outcome Run(const std::vector<std::string>& args) {
    std::vector<std::string> argv_text = {JOINTSYNTH_EXE};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, argv_text[0].c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    Outcome o;
    EXPECT_EQ(rc, 0);
    if (rc != 0) return o;
    int status = 0;
    waitpid(pid, &status, 0);
    o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    o.out = Slurp(out);
    o.err = Slurp(err);
    return o;
  }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

std::string Translation(double x, double y, double z) {
  std::ostringstream s;
  s.precision(17);
  s << "1,0,0," << x << ",0,1,0," << y << ",0,0,1," << z << ",0,0,0,1\n";
  return s.str();
}

// Two unit-voxel cubes stepped horizontally (the thesis's Table 2 scene): quick, and a translation step.
const fs::path kTwoCubes = kSourceDir / "scenes" / "two_cubes.toml";

TEST_F(InvivoCli, HelpAndUsage) {
  const Outcome help = Run({"invivo", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--fixed-kinematics"), std::string::npos);
  EXPECT_NE(help.out.find("frame,m00"), std::string::npos);
  EXPECT_EQ(Run({"invivo", kTwoCubes.string(), "--out", (dir_ / "o").string()}).exit_code, 2);  // no kinematics
  const Outcome listed = Run({"--help"});
  EXPECT_NE(listed.out.find("invivo"), std::string::npos);
}

TEST_F(InvivoCli, BadKinematicsAreOneLineErrorsExitOneAndWriteNothing) {
  const fs::path good = Write("c.txt", Translation(0, 0, 0) + Translation(0, 0, 0));
  const fs::path bad = Write("t.txt", Translation(0.1, 0, 0) + "1,0,0,0,0,1,0,0,0,0,1,0,0,0,0\n");
  const fs::path out = dir_ / "out";
  Outcome r = Run({"invivo", kTwoCubes.string(), "--fixed-kinematics", good.string(), "--moving-kinematics",
                   bad.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "jointsynth invivo: " + bad.string() +
                       ":2: columns: expected 16 comma-separated values (a row-major 4x4), got 15\n");
  EXPECT_FALSE(fs::exists(out));
  const fs::path short_file = Write("s.txt", Translation(0.1, 0, 0));
  r = Run({"invivo", kTwoCubes.string(), "--fixed-kinematics", good.string(), "--moving-kinematics",
           short_file.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "jointsynth invivo: " + short_file.string() + ":1: frames: 1 frames, but the fixed body's " +
                       good.string() + " has 2; expected one pose per frame in each\n");
  const fs::path skew = Write("k.txt", "1.02,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1\n" + Translation(0, 0, 0));
  r = Run({"invivo", kTwoCubes.string(), "--fixed-kinematics", skew.string(), "--moving-kinematics", good.string(),
           "--out", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(skew.string() + ":1: m00: the rotation is not orthonormal"), std::string::npos) << r.err;
  r = Run({"invivo", kTwoCubes.string(), "--fixed-kinematics", dir_.string(), "--moving-kinematics", good.string(),
           "--out", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(InvivoCli, TwoCubesWritesTheFolderAndRefusesTheFixedAxisForATranslationStep) {
  // The calcaneus moves in the lab too (a CSV with frame labels); the cube slides 0.1…0.9 mm.
  std::string calc = "frame,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33\n";
  std::string talus = calc;
  const double xs[] = {0.1, 0.35, 0.6, 0.9};
  for (int k = 0; k < 4; ++k) {
    calc += std::to_string(k + 7) + "," + Translation(5, 1, 2);
    talus += std::to_string(k + 7) + "," + Translation(5 + xs[k], 1, 2);
  }
  const fs::path c = Write("c.csv", calc), t = Write("t.csv", talus), out = dir_ / "out";
  const std::vector<std::string> args = {"invivo", kTwoCubes.string(), "--fixed-kinematics", c.string(),
                                         "--moving-kinematics", t.string(), "--out", out.string(), "--threads", "1"};
  const Outcome r = Run(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"invivo.json", "invivo.csv", "invivo.md", "dofs.svg", "f.svg", "run/path.csv",
                           "run/run.json", "run/transforms.csv"})
    EXPECT_TRUE(fs::exists(out / name)) << name;
  const nlohmann::json j = nlohmann::json::parse(Slurp(out / "invivo.json"));
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["stepped_dof"], "horizontal");
  EXPECT_DOUBLE_EQ(j["path"]["from"].get<double>(), 0.0);  // 0.1…0.9 rounded outwards by 0.25
  EXPECT_DOUBLE_EQ(j["path"]["to"].get<double>(), 1.0);
  EXPECT_EQ(j["path"]["steps"], 5);
  for (const char* key : {"model", "no_coupling"})
    for (const char* field : {"rotation_rmse_deg", "rotation_max_deg", "translation_rmse_mm"})
      EXPECT_TRUE(j[key][field].is_number()) << key << "." << field;
  EXPECT_FALSE(j["fixed_axis"]["available"].get<bool>());
  EXPECT_TRUE(j["fixed_axis"]["rotation_rmse_deg"].is_null());
  EXPECT_NE(j["fixed_axis"]["refusal"].get<std::string>().find("translation"), std::string::npos);
  // No coupling is the measured motion exactly (a pure slide at the scanned height): zero error.
  EXPECT_NEAR(j["no_coupling"]["rotation_rmse_deg"].get<double>(), 0, 1e-12);
  EXPECT_NEAR(j["no_coupling"]["translation_rmse_mm"].get<double>(), 0, 1e-12);
  EXPECT_FALSE(j["verdict"]["beats_both"].get<bool>());  // a refused baseline is never beaten
  EXPECT_NE(r.out.find("verdict: the model does not beat"), std::string::npos) << r.out;
  std::istringstream csv(Slurp(out / "invivo.csv"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0].rfind("frame,step,measured_x_mm,", 0), 0u);
  EXPECT_EQ(lines[1].rfind("7,", 0), 0u) << lines[1];  // the CSV's frame label
  EXPECT_NEAR(std::stod(lines[1].substr(2, lines[1].find(',', 2) - 2)), 0.1, 1e-12) << lines[1];
  // The joint coordinates appended: the default anatomy's medial is −x, so the talus cube slid +0.1 mm
  // in x is 0.1 mm lateral: measured_medial_lateral_mm = −0.1, and no rotation.
  const auto split = [](const std::string& line) {
    std::vector<std::string> fields;
    std::string field;
    std::istringstream in(line + ",");
    while (std::getline(in, field, ',')) fields.push_back(field);
    return fields;
  };
  const std::vector<std::string> header = split(lines[0]), first = split(lines[1]);
  ASSERT_EQ(header.size(), first.size());
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return it == header.end() ? std::string() : first[it - header.begin()];
  };
  EXPECT_NEAR(std::stod(column("measured_medial_lateral_mm")), -0.1, 1e-9);
  EXPECT_NEAR(std::stod(column("measured_inversion_eversion_deg")), 0, 1e-9);
  EXPECT_FALSE(column("model_superior_inferior_mm").empty());
  // The page, verdict first.
  const std::string page = Slurp(out / "index.html");
  EXPECT_NE(page.find("Verdict: the model"), std::string::npos);
  EXPECT_LT(page.find("id=\"verdict\""), page.find("Errors against the measured motion"));
  // The run folder's path.csv has the 5 steps.
  std::istringstream path(Slurp(out / "run" / "path.csv"));
  int rows = -1;
  for (std::string line; std::getline(path, line);) ++rows;
  EXPECT_EQ(rows, 5);
  // An earlier result needs --force.
  const Outcome again = Run(args);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("pass --force"), std::string::npos);
  std::vector<std::string> forced = args;
  forced.push_back("--force");
  EXPECT_EQ(Run(forced).exit_code, 0);
  // --json prints invivo.json itself.
  forced.push_back("--json");
  const Outcome json = Run(forced);
  EXPECT_EQ(json.exit_code, 0) << json.err;
  EXPECT_EQ(json.out, Slurp(out / "invivo.json"));
}

// ------------------------------------------------------------------------------------------------
// Real: Norm_03, yaw stepped by 1°.

std::vector<Eigen::Matrix4d> ReadJmaIndependently(const fs::path& file) {
  std::vector<Eigen::Matrix4d> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line.find_first_not_of(" \r\t") == std::string::npos) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    Eigen::Matrix4d m;
    for (int k = 0; k < 16; ++k) s >> m(k / 4, k % 4);
    out.push_back(m);
  }
  return out;
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();  // det +1 for these near-rotations
}

double AngleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() / kDeg; }

using RealInvivoCli = InvivoCli;

TEST_F(RealInvivoCli, Norm03BaselinesMatchAnInTestComputationAndTheVerdictIsTrue) {
  const char* env = std::getenv("JOINTSYNTH_DATA");
  if (!env || !fs::exists(fs::path(env) / "jma-subtalar-walk/Norm_03")) GTEST_SKIP() << "JOINTSYNTH_DATA not set";
  const fs::path n03 = fs::path(env) / "jma-subtalar-walk/Norm_03";
  const fs::path scene = kSourceDir / "tests/tools/invivo_scenes/jma_norm03_yaw.toml";
  const fs::path out = dir_ / "out";
  const Outcome r = Run({"invivo", scene.string(), "--fixed-kinematics", (n03 / "Norm_03_Walk_Calcaneus.txt").string(),
                         "--moving-kinematics", (n03 / "Norm_03_Walk_Talus.txt").string(), "--out", out.string(),
                         "--data", env, "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::printf("%s", r.out.c_str());
  const nlohmann::json j = nlohmann::json::parse(Slurp(out / "invivo.json"));
  const nlohmann::json run = nlohmann::json::parse(Slurp(out / "run" / "run.json"));
  const Eigen::Vector3d c(run["origin_mm"][0].get<double>(), run["origin_mm"][1].get<double>(),
                          run["origin_mm"][2].get<double>());

  // The scene's frame and anatomy (jma_norm03_yaw.toml): vertical +z, horizontal +x, depth = x × z.
  Eigen::Matrix3d R_WN;
  R_WN.col(0) = Eigen::Vector3d::UnitX();
  R_WN.col(1) = Eigen::Vector3d::UnitZ();
  R_WN.col(2) = Eigen::Vector3d::UnitX().cross(Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d S(0, 0, 1), A = Eigen::Vector3d(-0.2284, -0.9736, 0).normalized(),
      M = Eigen::Vector3d(0.9736, -0.2284, 0).normalized();
  const Eigen::Vector3d d =
      (std::sin(42 * kDeg) * S + std::cos(42 * kDeg) * (std::cos(16 * kDeg) * A + std::sin(16 * kDeg) * M)).normalized();
  const auto yaw_of = [](const Eigen::Matrix3d& R_N) { return std::asin(R_N(1, 0)); };

  const std::vector<Eigen::Matrix4d> calc = ReadJmaIndependently(n03 / "Norm_03_Walk_Calcaneus.txt");
  const std::vector<Eigen::Matrix4d> talus = ReadJmaIndependently(n03 / "Norm_03_Walk_Talus.txt");
  ASSERT_EQ(calc.size(), talus.size());
  ASSERT_EQ(j["frames"].get<size_t>(), calc.size());
  double none2 = 0, fixed2 = 0, trans2 = 0, none_max = 0;
  for (size_t k = 0; k < calc.size(); ++k) {
    const Eigen::Matrix3d R_C = NearestRotation(calc[k].topLeftCorner<3, 3>());
    const Eigen::Matrix3d R_T = NearestRotation(talus[k].topLeftCorner<3, 3>());
    const Eigen::Matrix3d R_rel = R_C.transpose() * R_T;  // the CT frame is the world
    const Eigen::Vector3d t_rel = R_C.transpose() * (talus[k].topRightCorner<3, 1>() - calc[k].topRightCorner<3, 1>());
    const Eigen::Matrix3d R_N = R_WN.transpose() * R_rel * R_WN;
    const double yaw = yaw_of(R_N);
    // (a) the stepped yaw alone.
    const double e_none = AngleDeg(Eigen::Matrix3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())).transpose() * R_N);
    none2 += e_none * e_none;
    none_max = std::max(none_max, e_none);
    // (b) θ about d by Newton's method from the small-angle guess (the library scans and bisects).
    const auto yaw_theta = [&](double th) {
      return yaw_of(R_WN.transpose() * Eigen::AngleAxisd(th, d).toRotationMatrix() * R_WN);
    };
    double th = yaw / d.dot(R_WN.col(2));
    for (int it = 0; it < 50; ++it) {
      const double h = 1e-7, slope = (yaw_theta(th + h) - yaw_theta(th - h)) / (2 * h);
      th -= (yaw_theta(th) - yaw) / slope;
    }
    ASSERT_NEAR(yaw_theta(th), yaw, 1e-10) << k;
    const Eigen::Matrix3d R_b = R_WN.transpose() * Eigen::AngleAxisd(th, d).toRotationMatrix() * R_WN;
    const double e_fixed = AngleDeg(R_b.transpose() * R_N);
    fixed2 += e_fixed * e_fixed;
    // The measured origin's displacement (both baselines predict none).
    const Eigen::Vector3d moved = R_rel * c + t_rel - c;
    trans2 += moved.squaredNorm();
  }
  const double n = static_cast<double>(calc.size());
  const double none_rmse = std::sqrt(none2 / n), fixed_rmse = std::sqrt(fixed2 / n), trans_rmse = std::sqrt(trans2 / n);
  EXPECT_NEAR(j["no_coupling"]["rotation_rmse_deg"].get<double>(), none_rmse, 0.01);
  EXPECT_NEAR(j["no_coupling"]["rotation_max_deg"].get<double>(), none_max, 0.01);
  EXPECT_NEAR(j["fixed_axis"]["rotation_rmse_deg"].get<double>(), fixed_rmse, 0.01);
  EXPECT_NEAR(j["no_coupling"]["translation_rmse_mm"].get<double>(), trans_rmse, 1e-6);
  EXPECT_NEAR(j["fixed_axis"]["translation_rmse_mm"].get<double>(), trans_rmse, 1e-6);
  // The verdict printed is the one the numbers give (whichever it is).
  const double model = j["model"]["rotation_rmse_deg"].get<double>();
  const bool beats = model <= none_rmse - std::min(0.5, 0.25 * none_rmse) &&
                     model <= fixed_rmse - std::min(0.5, 0.25 * fixed_rmse);
  EXPECT_NE(r.out.find(beats ? "verdict: the model beats both" : "verdict: the model does not beat both"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(j["verdict"]["beats_both"].get<bool>(), beats);
}

}  // namespace
}  // namespace jointsynth
