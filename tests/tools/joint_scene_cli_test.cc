// `jointsynth joint-scene` end to end: the real binary (JOINTSYNTH_EXE) on two box meshes written
// here. A written scene loads with `jointsynth scene`; the output is never overwritten without
// --force; bad input (a missing file, a mesh with a NaN, a label absent from the map, a bad --side,
// --frame or --superior) is one line on stderr naming the flag, exit 1, and writes nothing.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// An axis-aligned box [lo, hi] as an OBJ with outward quads; `nan` spoils one coordinate.
void WriteBox(const fs::path& file, double x0, double y0, double z0, double x1, double y1, double z1, bool nan = false) {
  std::ofstream out(file);
  for (int i = 0; i < 8; ++i) {
    if (nan && i == 5) {
      out << "v 0 nan 0\n";
      continue;
    }
    out << "v " << ((i & 1) ? x1 : x0) << " " << ((i & 2) ? y1 : y0) << " " << ((i & 4) ? z1 : z0) << "\n";
  }
  out << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
}

class JointSceneCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("joint_scene_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // A calcaneus long along y and a talus above it towards −y (anterior), 2 mm apart.
    WriteBox(dir_ / "calc.obj", -10, -30, 0, 10, 30, 15);
    WriteBox(dir_ / "talus.obj", -7, -25, 17, 7, -5, 29);
    WriteBox(dir_ / "nan.obj", -7, -25, 17, 7, -5, 29, true);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  /// Runs `jointsynth joint-scene ARGS`; stdout and stderr land in out_ and err_.
  int Run(const std::string& args) {
    const std::string cmd = std::string(JOINTSYNTH_EXE) + " joint-scene " + args + " > " + (dir_ / "out").string() +
                            " 2> " + (dir_ / "err").string();
    const int status = std::system(cmd.c_str());
    out_ = Slurp(dir_ / "out");
    err_ = Slurp(dir_ / "err");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Bones(const std::string& moving = "talus.obj") const {
    return "--fixed " + (dir_ / "calc.obj").string() + " --moving " + (dir_ / moving).string() + " --voxel-mm 1";
  }
  /// One line on stderr, naming `flag`.
  void ExpectOneLineNaming(const std::string& flag) const {
    EXPECT_EQ(std::count(err_.begin(), err_.end(), '\n'), 1) << err_;
    EXPECT_NE(err_.find(flag), std::string::npos) << err_;
  }
  fs::path dir_;
  std::string out_, err_;
};

TEST_F(JointSceneCli, WritesALoadableSceneAndRefusesToOverwrite) {
  const fs::path scene = dir_ / "s.toml";
  ASSERT_EQ(Run(Bones() + " --side right --out " + scene.string()), 0) << err_;
  EXPECT_NE(out_.find("wrote"), std::string::npos);
  const std::string text = Slurp(scene);
  EXPECT_NE(text.find("anterior = [0.0, -1.0, 0.0]"), std::string::npos) << text;
  EXPECT_NE(text.find("medial = [1.0, 0.0, 0.0]"), std::string::npos) << text;  // superior × anterior
  EXPECT_NE(text.find("step = \"yaw\""), std::string::npos);
  // The default criterion: congruence at a load along the facets, so no V0.
  EXPECT_NE(text.find("criterion = \"congruence\""), std::string::npos) << text;
  EXPECT_EQ(text.find("v0_mm3 = "), std::string::npos) << text;
  const std::string check = std::string(JOINTSYNTH_EXE) + " scene " + scene.string() + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(check.c_str()), 0);
  // Again: refused (exit 1, the file unchanged), then --force.
  EXPECT_EQ(Run(Bones() + " --side left --out " + scene.string()), 1);
  ExpectOneLineNaming("--out");
  EXPECT_EQ(Slurp(scene), text);
  EXPECT_NE(text.find("horizontal = [1.0, 0.0, 0.0]"), std::string::npos) << text;  // --frame scanner: +x
  ASSERT_EQ(Run(Bones() + " --side left --frame anatomy --out " + scene.string() + " --force"), 0) << err_;
  const std::string left = Slurp(scene);
  EXPECT_NE(left.find("medial = [-1.0, 0.0, 0.0]"), std::string::npos) << left;  // anterior × superior
  EXPECT_NE(left.find("horizontal = [-1.0, 0.0, 0.0]"), std::string::npos) << left;  // --frame anatomy: medial
  EXPECT_NE(left.find("--side left --voxel-mm 1 --frame anatomy --out s.toml"), std::string::npos) << left;
}

TEST_F(JointSceneCli, HelpNamesTheRules) {
  ASSERT_EQ(Run("--help"), 0);
  EXPECT_NE(out_.find("--frame"), std::string::npos);
  EXPECT_NE(out_.find("d0 + 1 mm"), std::string::npos);
}

TEST_F(JointSceneCli, BadInputIsOneLineAndExitOne) {
  const std::string out = " --out " + (dir_ / "bad.toml").string();
  EXPECT_EQ(Run(Bones() + " --side up" + out), 1);
  ExpectOneLineNaming("--side");
  EXPECT_EQ(Run(Bones() + " --side right --frame tilted" + out), 1);
  ExpectOneLineNaming("--frame");
  EXPECT_EQ(Run(Bones() + " --side right --superior 0,0" + out), 1);
  ExpectOneLineNaming("--superior");
  EXPECT_EQ(Run(Bones("missing.obj") + " --side right" + out), 1);
  ExpectOneLineNaming("--moving");
  EXPECT_NE(err_.find("missing.obj"), std::string::npos) << err_;
  EXPECT_EQ(Run(Bones("nan.obj") + " --side right" + out), 1);
  ExpectOneLineNaming("--moving");
  EXPECT_NE(err_.find("nan.obj"), std::string::npos) << err_;
  // A label map without the label asked for: the map is made by `jointsynth voxelize` (label 1).
  const std::string map = (dir_ / "talus.nii.gz").string();
  const std::string voxelize = std::string(JOINTSYNTH_EXE) + " voxelize " + (dir_ / "talus.obj").string() + " " + map +
                               " --voxel-mm 1 > /dev/null 2>&1";
  ASSERT_EQ(std::system(voxelize.c_str()), 0);
  EXPECT_EQ(Run("--fixed " + (dir_ / "calc.obj").string() + " --moving " + map + ":4 --voxel-mm 1 --side right" + out), 1);
  ExpectOneLineNaming("--moving");
  EXPECT_FALSE(fs::exists(dir_ / "bad.toml"));
  // The same map with its label: a scene (labels body).
  ASSERT_EQ(Run("--fixed " + (dir_ / "calc.obj").string() + " --moving " + map + ":1 --voxel-mm 1 --side right" + out), 0)
      << err_;
  EXPECT_NE(Slurp(dir_ / "bad.toml").find("labels = { file = "), std::string::npos);
  // Usage errors (a missing required flag) stay exit 2.
  EXPECT_EQ(Run(Bones() + out), 2);
}

}  // namespace
}  // namespace jointsynth
