// End-to-end tests of the `jointsynth` executable: the real binary (JOINTSYNTH_EXE) is started with
// posix_spawn, its stdout/stderr captured into files and its exit status checked (tools/command.h:
// 0 ok, 1 bad input, 2 bad usage, 3 infeasible pose). Covers `contact` against docs/method.md#overlap-volume (thesis
// Table 2) and the worked example of docs/method.md#volume-constraint, error reporting, and `simulate`/`exhaustive` run folders
// (sim/run/run_files.h): determinism across runs, thread counts and culling, --max-steps/--resume, a
// SIGKILLed run resumed, and the files' formats. The long exhaustive kill-and-resume is in the
// `Validate` suite.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/plate_phantom.h"

extern char** environ;

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

const fs::path kSourceDir = JOINTSYNTH_SOURCE_DIR;
const fs::path kScenes = kSourceDir / "scenes";

struct ProcessResult {
  int exit_code = -1;  // WEXITSTATUS, or −signal when killed
  std::string out, err;
};

std::string ReadFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteFile(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
}

// Starts `jointsynth args...` with stdin from /dev/null and stdout/stderr into the given files.
pid_t Spawn(const std::vector<std::string>& args, const fs::path& out_file, const fs::path& err_file) {
  std::vector<std::string> argv_text = {JOINTSYNTH_EXE};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv_text[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1000;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return -WTERMSIG(status);
  return -1000;
}

// Lines of `text` (a final line without '\n' counts).
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> Split(const std::string& line, char sep = ',') {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) fields.push_back(field);
  if (!line.empty() && line.back() == sep) fields.push_back("");
  return fields;
}

// path.csv without its `seconds` column (wall time is the one thing that may differ between runs).
std::vector<std::vector<std::string>> PathRowsWithoutSeconds(const fs::path& file) {
  const std::vector<std::string> lines = Lines(ReadFile(file));
  std::vector<std::vector<std::string>> rows;
  if (lines.empty()) return rows;
  const std::vector<std::string> header = Split(lines[0]);
  size_t seconds = header.size();
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == "seconds") seconds = i;
  EXPECT_LT(seconds, header.size()) << file << " has no seconds column";
  for (const std::string& line : lines) {
    std::vector<std::string> fields = Split(line);
    EXPECT_EQ(fields.size(), header.size()) << file << ": " << line;
    if (seconds < fields.size()) fields.erase(fields.begin() + static_cast<std::ptrdiff_t>(seconds));
    rows.push_back(std::move(fields));
  }
  return rows;
}

