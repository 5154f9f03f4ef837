// Tests sim/scene/scene_file.h against hostile scenes: size caps checked before anything is
// allocated (shapes, lattices, exhaustive grids), bounds on the V0 search keys that overflowed an
// int or never converged, and input files that are not regular files or are too large.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "sim/scene/scene_file.h"

namespace jointsynth {
namespace {

constexpr std::string_view kScene =
    "version = 1\n"                  // 1
    "[[body]]\n"                     // 2
    "name = \"floor\"\n"             // 3
    "fixed = true\n"                 // 4
    "voxel_mm = 1.0\n"               // 5
    "shape = { box = [8, 2, 8] }\n"  // 6
    "[[body]]\n"                     // 7
    "name = \"cube\"\n"              // 8
    "voxel_mm = 1.0\n"               // 9
    "shape = { box = [2, 2, 2] }\n"  // 10
    "center_mm = [0, 3, 0]\n"        // 11
    "[motion]\n"                     // 12
    "step = \"horizontal\"\n"        // 13
    "from = -2.0\n"                  // 14
    "to = 2.0\n"                     // 15
    "by = 1.0\n";                    // 16

std::string With(std::string_view from, std::string_view to, std::string_view after = "") {
  std::string text(kScene);
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the scene";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text + std::string(after);
}

std::string ErrorOf(const std::string& toml) {
  const Expected<SceneSpec> scene = ParseSceneString(toml, "scenes/x.toml");
  return scene.ok() ? std::string("(no error)") : scene.error().ToString();
}

TEST(SceneFileLimits, ShapeBombsAreRefusedWithTheSizeAndTheCap) {
  // 10^15 voxels: the message names the field, the size and the cap (2^31), before any allocation.
  EXPECT_EQ(ErrorOf(With("box = [2, 2, 2]", "box = [100000, 100000, 100000]")),
            "scenes/x.toml:10: body[1].shape: a grid of 100000 x 100000 x 100000 voxels has 100000 along x, more "
            "than the cap of 65536 (2^16) per axis");
  EXPECT_EQ(ErrorOf(With("box = [2, 2, 2]", "box = [3000, 3000, 3000]")),
            "scenes/x.toml:10: body[1].shape: a grid of 3000 x 3000 x 3000 = 2.7e+10 voxels is more than the cap of "
            "268435456 (2^28) voxels");
  // 1000^3 = 10^9 voxels would need > 12 GiB as a solid body; 2^28 = 2.7e8 is the body cap.
  EXPECT_EQ(ErrorOf(With("box = [2, 2, 2]", "box = [1000, 1000, 1000]")),
            "scenes/x.toml:10: body[1].shape: a grid of 1000 x 1000 x 1000 = 1e+09 voxels is more than the cap of "
            "268435456 (2^28) voxels");
  EXPECT_EQ(ErrorOf(With("box = [2, 2, 2]", "box = [640, 640, 640]")), "(no error)") << "2.6e8 < 2^28";
  EXPECT_NE(ErrorOf(With("box = [2, 2, 2]", "box = [646, 646, 646]")).find("cap of 268435456"), std::string::npos)
      << "2.696e8 > 2^28";
  EXPECT_NE(ErrorOf(With("box = [2, 2, 2] }", "sphere = 1e12 }")).find("more than the cap of 65536"),
            std::string::npos);
  EXPECT_NE(ErrorOf(With("center_mm = [0, 3, 0]", "center_mm = [0, 3, 0]\nlattice = [2000000, 2000000, 2000000]"))
                .find("scenes/x.toml:12: body[1].lattice: a grid of 2e+06 x 2e+06 x 2e+06"),
            std::string::npos);
}

TEST(SceneFileLimits, RealSizesPass) {
  // A 512 x 512 x 400 body is 1.05e8 voxels: within the cap (only the reader's check runs here).
  EXPECT_EQ(ErrorOf(With("center_mm = [0, 3, 0]", "center_mm = [0, 3, 0]\nlattice = [512, 512, 400]")),
            "(no error)");
}

TEST(SceneFileLimits, ExhaustiveGridIsCapped) {
  // 10^6 x 10^6 poses per step ran for ever; 10^5 (a real grid) passes.
  EXPECT_EQ(ErrorOf(std::string(kScene) +
                    "[exhaustive]\nroll = { min = -5, max = 5, samples = 1000000 }\n"
                    "yaw = { min = -5, max = 5, samples = 1000000 }\n"),
            "scenes/x.toml:17: exhaustive: a grid of 1000000 x 1000000 = 1e+12 poses per step is more than the cap "
            "of 1e+06 poses");
  EXPECT_EQ(ErrorOf(std::string(kScene) +
                    "[exhaustive]\nroll = { min = -5, max = 5, samples = 100 }\n"
                    "yaw = { min = -5, max = 5, samples = 1000 }\n"),
            "(no error)");
}

TEST(SceneFileLimits, VolumeSearchKeysAreBounded) {
  EXPECT_EQ(ErrorOf(std::string(kScene) + "[contact_volume]\naccuracy_mm = 1e-300\n"),
            "scenes/x.toml:18: contact_volume.accuracy_mm: expected a number of mm in [1e-6, 10], got 1e-300");
  EXPECT_EQ(ErrorOf(std::string(kScene) + "[contact_volume]\nmaximum_mm = 1e9\n"),
            "scenes/x.toml:18: contact_volume.maximum_mm: expected a number of mm in (0, 1000], got 1e+09");
  EXPECT_EQ(ErrorOf(std::string(kScene) + "[contact_volume]\nstep_mm = -1e-9\n"),
            "scenes/x.toml:18: contact_volume.step_mm: expected a non-zero number of mm with 1e-4 <= |step_mm| <= "
            "1000, got -1e-09");
  // Each key within its bounds, but 1000 / 1e-4 = 10^7 steps: the pair is refused.
  EXPECT_EQ(ErrorOf(std::string(kScene) + "[contact_volume]\nstep_mm = -1e-4\nmaximum_mm = 1000\n"),
            "scenes/x.toml:18: contact_volume.step_mm: maximum_mm / |step_mm| = 1000 / 1e-04 makes 10000000 V0 "
            "search steps; expected at most 1000000");
  EXPECT_EQ(ErrorOf(std::string(kScene) + "[optimizer]\nmax_iterations = 1000000000\n"),
            "scenes/x.toml:18: optimizer.max_iterations: expected an integer from 1 to 100000, got 1000000000");  // integers print whole
}

class SceneFileInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("scene_inputs_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(SceneFileInputs, DirectoriesDevicesFifosAndLargeFilesAreRefused) {
  EXPECT_EQ(LoadSceneFile(dir_).error().ToString(), dir_.string() + ": is a directory, not a scene file");
  EXPECT_EQ(LoadSceneFile("/dev/zero").error().ToString(),
            "/dev/zero: is not a regular file (a device, FIFO or socket); expected a scene file");
  const std::filesystem::path fifo = dir_ / "fifo.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(LoadSceneFile(fifo).error().ToString(),
            fifo.string() + ": is not a regular file (a device, FIFO or socket); expected a scene file");
  const std::filesystem::path big = dir_ / "big.toml";
  {
    std::ofstream out(big);
    out << std::string(kScene) << "# " << std::string((1 << 20) + 10, 'x') << "\n";
  }
  EXPECT_EQ(LoadSceneFile(big).error().ToString(),
            big.string() + ": is " + std::to_string(std::filesystem::file_size(big)) +
                " bytes, more than the cap of 1 MiB for a scene file");
  EXPECT_EQ(LoadSceneFile(dir_ / "missing.toml").error().ToString(), (dir_ / "missing.toml").string() + ": no such file");
  const std::filesystem::path good = dir_ / "good.toml";
  {
    std::ofstream out(good);
    out << kScene;
  }
  EXPECT_TRUE(LoadSceneFile(good).ok());
}

}  // namespace
}  // namespace jointsynth