size_t DataRows(const fs::path& path_csv) {
  const size_t lines = Lines(ReadFile(path_csv)).size();
  return lines == 0 ? 0 : lines - 1;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("jointsynth_cli_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

 public:
  const fs::path& dir() const { return dir_; }

  ProcessResult Run(const std::vector<std::string>& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    ProcessResult r;
    const pid_t pid = Spawn(args, out, err);
    EXPECT_GT(pid, 0) << "cannot start " << JOINTSYNTH_EXE;
    if (pid <= 0) return r;
    r.exit_code = Wait(pid);
    r.out = ReadFile(out);
    r.err = ReadFile(err);
    return r;
  }

  // `jointsynth <command> <scene> --out <dir_/name> <extra...>`, expecting exit 0.
  fs::path RunSearch(const std::string& command, const fs::path& scene, const std::string& name,
                     std::vector<std::string> extra = {}) {
    const fs::path out = dir_ / name;
    std::vector<std::string> args = {command, scene.string(), "--out", out.string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    const ProcessResult r = Run(args);
    EXPECT_EQ(r.exit_code, 0) << command << " " << scene << " " << name << ": " << r.err;
    return out;
  }

 protected:
  fs::path dir_;
};

nlohmann::json ParseOneJsonObject(const std::string& text) {
  // parse() rejects anything after the first value, so this is "exactly one JSON value".
  nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_TRUE(j.is_object());
  return j;
}

// ---------------------------------------------------------------------------------------------------
// contact

using CliContact = CliTest;

TEST_F(CliContact, TableTwoVolumeAtFixedY) {
  // docs/method.md#overlap-volume, thesis Table 2: the upper 2³ cube 1.75 voxels above the lower one overlaps by
  // V = 1.124433 mm³ under the parabolic kernel.
  const std::string scene = (kScenes / "two_cubes.toml").string();
  const ProcessResult text = Run({"contact", scene, "--pose", "0,1.75,0,0,0,0", "--fixed-y"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  double text_volume = NAN, text_area = NAN;
  for (const std::string& line : Lines(text.out)) {
    std::istringstream in(line);
    std::string key;
    double value = NAN;
    in >> key >> value;
    if (key == "volume_mm3") text_volume = value;
    if (key == "area_mm2") text_area = value;
  }
  EXPECT_NEAR(text_volume, 1.124433, 1e-6) << text.out;
  EXPECT_FALSE(std::isnan(text_area)) << text.out;

  const ProcessResult json = Run({"contact", scene, "--pose", "0,1.75,0,0,0,0", "--fixed-y", "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = ParseOneJsonObject(json.out);
  ASSERT_TRUE(j["volume_mm3"].is_number()) << json.out;
  ASSERT_TRUE(j["area_mm2"].is_number()) << json.out;
  EXPECT_NEAR(j["volume_mm3"].get<double>(), 1.124433, 1e-6);
  EXPECT_EQ(j["area_mm2"].get<double>(), text_area);  // the same measure in both outputs
  EXPECT_EQ(j["fixed_y"], true);
}

TEST_F(CliContact, WorkedExampleSolvesV0) {
  // The worked example of docs/method.md#volume-constraint: from y = 3 with step −0.25, V0 = 2.165911 gives y_c = 1.5, y_n = 2.0,
  // D = 0.5, A = 1, f = A/D = 2. Tolerances from the scene's accuracy_mm = 1e-4: y_c and y_n are each
  // found to within accuracy (1e-4); D = y_n − y_c to within 2e-4; f = A/D with A exact (a count of
  // whole faces) moves by |df| = A·|dD|/D² ≤ 2e-4/0.25 = 8e-4.
  const double accuracy = 1e-4;
  const ProcessResult r =
      Run({"contact", (kScenes / "two_cubes.toml").string(), "--pose", "0,3,0,0,0,0", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = ParseOneJsonObject(r.out);
  ASSERT_EQ(j["feasible"], true) << r.out;
  EXPECT_NEAR(j["y_contact_mm"].get<double>(), 1.5, accuracy);
  EXPECT_NEAR(j["y_mm"].get<double>(), 1.5, accuracy);
  EXPECT_NEAR(j["y_noncontact_mm"].get<double>(), 2.0, accuracy);
  EXPECT_NEAR(j["D_mm"].get<double>(), 0.5, 2 * accuracy);
  EXPECT_NEAR(j["area_mm2"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j["f"].get<double>(), 2.0, 2 * accuracy / (0.5 * 0.5));
  // The solved volume is V0 (regula falsi stops within accuracy in y; V changes by at most
  // |dV/dy|·1e-4 ≈ 1e-4·(2³ cross-section bound 4 mm²)).
  EXPECT_NEAR(j["volume_mm3"].get<double>(), 2.165911, 4 * accuracy);
}

TEST_F(CliContact, UnreachableV0IsInfeasibleExitThree) {
  // Two 2³ cubes overlap by at most 8 mm³, so V0 = 100 mm³ cannot be reached.
  std::string scene = ReadFile(kScenes / "two_cubes.toml");
  const size_t at = scene.find("v0_mm3 = 2.165911");
  ASSERT_NE(at, std::string::npos);
  scene.replace(at, std::string("v0_mm3 = 2.165911").size(), "v0_mm3 = 100.0");
  const fs::path file = dir_ / "unreachable.toml";
  WriteFile(file, scene);

  const ProcessResult r = Run({"contact", file.string(), "--pose", "0,3,0,0,0,0", "--json"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const nlohmann::json j = ParseOneJsonObject(r.out);
  EXPECT_EQ(j["feasible"], false);
  for (const char* key : {"y_mm", "y_contact_mm", "y_noncontact_mm", "D_mm", "f", "volume_mm3", "area_mm2"})
    EXPECT_TRUE(j[key].is_null()) << key << " in " << r.out;
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("NaN"), std::string::npos) << r.out;
  const std::vector<std::string> err = Lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_NE(err[0].find("infeasible"), std::string::npos) << r.err;

  // The text form prints empty fields, never nan, with the same exit code.
  const ProcessResult text = Run({"contact", file.string(), "--pose", "0,3,0,0,0,0"});
  EXPECT_EQ(text.exit_code, 3);
  EXPECT_EQ(text.out.find("nan"), std::string::npos) << text.out;
  EXPECT_EQ(Lines(text.err).size(), 1u) << text.err;
}

TEST_F(CliContact, UnknownKeyNamesFileLineAndKeyExitOne) {
  // An unknown key on line N of [motion] (a section the reader knows).
  const std::vector<std::string> lines = Lines(ReadFile(kScenes / "two_cubes.toml"));
  std::string scene;
  int line_number = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    scene += lines[i] + "\n";
    if (lines[i] == "[motion]") {
      scene += "speed_of_light = 3.0\n";
      line_number = static_cast<int>(i) + 2;
    }
  }
  ASSERT_GT(line_number, 0);
  const fs::path file = dir_ / "bad.toml";
  WriteFile(file, scene);
  for (const char* command : {"contact", "simulate"}) {
    std::vector<std::string> args = {command, file.string()};
    if (std::string(command) == "simulate") args.insert(args.end(), {"--out", (dir_ / "run").string()});
    const ProcessResult r = Run(args);
    EXPECT_EQ(r.exit_code, 1) << command;
    const std::vector<std::string> err = Lines(r.err);
    ASSERT_EQ(err.size(), 1u) << command << ": " << r.err;
    EXPECT_NE(err[0].find(file.string() + ":" + std::to_string(line_number) + ":"), std::string::npos) << err[0];
    EXPECT_NE(err[0].find("speed_of_light"), std::string::npos) << err[0];
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir_ / "run"));

  const ProcessResult missing = Run({"contact", (dir_ / "no_such_scene.toml").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(Lines(missing.err).size(), 1u) << missing.err;
}

TEST_F(CliContact, BadUsageExitsTwo) {
  const std::string scene = (kScenes / "two_cubes.toml").string();
  EXPECT_EQ(Run({"contact"}).exit_code, 2);                                        // no SCENE
  EXPECT_EQ(Run({"contact", scene, "--pose", "1,2"}).exit_code, 2);                // 2 of 6 numbers
  EXPECT_EQ(Run({"contact", scene, "--pose", "0,3,0,0,0,x"}).exit_code, 2);        // not a number
  EXPECT_EQ(Run({"contact", scene, "--pose", "0,3,0,0,0,0,0"}).exit_code, 2);      // 7 numbers
  EXPECT_EQ(Run({"contact", scene, "--no-such-flag"}).exit_code, 2);
  EXPECT_EQ(Run({"simulate", scene}).exit_code, 2);                                // no --out
  EXPECT_EQ(Run({"simulate", scene, "--out", (dir_ / "r").string(), "--threads", "0"}).exit_code, 1);  // CheckThreads
  EXPECT_FALSE(fs::exists(dir_ / "r"));
}

// ---------------------------------------------------------------------------------------------------
// simulate: determinism and run folder

using CliSimulate = CliTest;

// Two runs, 1 vs 2 threads, and culled vs --no-cull all give the same path.csv apart from `seconds`.
void ExpectDeterministic(CliTest& t, const fs::path& scene, size_t expected_steps) {
  const fs::path a = t.RunSearch("simulate", scene, "a", {"--threads", "2"});
  const fs::path b = t.RunSearch("simulate", scene, "b", {"--threads", "2"});
  const fs::path one = t.RunSearch("simulate", scene, "one", {"--threads", "1"});
  const fs::path no_cull = t.RunSearch("simulate", scene, "no_cull", {"--threads", "2", "--no-cull"});
  const auto rows = PathRowsWithoutSeconds(a / "path.csv");
  ASSERT_EQ(rows.size(), expected_steps + 1) << scene;
  EXPECT_EQ(PathRowsWithoutSeconds(b / "path.csv"), rows) << "two runs differ: " << scene;
  EXPECT_EQ(PathRowsWithoutSeconds(one / "path.csv"), rows) << "--threads 1 vs 2 differ: " << scene;
  EXPECT_EQ(PathRowsWithoutSeconds(no_cull / "path.csv"), rows) << "--no-cull differs: " << scene;
  // The transforms are thread- and cull-independent too.
  EXPECT_EQ(ReadFile(no_cull / "transforms.csv"), ReadFile(a / "transforms.csv"));
}

TEST_F(CliSimulate, TwoCubesDeterministic) {
  // from 0 to 1 by 0.25: 5 steps.
  ExpectDeterministic(*this, kScenes / "two_cubes.toml", 5);
}

TEST_F(CliSimulate, CubeOverSphereDeterministic) {
  // from 0 to 12 by 0.8: 16 steps.
  ExpectDeterministic(*this, kScenes / "cube_over_sphere.toml", 16);
}

TEST_F(CliSimulate, RunFolderFiles) {
  const fs::path run = RunSearch("simulate", kScenes / "cube_over_sphere.toml", "run", {"--threads", "2"});

  // path.csv: the documented header, one row per step (16), every row of the header's width.
  const std::vector<std::string> path = Lines(ReadFile(run / "path.csv"));
  ASSERT_EQ(path.size(), 17u);
  const std::string header =
      "step,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,volume_mm3,D_mm,area_mm2,f,iterations,evaluations,"
      "stop_reason,seconds";
  EXPECT_EQ(path[0].rfind(header, 0), 0u) << path[0];
  const size_t width = Split(path[0]).size();
  for (size_t i = 1; i < path.size(); ++i) {
    const std::vector<std::string> f = Split(path[i]);
    ASSERT_EQ(f.size(), width) << path[i];
    // The step column is the stepped DOF (horizontal, mm) and, for a horizontal step, equals x.
    EXPECT_NEAR(std::stod(f[0]), 0.8 * static_cast<double>(i - 1), 1e-9);
    // x keeps full precision (from + k·by, bitwise as before); the step prints as the scene writes it.
    EXPECT_NEAR(std::stod(f[1]), std::stod(f[0]), 1e-12);
    EXPECT_LE(f[0].size(), 4u) << f[0];  // 0, 0.8, ..., 12: one decimal at most
    const std::string& stop = f[13];
    EXPECT_TRUE(stop == "converged" || stop == "max_iterations" || stop == "line_search_stalled" ||
                stop == "infeasible")
        << stop;
    // V0 = 20 mm³; y is solved to accuracy_mm = 0.005, and V changes by at most the cube's 7×7 mm²
    // cross-section per mm of y: |V − V0| ≤ 0.005·49 ≈ 0.25 mm³.
    if (stop != "infeasible") {
      EXPECT_NEAR(std::stod(f[7]), 20.0, 0.25) << path[i];
    }
  }

  // transforms.csv: step + a row-major 4×4 rigid motion per feasible step.
  const std::vector<std::string> transforms = Lines(ReadFile(run / "transforms.csv"));
  ASSERT_GE(transforms.size(), 2u);
  EXPECT_EQ(Split(transforms[0]).size(), 17u) << transforms[0];
  EXPECT_EQ(Split(transforms[0])[0], "step");
  for (size_t i = 1; i < transforms.size(); ++i) {
    const std::vector<std::string> f = Split(transforms[i]);
    ASSERT_EQ(f.size(), 17u) << transforms[i];
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = std::stod(f[1 + 4 * r + c]);
    const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9) << transforms[i];
    EXPECT_NEAR(R.determinant(), 1.0, 1e-9);
    EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1)) << transforms[i];
  }

  // run.json: the axis, with direction a unit 3-vector.
  const nlohmann::json j = nlohmann::json::parse(ReadFile(run / "run.json"));
  ASSERT_TRUE(j.contains("axis")) << j.dump();
  const nlohmann::json& axis = j["axis"];
  ASSERT_TRUE(axis["direction"].is_array() && axis["direction"].size() == 3) << axis.dump();
  ASSERT_TRUE(axis["point_mm"].is_array() && axis["point_mm"].size() == 3) << axis.dump();
  EXPECT_TRUE(axis["inclination_deg"].is_number()) << axis.dump();
  EXPECT_TRUE(axis["deviation_deg"].is_number()) << axis.dump();
  const Eigen::Vector3d d(axis["direction"][0].get<double>(), axis["direction"][1].get<double>(),
                          axis["direction"][2].get<double>());
  EXPECT_NEAR(d.norm(), 1.0, 1e-9);
  // run.json: the warnings (docs/outputs.md, "Warnings"): every total is the sum of its per-step entries.
  ASSERT_TRUE(j.contains("warnings")) << j.dump();
  const nlohmann::json& warnings = j["warnings"];
  for (const char* key : {"d_floor", "trust_region", "non_finite"}) {
    ASSERT_TRUE(warnings[key].is_number_integer()) << warnings.dump();
    long sum = 0;
    for (const nlohmann::json& step : warnings["per_step"]) sum += step[key].get<long>();
    EXPECT_EQ(warnings[key].get<long>(), sum) << key;
  }

  // Nothing else, in particular no temporary (".name.tmp-pid-n") files.
  for (const fs::directory_entry& e : fs::directory_iterator(run)) {
    const std::string name = e.path().filename().string();
    EXPECT_NE(name[0], '.') << "left behind: " << name;
    EXPECT_EQ(name.find("tmp"), std::string::npos) << "left behind: " << name;
  }
  for (const char* name : {"path.csv", "transforms.csv", "run.json", "scene.toml", "state.txt"})
    EXPECT_TRUE(fs::exists(run / name)) << name;
}

// simulate --json: one JSON object on stdout whose counts are path.csv's (rows, rows with an f, the
// sum of `evaluations`) and whose axis is run.json's; nothing else on stdout.
TEST_F(CliSimulate, JsonSummaryMatchesTheRunFolder) {
  const fs::path out = dir() / "json";
  const ProcessResult r = Run({"simulate", (kScenes / "two_cubes.toml").string(), "--out", out.string(), "--no-report",
                               "--json", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(Lines(r.out).size(), 1u) << r.out;
  const nlohmann::json j = ParseOneJsonObject(r.out);
  const std::vector<std::string> path = Lines(ReadFile(out / "path.csv"));
  int feasible = 0, evaluations = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const std::vector<std::string> f = Split(path[i]);
    feasible += !f[10].empty();
    evaluations += std::stoi(f[12]);
  }
  EXPECT_EQ(j["command"], "simulate");
  EXPECT_EQ(j["run_dir"], out.string());
  EXPECT_EQ(j["complete"], true);
  EXPECT_EQ(j["steps"], 5);  // from 0 to 1 by 0.25
  EXPECT_EQ(j["steps"].get<size_t>(), path.size() - 1);
  EXPECT_EQ(j["feasible_steps"], feasible);
  EXPECT_EQ(j["evaluations"], evaluations);
  EXPECT_EQ(j["path_csv"], (out / "path.csv").string());
  EXPECT_TRUE(j["index_html"].is_null());  // --no-report
  const nlohmann::json run = nlohmann::json::parse(ReadFile(out / "run.json"));
  EXPECT_EQ(j["axis"]["valid"], run["axis"].contains("direction"));
  if (run["axis"].contains("direction")) {
    EXPECT_EQ(j["axis"]["direction"], run["axis"]["direction"]);
    EXPECT_EQ(j["axis"]["dispersion_deg"], run["axis"]["dispersion_deg"]);
  }
}

// ---------------------------------------------------------------------------------------------------
// resume

using CliResume = CliTest;

TEST_F(CliResume, MaxStepsThenResumeMatchesUninterrupted) {
  const fs::path scene = kScenes / "cube_over_sphere.toml";
  const fs::path whole = RunSearch("simulate", scene, "whole", {"--threads", "2"});
  const fs::path part = RunSearch("simulate", scene, "part", {"--threads", "2", "--max-steps", "5"});
  EXPECT_EQ(DataRows(part / "path.csv"), 5u);
  EXPECT_EQ(nlohmann::json::parse(ReadFile(part / "run.json"))["complete"], false);
  const ProcessResult r = Run({"simulate", scene.string(), "--out", part.string(), "--resume", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(PathRowsWithoutSeconds(part / "path.csv"), PathRowsWithoutSeconds(whole / "path.csv"));
  EXPECT_EQ(ReadFile(part / "transforms.csv"), ReadFile(whole / "transforms.csv"));
  EXPECT_EQ(nlohmann::json::parse(ReadFile(part / "run.json"))["complete"], true);
}

TEST_F(CliResume, ExistingRunNeedsResumeOrForceAndTheSameScene) {
  const fs::path two_cubes = kScenes / "two_cubes.toml";
  const fs::path run = RunSearch("simulate", two_cubes, "run", {"--threads", "2"});
  const std::string before = ReadFile(run / "path.csv");

  const ProcessResult again = Run({"simulate", two_cubes.string(), "--out", run.string()});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_EQ(Lines(again.err).size(), 1u) << again.err;
  EXPECT_NE(again.err.find("path.csv"), std::string::npos) << again.err;
  EXPECT_EQ(ReadFile(run / "path.csv"), before);

  const ProcessResult other =
      Run({"simulate", (kScenes / "cube_over_sphere.toml").string(), "--out", run.string(), "--resume"});
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_EQ(Lines(other.err).size(), 1u) << other.err;
  EXPECT_NE(other.err.find("scene.toml"), std::string::npos) << other.err;
  EXPECT_EQ(ReadFile(run / "path.csv"), before);

  // --resume of a finished run with the same scene: nothing left, same rows.
  const ProcessResult same = Run({"simulate", two_cubes.string(), "--out", run.string(), "--resume"});
  EXPECT_EQ(same.exit_code, 0) << same.err;
  EXPECT_EQ(DataRows(run / "path.csv"), 5u);
  WriteFile(dir_ / "before.csv", before);
  EXPECT_EQ(PathRowsWithoutSeconds(run / "path.csv"), PathRowsWithoutSeconds(dir_ / "before.csv"));

  const ProcessResult resume_nothing =
      Run({"simulate", two_cubes.string(), "--out", (dir_ / "empty").string(), "--resume"});
  EXPECT_EQ(resume_nothing.exit_code, 1);

  // --force replaces it.
  const ProcessResult force = Run({"simulate", two_cubes.string(), "--out", run.string(), "--force", "--quiet"});
  EXPECT_EQ(force.exit_code, 0) << force.err;
  EXPECT_EQ(DataRows(run / "path.csv"), 5u);
}

// Starts `command scene --out dir/killed`, SIGKILLs it once path.csv has ≥ 2 rows, resumes it, and
// compares with an uninterrupted run.
// Interrupts `command` with `signal` after its second step is written, resumes it, and compares with
// an uninterrupted run. SIGKILL ends the process at once; SIGINT and SIGTERM let it finish the step in
// progress, then it says how to resume and exits 128 + signal (130, 143).
void KillAndResume(CliTest& t, const std::string& command, const fs::path& scene, size_t total_steps,
                   const std::string& threads, int signal = SIGKILL) {
  const fs::path& dir = t.dir();
  const auto run = [&t](const std::vector<std::string>& args) { return t.Run(args); };
  const fs::path killed = dir / "killed";
  const pid_t pid = Spawn({command, scene.string(), "--out", killed.string(), "--quiet", "--threads", threads},
                          dir / "killed_stdout.txt", dir / "killed_stderr.txt");
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  size_t rows = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(killed / "path.csv")) rows = DataRows(killed / "path.csv");
    if (rows >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ::kill(pid, signal);
  const int status = Wait(pid);
  ASSERT_EQ(status, signal == SIGKILL ? -SIGKILL : 128 + signal)
      << "the run ended before it could be interrupted (" << rows << " rows): " << ReadFile(dir / "killed_stderr.txt");
  if (signal != SIGKILL) {
    const std::string resume = "jointsynth " + command + " " + scene.string() + " --out " + killed.string() + " --resume";
    EXPECT_EQ(ReadFile(dir / "killed_stderr.txt"),
              "jointsynth " + command + ": interrupted by " + (signal == SIGINT ? "SIGINT" : "SIGTERM") +
                  ": the finished steps are written; continue with: " + resume + "\n");
    // The folder says it is incomplete, and every row written is a finished step.
    EXPECT_EQ(nlohmann::json::parse(ReadFile(killed / "run.json"))["complete"], false);
  }
  const size_t rows_at_kill = DataRows(killed / "path.csv");
  ASSERT_GE(rows_at_kill, 2u);
  ASSERT_LT(rows_at_kill, total_steps) << "interrupted too late to test resuming";

  const ProcessResult resumed =
      run({command, scene.string(), "--out", killed.string(), "--resume", "--quiet", "--threads", threads});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const ProcessResult whole =
      run({command, scene.string(), "--out", (dir / "whole").string(), "--quiet", "--threads", threads});
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const auto rows_whole = PathRowsWithoutSeconds(dir / "whole" / "path.csv");
  EXPECT_EQ(rows_whole.size(), total_steps + 1);
  EXPECT_EQ(PathRowsWithoutSeconds(killed / "path.csv"), rows_whole);
  EXPECT_EQ(ReadFile(killed / "transforms.csv"), ReadFile(dir / "whole" / "transforms.csv"));
}

TEST_F(CliResume, KilledRunResumesIdentically) {
  // One thread so that the 16 steps take long enough to interrupt after the second.
  KillAndResume(*this, "simulate", kScenes / "ellipsoid_in_track.toml", 16, "1");
}

TEST_F(CliResume, CtrlCFinishesTheStepSaysHowToResumeAndExits130) {
  KillAndResume(*this, "simulate", kScenes / "ellipsoid_in_track.toml", 16, "1", SIGINT);
}

TEST_F(CliResume, SigtermFinishesTheStepAndExits143) {
  KillAndResume(*this, "simulate", kScenes / "ellipsoid_in_track.toml", 16, "1", SIGTERM);
}

using ValidateCliResume = CliTest;

TEST_F(ValidateCliResume, KilledExhaustiveRunResumesIdentically) {
  // Cube over sphere, exhaustive (Table 6: 1250 evaluations a step, 16 steps): ~20 s.
  KillAndResume(*this, "exhaustive", kScenes / "cube_over_sphere.toml", 16, "2");
}

// ---------------------------------------------------------------------------------------------------
// compare: both methods on one scene, side by side

// ---------------------------------------------------------------------------------------------------
// rom: a 3 × 3 map of the thesis's cube over a sphere, its files, --max-nodes then
// --resume equal to an uninterrupted map, and bad grids.

using CliRom = CliTest;

std::vector<std::vector<std::string>> RomRows(const fs::path& file) { return PathRowsWithoutSeconds(file); }

TEST_F(CliRom, MapFilesResumeAndBadGrids) {
  const fs::path scene = kScenes / "cube_over_sphere.toml";
  const std::vector<std::string> grid = {"--grid", "horizontal=0:4:2", "--grid", "depth=-1:1:1"};
  std::vector<std::string> args = grid;
  args.insert(args.end(), {"--threads", "2"});
  const fs::path whole = RunSearch("rom", scene, "whole", args);
  for (const char* f : {"rom.csv", "rom.json", "state.txt", "scene.toml", "f.png", "f.svg", "feasible.png",
                        "feasible.svg", "dofs.png", "dofs.svg", "boundary/boundary.pvd", "index.html"})
    EXPECT_TRUE(fs::exists(whole / f)) << f;
  const std::vector<std::vector<std::string>> rows = RomRows(whole / "rom.csv");
  ASSERT_EQ(rows.size(), 10u);  // header + 9 nodes
  // --json: one object whose counts are rom.csv's and whose region is rom.json's.
  const ProcessResult json_run = Run({"rom", scene.string(), "--out", (dir() / "json").string(), "--threads", "2",
                                      "--json", "--no-boundary", grid[0], grid[1], grid[2], grid[3]});
  ASSERT_EQ(json_run.exit_code, 0) << json_run.err;
  ASSERT_EQ(Lines(json_run.out).size(), 1u) << json_run.out;
  const nlohmann::json summary = ParseOneJsonObject(json_run.out);
  const nlohmann::json map = nlohmann::json::parse(ReadFile(dir() / "json" / "rom.json"));
  int feasible_rows = 0;
  for (size_t r = 1; r < rows.size(); ++r) feasible_rows += rows[r][14] == "1";
  EXPECT_EQ(summary["nodes"], 9);
  EXPECT_EQ(summary["nodes_planned"], 9);
  EXPECT_EQ(summary["complete"], true);
  EXPECT_EQ(summary["feasible_nodes"], feasible_rows);
  EXPECT_EQ(summary["region"]["best_f"], map["region"]["best"]["f"]);
  EXPECT_EQ(summary["region"]["inside_nodes"], map["region"]["inside_nodes"]);
  EXPECT_EQ(summary["region"]["extent"], map["region"]["extent"]);
  EXPECT_EQ(summary["index_html"], (dir() / "json" / "index.html").string());
  // The grid columns are named apart from the pose columns of the same DOFs: no name twice.
  EXPECT_EQ(rows[0][2], "grid_horizontal_mm");
  EXPECT_EQ(rows[0][3], "grid_depth_mm");
  EXPECT_EQ(std::set<std::string>(rows[0].begin(), rows[0].end()).size(), rows[0].size());
  // The grid values print as written: 0, 2, 4 and -1, 0, 1 (never 7.95e-16 for 0).
  for (size_t r = 1; r < rows.size(); ++r) {
    EXPECT_TRUE(rows[r][2] == "0" || rows[r][2] == "2" || rows[r][2] == "4") << rows[r][2];
    EXPECT_TRUE(rows[r][3] == "-1" || rows[r][3] == "0" || rows[r][3] == "1") << rows[r][3];
  }
  const nlohmann::json j = nlohmann::json::parse(ReadFile(whole / "rom.json"));
  EXPECT_EQ(j["complete"], true);
  EXPECT_EQ(j["grid"]["nodes"], 9);
  EXPECT_EQ(j["region"]["threshold"], 0.5);
  // The scanned pose (horizontal 0, depth 0.1) is nearest node (0, 1): the first of the sweep.
  EXPECT_EQ(j["grid"]["first_node"], nlohmann::json::array({0, 1}));
  int inside = 0;
  for (size_t r = 1; r < rows.size(); ++r) inside += rows[r][15] == "1";
  EXPECT_EQ(j["region"]["inside_nodes"], inside);

  args = grid;
  args.insert(args.end(), {"--threads", "1", "--max-nodes", "4"});
  const fs::path part = RunSearch("rom", scene, "part", args);
  EXPECT_EQ(DataRows(part / "rom.csv"), 4u);
  EXPECT_EQ(nlohmann::json::parse(ReadFile(part / "rom.json"))["complete"], false);
  std::vector<std::string> again = {"rom", scene.string(), "--out", part.string(), "--quiet"};
  again.insert(again.end(), grid.begin(), grid.end());
  EXPECT_EQ(Run(again).exit_code, 1) << "an earlier map needs --resume or --force";
  again.push_back("--resume");
  const ProcessResult resumed = Run(again);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(RomRows(part / "rom.csv"), rows);

  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--grid", "yaw=0:1:0", "--grid", "roll=0:1:1"},
        std::vector<std::string>{"--grid", "vertical=0:1:1", "--grid", "roll=0:1:1"},
        std::vector<std::string>{"--grid", "roll=0:1:1", "--grid", "roll=0:2:1"},
        std::vector<std::string>{"--grid", "roll=0:1:1"}}) {
    std::vector<std::string> a = {"rom", scene.string(), "--out", (dir() / "bad").string()};
    a.insert(a.end(), bad.begin(), bad.end());
    const ProcessResult r = Run(a);
    EXPECT_EQ(r.exit_code, 1) << bad[1];
    EXPECT_EQ(Lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("grid"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir() / "bad" / "rom.csv"));
  }
}

// `jointsynth bench`: the table on the user's own scene, both configurations and both methods (its
// own numbers are wall times and not checked; the counts and the verdict on the paths are).
using CliBench = CliTest;

TEST_F(CliBench, TimesBothConfigurationsWithEitherMethodAndRefusesAnUnknownOne) {
  const std::string scene = (kScenes / "ellipsoid_in_track.toml").string();
  for (const char* method : {"robust", "thesis"}) {
    const ProcessResult r = Run({"bench", scene, "--steps", "2", "--threads", "2", "--method", method});
    ASSERT_EQ(r.exit_code, 0) << method << ": " << r.err;
    EXPECT_NE(r.out.find("| default (2 thr) | --threads 1 --no-cull (1 thr) |"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("| steps | 2 | 2 |"), std::string::npos) << method << "\n" << r.out;
    EXPECT_NE(r.out.find("paths bitwise identical to the first column: yes"), std::string::npos) << r.out;
  }
  const ProcessResult bad = Run({"bench", scene, "--method", "exhaustive"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(Lines(bad.err).size(), 1u) << bad.err;
  EXPECT_EQ(bad.err.rfind("jointsynth bench: ", 0), 0u) << bad.err;
}

using CliCompare = CliTest;

TEST_F(CliCompare, BothMethodsSideBySideWithOverlaidPlots) {
  const fs::path out = dir() / "compare";
  const ProcessResult r = Run({"compare", (kScenes / "cube_over_sphere.toml").string(), "--out", out.string(),
                               "--threads", "2", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* file : {"compare.md", "compare.csv", "dofs.svg", "measures.svg", "dofs.png", "measures.png",
                           "thesis/path.csv", "robust/path.csv", "thesis/run.json", "robust/run.json"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  // The scene says method = "thesis"; compare runs it both ways: the thesis run is exactly what
  // `simulate` gives, and the robust run is a different path (its own measures and the tracker).
  const fs::path simulate = RunSearch("simulate", kScenes / "cube_over_sphere.toml", "simulate", {"--threads", "2"});
  EXPECT_EQ(PathRowsWithoutSeconds(out / "thesis" / "path.csv"), PathRowsWithoutSeconds(simulate / "path.csv"));
  EXPECT_NE(PathRowsWithoutSeconds(out / "robust" / "path.csv"), PathRowsWithoutSeconds(simulate / "path.csv"));
  EXPECT_NE(ReadFile(out / "robust" / "scene.toml").find("method = \"robust\""), std::string::npos);
  // compare.csv: one header and one row per step (16), both methods' columns.
  const std::vector<std::string> csv = Lines(ReadFile(out / "compare.csv"));
  ASSERT_EQ(csv.size(), 17u);
  EXPECT_EQ(csv[0].rfind("step,thesis_x_mm,thesis_y_mm,thesis_z_mm,thesis_roll_deg", 0), 0u) << csv[0];
  EXPECT_NE(csv[0].find("robust_decision"), std::string::npos);
  const std::string md = ReadFile(out / "compare.md");
  EXPECT_NE(md.find("| inclination (deg) |"), std::string::npos);
  EXPECT_NE(md.find("Angle between the two axes"), std::string::npos);
  // An existing comparison needs --force; a bad scene names the file.
  EXPECT_EQ(Run({"compare", (kScenes / "cube_over_sphere.toml").string(), "--out", out.string()}).exit_code, 1);
  const ProcessResult bad = Run({"compare", (dir() / "missing.toml").string(), "--out", (dir() / "x").string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("missing.toml"), std::string::npos) << bad.err;
}

// ---------------------------------------------------------------------------------------------------
// The default method (robust) through every command that looks at a run: simulate with its report,
// render (run and scene modes), export in every format, plot and compare. The bundled §5.1 scenes name
// method = "thesis", so each of these would otherwise only ever see the thesis method's surfaces.

// docs/outputs.md's "## Run folders" section: every file it names (`name.ext`, `folder/`) against the
// entries of `run`, both ways, and every documented header (`name.csv`: `a,b,c`) against the file's
// first line. So the documentation and the run folders cannot drift apart.
void ExpectReadmeRunFoldersMatch(const fs::path& run) {
  const std::string readme = ReadFile(kSourceDir / "docs" / "outputs.md");
  const size_t begin = readme.find("## Run folders");
  ASSERT_NE(begin, std::string::npos) << "docs/outputs.md has no \"## Run folders\" section";
  const size_t end = readme.find("\n## ", begin);
  const std::string section = readme.substr(begin, end - begin);
  std::set<std::string> documented;
  std::map<std::string, std::string> headers;
  const std::regex name(R"(^[a-z_]+\.(csv|json|toml|txt|gif|mp4|png|html)$|^[a-z_]+/$)");
  for (const std::string& line : Lines(section)) {
    std::vector<std::string> ticks;
    for (size_t at = line.find('`'); at != std::string::npos; at = line.find('`', at)) {
      const size_t close = line.find('`', at + 1);
      if (close == std::string::npos) break;
      ticks.push_back(line.substr(at + 1, close - at - 1));
      at = close + 1;
    }
    for (size_t i = 0; i < ticks.size(); ++i) {
      if (std::regex_match(ticks[i], name)) documented.insert(ticks[i]);
      // "- `name`: `a,b,c`": a documented header line.
      if (i + 1 < ticks.size() && line.rfind("- `" + ticks[i] + "`: `" + ticks[i + 1] + "`", 0) == 0 &&
          ticks[i + 1].find(',') != std::string::npos)
        headers[ticks[i]] = ticks[i + 1];
    }
  }
  std::set<std::string> written;
  for (const fs::directory_entry& e : fs::directory_iterator(run))
    written.insert(e.path().filename().string() + (e.is_directory() ? "/" : ""));
  EXPECT_EQ(documented, written) << "docs/outputs.md's Run folders section vs the run folder " << run;
  EXPECT_TRUE(headers.count("path.csv") && headers.count("transforms.csv")) << headers.size();
  for (const auto& [file, header] : headers) EXPECT_EQ(Lines(ReadFile(run / file)).at(0), header) << file;
}

// VTK's own readers (python3-vtk9) on the export: the .vtp's points and `contact` array, and the
// .ply's RGB colours red exactly on the patch; no duplicated point and no zero-area cell. Skipped
// when python3-vtk9 is missing, except under CI=true, where it must be there (install_deps.sh).
void ExpectVtkReadsTheExport(const fs::path& vtp_dir, const fs::path& ply_dir) {
  const char* ci = std::getenv("CI");
  const bool in_ci = ci && std::string(ci) == "true";
  // Debian's python3, where python3-vtk9 installs (a python3 earlier on PATH may be another one).
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (std::system((python + " -c 'import vtkmodules.vtkIOPLY, numpy' >/dev/null 2>&1").c_str()) != 0) {
    if (in_ci) ADD_FAILURE() << "python3-vtk9 is missing (tools/install_deps.sh installs it)";
    else std::fprintf(stderr, "[  SKIPPED ] VTK reader checks: python3-vtk9 not installed\n");
    return;
  }
  const std::string command = python + " " + (kSourceDir / "tests" / "tools" / "vtk_read_export.py").string() + " " +
                              vtp_dir.string() + " " + ply_dir.string();
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
}

class CliDefaultMethod : public CliTest {
 protected:
  // cube_over_sphere.toml with its method line removed (so the default applies) and 3 steps.
  fs::path DefaultMethodScene() {
    std::string text = ReadFile(kScenes / "cube_over_sphere.toml");
    const std::string method = "method = \"thesis\"\n";
    const size_t at = text.find(method);
    EXPECT_NE(at, std::string::npos);
    text.erase(at, method.size());
    // from −0.7 by 0.8: the stepped values −0.7, 0.1, 0.9 are 0.10000000000000009 and
    // 0.9000000000000001 as from + k·by, which the files must not show.
    const std::string from = "from = 0.0", to = "to = 12.0";
    text.replace(text.find(from), from.size(), "from = -0.7");
    text.replace(text.find(to), to.size(), "to = 0.9");
    const fs::path scene = dir() / "default_method.toml";
    WriteFile(scene, text);
    return scene;
  }
  // No `.name.tmp-*` debris anywhere under `folder`.
  static void ExpectNoTemporaries(const fs::path& folder) {
    for (const fs::directory_entry& e : fs::recursive_directory_iterator(folder))
      EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
};

TEST_F(CliDefaultMethod, SimulateWithReportRenderExportPlotCompare) {
  const fs::path scene = DefaultMethodScene();
  const ProcessResult printed = Run({"scene", scene.string(), "--print"});
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  ASSERT_NE(printed.out.find("method = \"robust\""), std::string::npos) << printed.out;

  // simulate with its report (the default): the animation, poster, plots and page.
  const fs::path run = dir() / "run";
  const ProcessResult sim = Run({"simulate", scene.string(), "--out", run.string(), "--threads", "2", "--quiet"});
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  EXPECT_EQ(DataRows(run / "path.csv"), 3u);
  for (const char* file : {"animation.mp4", "animation.gif", "poster.png", "index.html", "plots/dofs.svg"})
    EXPECT_TRUE(fs::exists(run / file)) << file;

  // render: the run (GIF) and the scene at a pose (PNG).
  const ProcessResult gif = Run({"render", run.string(), "--format", "gif", "--out", (dir() / "run.gif").string(),
                                 "--size", "160x120"});
  EXPECT_EQ(gif.exit_code, 0) << gif.err;
  EXPECT_GT(fs::file_size(dir() / "run.gif"), 0u);
  const ProcessResult png = Run({"render", scene.string(), "--pose", "0,0,0,0,0,0", "--format", "png", "--out",
                                 (dir() / "pose.png").string(), "--size", "160x120"});
  EXPECT_EQ(png.exit_code, 0) << png.err;
  EXPECT_GT(fs::file_size(dir() / "pose.png"), 0u);
  // render --contact-map: PNG frames into the run folder's contact_frames/ by default, on two threads,
  // beside the report's animation (untouched).
  const auto animation_before = fs::last_write_time(run / "animation.gif");
  const ProcessResult map = Run({"render", run.string(), "--contact-map", "--format", "png", "--size", "160x120",
                                 "--threads", "2"});
  EXPECT_EQ(map.exit_code, 0) << map.err;
  EXPECT_EQ(map.out, (run / "contact_frames").string() + "\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(run / "contact_frames"), fs::directory_iterator()), 3);
  EXPECT_EQ(fs::last_write_time(run / "animation.gif"), animation_before);
  fs::remove_all(run / "contact_frames");  // not a file simulate writes (the folder's listing is checked below)

  // export in every format.
  for (const char* format : {"vtp", "stl", "ply"}) {
    const fs::path out = dir() / (std::string("export_") + format);
    const ProcessResult e = Run({"export", run.string(), "--format", format, "--out", out.string()});
    EXPECT_EQ(e.exit_code, 0) << format << ": " << e.err;
    EXPECT_TRUE(fs::exists(out) && !fs::is_empty(out)) << format;
  }
  // The stepped values as the scene writes them, in every file that prints them.
  const std::vector<std::string> steps = {"-0.7", "0.1", "0.9"};
  const auto first_column = [&](const fs::path& csv) {
    std::vector<std::string> column;
    const std::vector<std::string> lines = Lines(ReadFile(csv));
    for (size_t i = 1; i < lines.size(); ++i) column.push_back(Split(lines[i])[0]);
    return column;
  };
  EXPECT_EQ(first_column(run / "path.csv"), steps);
  EXPECT_EQ(first_column(run / "transforms.csv"), steps);
  std::vector<std::string> timesteps;
  for (const std::string& line : Lines(ReadFile(dir() / "export_vtp" / "path.pvd")))
    if (const size_t at = line.find("timestep=\""); at != std::string::npos && line.find("part=\"1\"") != std::string::npos)
      timesteps.push_back(line.substr(at + 10, line.find('"', at + 10) - at - 10));
  EXPECT_EQ(timesteps, steps);
  // PLY: the patch as RGB vertex colours plus a scalar (VTK's reader drops any other property).
  const std::string ply = ReadFile(dir() / "export_ply" / "fixed_0000.ply");
  EXPECT_NE(ply.find("property uchar red\nproperty uchar green\nproperty uchar blue\n"), std::string::npos);
  // An existing export needs --force; the error is one line with the command's prefix.
  const ProcessResult again = Run({"export", run.string(), "--format", "stl", "--out", (dir() / "export_stl").string()});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_EQ(Lines(again.err).size(), 1u) << again.err;
  EXPECT_EQ(again.err.rfind("jointsynth export: ", 0), 0u) << again.err;
  EXPECT_EQ(Run({"export", run.string(), "--format", "stl", "--out", (dir() / "export_stl").string(), "--force"}).exit_code, 0);
  // Third-party readers (VTK's PLY and VTP readers, python3-vtk9): skipped without them, except in CI.
  ExpectVtkReadsTheExport(dir() / "export_vtp", dir() / "export_ply");
  // docs/outputs.md's "Run folders" section matches the files this run wrote.
  ExpectReadmeRunFoldersMatch(run);

  // plot, and compare (both methods on the default-method scene).
  const ProcessResult plot = Run({"plot", run.string(), "--out", (dir() / "plots").string()});
  EXPECT_EQ(plot.exit_code, 0) << plot.err;
  EXPECT_TRUE(fs::exists(dir() / "plots" / "dofs.svg"));
  // Plotting again into the same folder, or into the run's plots/ (the default, where the report put
  // its own), needs --force; nothing is written to the run folder's top level.
  const ProcessResult replot = Run({"plot", run.string(), "--out", (dir() / "plots").string()});
  EXPECT_EQ(replot.exit_code, 1);
  EXPECT_EQ(replot.err, "jointsynth plot: " + (dir() / "plots" / "dofs.svg").string() +
                           ": exists; pass --force to replace it\n");
  EXPECT_EQ(Run({"plot", run.string()}).exit_code, 1);
  const ProcessResult forced = Run({"plot", run.string(), "--force"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(forced.out, (run / "plots" / "dofs.svg").string() + "\n" + (run / "plots" / "measures.svg").string() + "\n");
  EXPECT_FALSE(fs::exists(run / "dofs.svg"));
  const ProcessResult compare =
      Run({"compare", scene.string(), "--out", (dir() / "compare").string(), "--threads", "2", "--quiet"});
  EXPECT_EQ(compare.exit_code, 0) << compare.err;
  EXPECT_TRUE(fs::exists(dir() / "compare" / "compare.md"));

  ExpectNoTemporaries(dir());

  // compare.csv prints the steps as path.csv does.
  EXPECT_EQ(first_column(dir() / "compare" / "compare.csv"), steps);
}

// ---------------------------------------------------------------------------------------------------
// CLI manners: --version, one error prefix, --force, resample/reformat of a .seg.nrrd, the ops-script
// format in segment --help.

using CliManners = CliTest;

TEST_F(CliManners, VersionFlags) {
  for (const char* flag : {"--version", "-V"}) {
    const ProcessResult r = Run({flag});
    EXPECT_EQ(r.exit_code, 0) << flag << ": " << r.err;
    EXPECT_EQ(r.out.rfind("jointsynth ", 0), 0u) << r.out;
    EXPECT_EQ(Lines(r.out).size(), 1u) << r.out;
    EXPECT_TRUE(r.err.empty()) << r.err;
  }
  // `version --help` gives the command's usage, not the version; an argument is a usage error.
  const ProcessResult help = Run({"version", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("Usage: jointsynth version"), std::string::npos) << help.out;
  EXPECT_NE(help.out.rfind("jointsynth ", 0), 0u) << help.out;  // not the version line
  const ProcessResult extra = Run({"version", "--bogus"});
  EXPECT_EQ(extra.exit_code, 2);
  EXPECT_EQ(extra.err, "jointsynth version: unexpected argument '--bogus': version takes none (see jointsynth version --help)\n");
}

// The renderer's and the MP4 writer's back ends (OSMesa with LLVM, FFmpeg with its codecs) are
// loaded on first use (bridge/render/shared_library.h), not at start-up: the dynamic loader's list for
// the executable (LD_TRACE_LOADED_OBJECTS, what ldd prints) names none of them.
TEST_F(CliManners, RenderBackEndsAreNotLoadedAtStartUp) {
  const std::string command = std::string("LD_TRACE_LOADED_OBJECTS=1 ") + JOINTSYNTH_EXE + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string listed;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) listed.append(buffer, n);
  pclose(pipe);
  ASSERT_NE(listed.find("libc.so.6"), std::string::npos) << listed;  // the listing worked
  for (const char* library : {"libOSMesa", "libLLVM", "libavcodec", "libavformat", "libswscale", "libx264"})
    EXPECT_EQ(listed.find(library), std::string::npos) << library << " is loaded at start-up:\n" << listed;
}

TEST_F(CliManners, ErrorsAreOneLineWithTheCommandsPrefix) {
  const ProcessResult bad_input = Run({"scene", (dir() / "missing.toml").string()});
  EXPECT_EQ(bad_input.exit_code, 1);
  EXPECT_EQ(Lines(bad_input.err).size(), 1u) << bad_input.err;
  EXPECT_EQ(bad_input.err.rfind("jointsynth scene: ", 0), 0u) << bad_input.err;
  // Every command's usage errors go through the same one-line path (ExitForParse); bench, invivo,
  // rom and joint-scene printed CLI11's own two lines until they did.
  for (const char* command : {"render", "bench", "invivo", "rom", "joint-scene"}) {
    const ProcessResult bad_usage = Run({command, "x.toml", "--no-such-option"});
    EXPECT_EQ(bad_usage.exit_code, 2) << command;
    EXPECT_EQ(Lines(bad_usage.err).size(), 1u) << bad_usage.err;
    EXPECT_EQ(bad_usage.err.rfind(std::string("jointsynth ") + command + ": ", 0), 0u) << bad_usage.err;
    EXPECT_TRUE(bad_usage.out.empty()) << bad_usage.out;
  }
  // A value given in an error is echoed as the user typed it, not as "%f" (or any reformatting) would print it.
  const ProcessResult small = Run({"voxelize", (dir() / "missing.stl").string(), (dir() / "x.nii.gz").string(),
                                   "--voxel-mm", "-1e-9"});
  EXPECT_EQ(small.exit_code, 1);
  EXPECT_NE(small.err.find("got -1e-9"), std::string::npos) << small.err;
}

TEST_F(CliManners, SegNrrdIsRefusedByResampleAndReformatAndSegmentNeedsForce) {
  const fs::path volume = dir() / "phantom.nii.gz", labels = dir() / "labels.nii";
  ASSERT_EQ(Run({"phantom", volume.string(), "--labels-out", labels.string()}).exit_code, 0);
  // Writing a .seg.nrrd would lose 3D Slicer's Segment* keys: refused, one line naming the file.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"resample", labels.string(), (dir() / "r.seg.nrrd").string(), "--labels"},
        std::vector<std::string>{"reformat", labels.string(), (dir() / "f.seg.nrrd").string(), "--axes", "x,-z,y",
                                 "--labels"}}) {
    const ProcessResult r = Run(args);
    EXPECT_EQ(r.exit_code, 1) << args[0] << ": " << r.out;
    EXPECT_EQ(Lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find(".seg.nrrd"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(args[2])) << args[2];
  }
  // segment: the ops-script format is in --help; an existing .label.txt needs --force.
  const ProcessResult help = Run({"segment", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("tool = \"grow\""), std::string::npos) << help.out;
  const fs::path script = dir() / "ops.toml", out = dir() / "seg.seg.nrrd", txt = dir() / "seg.label.txt";
  WriteFile(script, "version = 1\n");
  ASSERT_EQ(Run({"segment", volume.string(), "--script", script.string(), "--out", out.string()}).exit_code, 0);
  ASSERT_TRUE(fs::exists(txt));
  fs::remove(out);
  WriteFile(txt, "mine\n");
  const ProcessResult again = Run({"segment", volume.string(), "--script", script.string(), "--out", out.string()});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("seg.label.txt"), std::string::npos) << again.err;
  EXPECT_EQ(ReadFile(txt), "mine\n");
  EXPECT_EQ(Run({"segment", volume.string(), "--script", script.string(), "--out", out.string(), "--force"}).exit_code, 0);
}

// No `.name.tmp-*` debris anywhere under `folder`.
void ExpectNoTemporaryUnder(const fs::path& folder) {
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(folder))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

// --force, the same in every command that writes files: an output already there is refused with one
// line naming it ("PATH: exists; pass --force to replace it", exit 1, the file unchanged), and
// replaced with --force. The result-folder commands (simulate, exhaustive, rom, invivo, compare) have
// their own rule (an earlier run, map or result needs --resume or --force), tested with each of them;
// joint-scene names its --out field (JointSceneCli).
TEST_F(CliManners, EveryWritingCommandRefusesAnExistingOutputWithoutForce) {
  const fs::path volume = dir() / "ph.nii.gz", labels = dir() / "lab.nii.gz";
  ASSERT_EQ(Run({"phantom", volume.string(), "--labels-out", labels.string()}).exit_code, 0);
  const fs::path script = dir() / "ops.toml", mesh = dir() / "tet.stl";
  WriteFile(script, "version = 1\n");
  WriteFile(mesh, "solid t\n"
                  "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 4 0\nvertex 4 0 0\nendloop\nendfacet\n"
                  "facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 4 0 0\nvertex 0 0 4\nendloop\nendfacet\n"
                  "facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 4\nvertex 0 4 0\nendloop\nendfacet\n"
                  "facet normal 1 1 1\nouter loop\nvertex 4 0 0\nvertex 0 4 0\nvertex 0 0 4\nendloop\nendfacet\n"
                  "endsolid t\n");
  const fs::path run = RunSearch("simulate", kScenes / "two_cubes.toml", "run", {"--no-report"});
  const std::string scene = (kScenes / "two_cubes.toml").string();
  struct Case {
    std::vector<std::string> args;  // without --force
    fs::path existing;              // the output that is already there
  };
  const std::vector<Case> cases = {
      {{"phantom", (dir() / "p.nrrd").string()}, dir() / "p.nrrd"},
      {{"resample", volume.string(), (dir() / "r.nrrd").string(), "--voxel-mm", "2"}, dir() / "r.nrrd"},
      {{"reformat", labels.string(), (dir() / "f.nii.gz").string(), "--axes", "x,-z,y", "--labels"}, dir() / "f.nii.gz"},
      {{"voxelize", mesh.string(), (dir() / "v.nii.gz").string(), "--voxel-mm", "1"}, dir() / "v.nii.gz"},
      {{"segment", volume.string(), "--script", script.string(), "--out", (dir() / "s.nrrd").string()}, dir() / "s.nrrd"},
      {{"slice", volume.string(), "--plane", "axial", "--index", "3", "--out", (dir() / "s.png").string()},
       dir() / "s.png"},
      {{"render", scene, "--pose", "0,2,0,0,0,0", "--format", "png", "--size", "64x48", "--out",
        (dir() / "pose.png").string()},
       dir() / "pose.png"},
      // The default output in the run folder (where the report puts its animation) too.
      {{"render", run.string(), "--format", "gif", "--size", "64x48"}, run / "animation.gif"},
      {{"plot", run.string(), "--out", (dir() / "plots").string()}, dir() / "plots" / "dofs.svg"},
      {{"export", run.string(), "--format", "stl", "--out", (dir() / "stl").string()}, dir() / "stl"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args[0] + " " + c.existing.string());
    fs::create_directories(c.existing.parent_path());
    if (c.args[0] == "export") {  // a folder that is not empty
      fs::create_directories(c.existing);
      WriteFile(c.existing / "mine.txt", "mine\n");
    } else {
      WriteFile(c.existing, "mine\n");
    }
    const ProcessResult refused = Run(c.args);
    EXPECT_EQ(refused.exit_code, 1) << refused.out;
    EXPECT_EQ(refused.err, "jointsynth " + c.args[0] + ": " + c.existing.string() + ": exists; pass --force to replace it\n");
    std::vector<std::string> forced_args = c.args;
    forced_args.push_back("--force");
    if (c.args[0] == "export") {
      EXPECT_FALSE(fs::exists(c.existing / "fixed.stl"));
      const ProcessResult forced = Run(forced_args);
      EXPECT_EQ(forced.exit_code, 0) << forced.err;
      EXPECT_TRUE(fs::exists(c.existing / "fixed.stl"));
      continue;
    }
    EXPECT_EQ(ReadFile(c.existing), "mine\n");
    const ProcessResult forced = Run(forced_args);
    EXPECT_EQ(forced.exit_code, 0) << forced.err;
    EXPECT_NE(ReadFile(c.existing), "mine\n") << "not replaced";
    EXPECT_GT(fs::file_size(c.existing), 5u);
  }
  // validate --out: a folder that is not empty is refused (its --force run is ctest's validate_synthetic).
  fs::create_directories(dir() / "val");
  WriteFile(dir() / "val" / "mine.txt", "mine\n");
  const ProcessResult validate = Run({"validate", "--out", (dir() / "val").string()});
  EXPECT_EQ(validate.exit_code, 1);
  EXPECT_EQ(validate.err, "jointsynth validate: " + (dir() / "val").string() + ": exists; pass --force to replace it\n");
  ExpectNoTemporaryUnder(dir());
}

// bench --json: one JSON object on stdout (the table's figures, per configuration), progress on stderr.
TEST_F(CliManners, BenchJsonIsOneObjectOnStdoutWithProgressOnStderr) {
  const ProcessResult r = Run({"bench", (kScenes / "two_cubes.toml").string(), "--steps", "2", "--json", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(Lines(r.out).size(), 1u) << r.out;
  const nlohmann::json j = ParseOneJsonObject(r.out);
  EXPECT_EQ(j["scene"], (kScenes / "two_cubes.toml").string());
  EXPECT_EQ(j["identical"], true);
  ASSERT_EQ(j["configs"].size(), 2u) << r.out;
  EXPECT_EQ(j["configs"][0]["label"], "default");
  EXPECT_EQ(j["configs"][0]["threads"], 2);
  EXPECT_EQ(j["configs"][1]["label"], "--threads 1 --no-cull");
  EXPECT_EQ(j["configs"][1]["cull"], false);
  for (const nlohmann::json& c : j["configs"]) {
    EXPECT_EQ(c["steps"], 2);
    EXPECT_GT(c["evaluations"].get<int>(), 0);
    EXPECT_DOUBLE_EQ(c["total_s"].get<double>(),
                     c["load_s"].get<double>() + c["model_s"].get<double>() + c["steps_s"].get<double>());
    EXPECT_DOUBLE_EQ(c["ms_per_evaluation"].get<double>(), 1e3 * c["steps_s"].get<double>() / c["evaluations"].get<int>());
  }
  // The same run without --json prints the table; the progress lines name each configuration.
  EXPECT_EQ(Lines(r.err), (std::vector<std::string>{"jointsynth bench: timing 1 of 2: default (2 threads)",
                                                      "jointsynth bench: timing 2 of 2: --threads 1 --no-cull (1 threads)"}));
}

// bench on a congruence scene (the plate phantom) names what that criterion counts: load-solved
// evaluations and their layer passes, at least one per evaluation, of them the full ones, and no
// overlap evaluations.
TEST_F(CliManners, BenchOnACongruenceSceneCountsLayerPasses) {
  const fs::path scene = dir() / "plate.toml";
  WriteFile(scene, testing::PlatePhantomToml("-2.0", "2.0", "2.0", ""));
  const ProcessResult r = Run({"bench", scene.string(), "--steps", "3", "--json", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = ParseOneJsonObject(r.out);
  EXPECT_EQ(j["criterion"], "congruence");
  EXPECT_EQ(j["identical"], true);
  for (const nlohmann::json& c : j["configs"]) {
    EXPECT_EQ(c["steps"], 3);
    EXPECT_EQ(c["overlap_evaluations"], 0);
    EXPECT_GE(c["evaluation_layer_passes"].get<int>(), 1);
    EXPECT_GE(c["layer_passes"].get<int64_t>(), c["evaluations"].get<int64_t>());
    // The first evaluation's first pass is a full one; later evaluations may read its candidates.
    EXPECT_GE(c["full_layer_passes"].get<int64_t>(), 1);
    EXPECT_LE(c["full_layer_passes"].get<int64_t>(), c["layer_passes"].get<int64_t>());
    EXPECT_GE(c["evaluations"].get<int>(), 3);  // one at least per step
  }
  const ProcessResult table = Run({"bench", scene.string(), "--steps", "3", "--threads", "2"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  for (const char* row : {"| load-solved evaluations |", "| layer passes |", "|   of them full |", "|   its layer passes |"})
    EXPECT_NE(table.out.find(row), std::string::npos) << row << "\n" << table.out;
  EXPECT_EQ(table.out.find("overlap evaluations"), std::string::npos) << table.out;
  // A Hamilton scene keeps its rows and says so.
  const ProcessResult hamilton = Run({"bench", (kScenes / "two_cubes.toml").string(), "--steps", "1", "--json"});
  ASSERT_EQ(hamilton.exit_code, 0) << hamilton.err;
  EXPECT_EQ(ParseOneJsonObject(hamilton.out)["criterion"], "hamilton");
}

// Runs jointsynth with stderr on a pseudo-terminal (so that the progress line is drawn) and stdout into
// `out_file`; once `trigger` has appeared on the terminal, sends `signal`. Returns the exit status
// (as Wait) and what the terminal showed.
std::pair<int, std::string> RunOnTerminalAndSignal(const std::vector<std::string>& args, const fs::path& out_file,
                                                   const std::string& trigger, int signal) {
  std::vector<std::string> argv_text = {JOINTSYNTH_EXE};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out_name = out_file.string();
  int terminal = -1;
  const pid_t pid = forkpty(&terminal, nullptr, nullptr, nullptr);
  if (pid < 0) return {-1000, "forkpty failed"};
  if (pid == 0) {  // the child: only async-signal-safe calls until exec
    const int out = ::open(out_name.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int in = ::open("/dev/null", O_RDONLY);
    ::dup2(out, 1);
    ::dup2(in, 0);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  std::string shown;
  bool sent = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(180);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{terminal, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buffer[4096];
    const ssize_t n = ::read(terminal, buffer, sizeof buffer);
    if (n <= 0) break;  // EIO: the child has closed the terminal
    shown.append(buffer, static_cast<size_t>(n));
    if (!sent && shown.find(trigger) != std::string::npos) {
      ::kill(pid, signal);
      sent = true;
    }
  }
  ::close(terminal);
  if (!sent) ::kill(pid, SIGKILL);
  return {sent ? Wait(pid) : (Wait(pid), -2000), shown};
}

// 15 measured positions for the ellipsoid in its track, each a 4×4 matrix row by row: the fixed body still,
// the moving one stepped −7.5 … 13.5 mm along x (dir/fixed.txt, dir/moving.txt).
void WriteTrackKinematics(const fs::path& dir) {
  std::string fixed, moving;
  for (int k = 0; k < 15; ++k) {
    fixed += "1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1\n";
    moving += "1,0,0," + std::to_string(-7.5 + 1.5 * k) + ",0,1,0,0,0,0,1,0,0,0,0,1\n";
  }
  WriteFile(dir / "fixed.txt", fixed);
  WriteFile(dir / "moving.txt", moving);
}

// invivo: SIGINT and SIGTERM stop it after the step in progress; it writes nothing (no half-written
// folder), says so and how to run it again, and exits 130 / 143. The ellipsoid in its track, stepped
// through 15 measured positions (about a second of steps on one thread), is interrupted once the first
// step's progress line is drawn.
TEST_F(CliManners, InvivoInterruptedWritesNothingSaysHowToRerunAndExits130Or143) {
  WriteTrackKinematics(dir());
  for (const int signal : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(signal == SIGINT ? "SIGINT" : "SIGTERM");
    const fs::path out = dir() / ("out" + std::to_string(signal));
    const std::vector<std::string> args = {"invivo", (kScenes / "ellipsoid_in_track.toml").string(),
                                           "--fixed-kinematics", (dir() / "fixed.txt").string(),
                                           "--moving-kinematics", (dir() / "moving.txt").string(), "--out",
                                           out.string(), "--threads", "1", "--allow-far"};
    const auto [status, shown] = RunOnTerminalAndSignal(args, dir() / "stdout.txt", "invivo [", signal);
    ASSERT_EQ(status, 128 + signal) << shown;
    std::string rerun = "jointsynth";
    for (const std::string& a : args) rerun += " " + a;
    EXPECT_NE(shown.find(std::string("jointsynth invivo: interrupted by ") + (signal == SIGINT ? "SIGINT" : "SIGTERM") +
                         ": nothing is written (invivo has no --resume); run it again: " + rerun),
              std::string::npos)
        << shown;
    EXPECT_TRUE(!fs::exists(out) || fs::is_empty(out)) << out;
    EXPECT_EQ(ReadFile(dir() / "stdout.txt"), "");
  }
  ExpectNoTemporaryUnder(dir());
}

// ---------------------------------------------------------------------------------------------------
// Interrupted commands: SIGINT / SIGTERM finish the file being written, leave no half-written file
// and no temporary, print one line saying what is written and how to go on, and exit 130 / 143.

// "jointsynth" and `args` as typed (the tests' paths need no quoting).
std::string Typed(const std::vector<std::string>& args) {
  std::string line = "jointsynth";
  for (const std::string& a : args) line += " " + a;
  return line;
}

// The interruption line as a command prints it.
std::string Interrupted(const std::string& command, int signal, const std::string& what) {
  return "jointsynth " + command + ": interrupted by " + (signal == SIGINT ? "SIGINT" : "SIGTERM") + ": " + what;
}

// The ellipsoid in its track (16 feasible steps) as a run folder without a report.
fs::path TrackRun(CliTest& t) {
  return t.RunSearch("simulate", kScenes / "ellipsoid_in_track.toml", "track", {"--no-report", "--threads", "2"});
}

// render: stopped before the next frame; an unfinished MP4 or PNG sequence leaves nothing.
TEST_F(CliManners, RenderInterruptedLeavesNoAnimationSaysHowToRerunAndExits130Or143) {
  const fs::path run = TrackRun(*this);
  for (const auto& [signal, format, out] : {std::tuple{SIGINT, "mp4", dir() / "a.mp4"}, std::tuple{SIGTERM, "png", dir() / "frames"}}) {
    SCOPED_TRACE(format);
    const std::vector<std::string> args = {"render", run.string(), "--format", format, "--threads", "1", "--out", out.string()};
    const auto [status, shown] = RunOnTerminalAndSignal(args, dir() / "stdout.txt", "render [", signal);
    ASSERT_EQ(status, 128 + signal) << shown;
    EXPECT_NE(shown.find(Interrupted("render", signal, "no animation is written; run it again: " + Typed(args))),
              std::string::npos)
        << shown;
    EXPECT_FALSE(fs::exists(out)) << out;
    EXPECT_EQ(ReadFile(dir() / "stdout.txt"), "");
  }
  ExpectNoTemporaryUnder(dir());
}

// export: stopped after the frame whose files are written; no series file, so the folder is not
// mistaken for an export; the line's command (with --force) finishes it.
TEST_F(CliManners, ExportInterruptedKeepsWholeFramesWritesNoSeriesAndExits130) {
  const fs::path run = TrackRun(*this);
  const fs::path out = dir() / "vtp";
  const std::vector<std::string> args = {"export", run.string(), "--encoding", "ascii", "--out", out.string()};
  const auto [status, shown] = RunOnTerminalAndSignal(args, dir() / "stdout.txt", "export [", SIGINT);
  ASSERT_EQ(status, 130) << shown;
  std::smatch m;
  const std::regex line("jointsynth export: interrupted by SIGINT: ([0-9]+) of 16 frames are written in " + out.string() +
                        ", not path.pvd; run it again: ([^\r\n]*)");
  ASSERT_TRUE(std::regex_search(shown, m, line)) << shown;
  EXPECT_EQ(m[2].str(), Typed(args) + " --force");
  const int written = std::stoi(m[1].str());
  EXPECT_GE(written, 1);
  EXPECT_LT(written, 16);
  EXPECT_FALSE(fs::exists(out / "path.pvd"));
  int moving = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(out))
    if (e.path().filename().string().rfind("moving_", 0) == 0) {
      ++moving;
      const std::string text = ReadFile(e.path());
      EXPECT_NE(text.find("</VTKFile>"), std::string::npos) << e.path() << " is not whole";
    }
  EXPECT_EQ(moving, written);
  ExpectNoTemporaryUnder(dir());
  std::vector<std::string> again = args;
  again.push_back("--force");
  const ProcessResult finished = Run(again);
  ASSERT_EQ(finished.exit_code, 0) << finished.err;
  EXPECT_TRUE(fs::exists(out / "path.pvd"));
}

// compare: a --force rerun removes the earlier comparison first; stopped in the robust run, it keeps
// the finished thesis/ and writes nothing else, says so, and exits 143.
TEST_F(CliManners, CompareInterruptedKeepsTheFinishedMethodOnlyAndExits143) {
  const std::string scene = (kScenes / "ellipsoid_in_track.toml").string();
  const fs::path out = dir() / "compare";
  ASSERT_EQ(Run({"compare", scene, "--out", out.string(), "--threads", "2", "--quiet"}).exit_code, 0);
  ASSERT_TRUE(fs::exists(out / "compare.md"));
  const std::vector<std::string> args = {"compare", scene, "--out", out.string(), "--threads", "1", "--force"};
  const auto [status, shown] = RunOnTerminalAndSignal(args, dir() / "stdout.txt", "robust [", SIGTERM);
  ASSERT_EQ(status, 143) << shown;
  EXPECT_NE(shown.find(Interrupted("compare", SIGTERM,
                                   (out / "thesis").string() +
                                       " is written, robust/ and compare.md are not (compare has no --resume); run it "
                                       "again: " + Typed(args))),
            std::string::npos)
      << shown;
  EXPECT_EQ(DataRows(out / "thesis" / "path.csv"), 16u);
  for (const char* gone : {"compare.md", "compare.csv", "robust", "dofs.svg", "measures.png"})
    EXPECT_FALSE(fs::exists(out / gone)) << gone;
  EXPECT_EQ(ReadFile(dir() / "stdout.txt"), "");
  ExpectNoTemporaryUnder(dir());
}

// validate: stopped in the exhaustive search of its first case (after the Fletcher-Reeves run folder
// is written), it checks nothing and says how to run it again (--force: --out is not empty).
TEST_F(CliManners, ValidateInterruptedChecksNothingSaysHowToRerunAndExits143) {
  const fs::path out = dir() / "val";
  const std::vector<std::string> args = {"validate", "--out", out.string(), "--threads", "1"};
  const pid_t pid = Spawn(args, dir() / "out.txt", dir() / "err.txt");
  ASSERT_GT(pid, 0);
  const fs::path first = out / "cube_over_sphere" / "fletcher_reeves" / "path.csv";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(first) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGTERM);
  ASSERT_EQ(Wait(pid), 143) << ReadFile(dir() / "err.txt");
  EXPECT_EQ(ReadFile(dir() / "err.txt"),
            Interrupted("validate", SIGTERM,
                        "the finished cases' files are written under " + out.string() +
                            ", nothing is checked (validate has no --resume); run it again: " + Typed(args) +
                            " --force\n"));
  EXPECT_EQ(ReadFile(dir() / "out.txt"), "");
  EXPECT_FALSE(fs::exists(out / "cube_over_sphere" / "exhaustive"));
  EXPECT_FALSE(fs::exists(out / "ellipsoid_in_track"));
  ExpectNoTemporaryUnder(dir());
}

// simulate: a signal while the report renders its frames stops the report at the next frame; the
// path is complete, no animation or page is left, and the line's --resume makes the report.
TEST_F(CliManners, SimulateInterruptedInTheReportKeepsThePathSaysHowToMakeTheReportAndExits130) {
  const std::string scene = (kScenes / "ellipsoid_in_track.toml").string();
  const fs::path out = dir() / "run";
  const std::vector<std::string> args = {"simulate", scene, "--out", out.string(), "--threads", "1"};
  const auto [status, shown] = RunOnTerminalAndSignal(args, dir() / "stdout.txt", "report [", SIGINT);
  ASSERT_EQ(status, 130) << shown;
  const std::string resume = "jointsynth simulate " + scene + " --out " + out.string() + " --resume";
  EXPECT_NE(shown.find(Interrupted("simulate", SIGINT,
                                   "the path is complete (path.csv, transforms.csv, run.json); the report (animation, "
                                   "plots, index.html) is not; make it with: " + resume)),
            std::string::npos)
      << shown;
  EXPECT_EQ(DataRows(out / "path.csv"), 16u);
  EXPECT_EQ(nlohmann::json::parse(ReadFile(out / "run.json"))["complete"], true);
  for (const char* gone : {"animation.mp4", "animation.gif", "poster.png", "index.html"})
    EXPECT_FALSE(fs::exists(out / gone)) << gone;
  ExpectNoTemporaryUnder(dir());
  const ProcessResult made = Run({"simulate", scene, "--out", out.string(), "--resume", "--quiet", "--threads", "2"});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  EXPECT_TRUE(fs::exists(out / "index.html"));
  EXPECT_TRUE(fs::exists(out / "animation.gif"));
}

// Every regular file under `folder` with its bytes.
std::map<std::string, std::string> FolderContents(const fs::path& folder) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(folder))
    if (e.is_regular_file()) files[fs::relative(e.path(), folder).string()] = ReadFile(e.path());
  return files;
}

// invivo --force: the earlier result is replaced only when the new one is ready to be written, so a
// rerun interrupted in its steps leaves the earlier folder exactly as it was (it used to remove the
// plots and run/ at the start and keep invivo.json: a folder that looked finished).
TEST_F(CliManners, InvivoForceInterruptedKeepsTheEarlierResultWhole) {
  WriteTrackKinematics(dir());
  const fs::path out = dir() / "out";
  std::vector<std::string> args = {"invivo", (kScenes / "ellipsoid_in_track.toml").string(), "--fixed-kinematics",
                                   (dir() / "fixed.txt").string(), "--moving-kinematics", (dir() / "moving.txt").string(),
                                   "--out", out.string(), "--threads", "1", "--allow-far"};
  const ProcessResult first = Run(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::map<std::string, std::string> earlier = FolderContents(out);
  for (const char* f : {"invivo.json", "invivo.csv", "index.html", "dofs.svg", "f.png", "run/path.csv"})
    EXPECT_EQ(earlier.count(f), 1u) << f;
  args.push_back("--force");
  const auto [status, shown] = RunOnTerminalAndSignal(args, dir() / "stdout.txt", "invivo [", SIGINT);
  ASSERT_EQ(status, 130) << shown;
  EXPECT_NE(shown.find(Interrupted("invivo", SIGINT,
                                   "nothing is written, the earlier result in " + out.string() +
                                       " is kept (invivo has no --resume); run it again: " + Typed(args))),
            std::string::npos)
      << shown;
  EXPECT_EQ(FolderContents(out), earlier);
  ExpectNoTemporaryUnder(dir());
}

// A congruence path's first sweep (from the step nearest the scan to `from`) has its own progress
// line, "simulate approach sweep", counted in the sweep's steps, before the path's own line: the
// plate phantom stepped yaw -10..10 by 2.5 from the scan at 0 sweeps 0, -2.5, ..., -10 (5 steps) first.
TEST_F(CliManners, CongruenceApproachSweepShowsItsOwnProgressBeforeThePath) {
  const fs::path scene = dir() / "plate.toml";
  WriteFile(scene, testing::PlatePhantomToml("-10.0", "10.0", "2.5",
                                             "initial = { horizontal = 0.3, depth = 0.3, pitch = 1.5 }\n"));

  const std::vector<std::string> args = {"simulate", scene.string(), "--out", (dir() / "run").string(), "--threads", "1",
                                         "--no-report"};
  const auto [status, shown] = RunOnTerminalAndSignal(args, dir() / "stdout.txt", "simulate [", SIGINT);
  ASSERT_EQ(status, 130) << shown;
  const size_t path_line = shown.find("simulate [");
  for (const char* count : {"] 1/5 ", "] 5/5 "}) {
    const size_t at = shown.find(count);
    ASSERT_NE(at, std::string::npos) << count << "\n" << shown;
    EXPECT_LT(at, path_line) << count;
    const size_t label = shown.rfind("simulate approach sweep [", at);
    EXPECT_NE(label, std::string::npos) << count << "\n" << shown;
  }
  EXPECT_NE(shown.find("] 5/9 "), std::string::npos) << shown;  // the path's line starts with the sweep's 5 steps
}

}  // namespace
}  // namespace jointsynth
