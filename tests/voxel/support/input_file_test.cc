// Tests voxel/support/input_file.h and size_limits.h: what is not a regular file, or is over the cap,
// is refused before it is read; a regular file is read whole. The grid caps pass real sizes and
// refuse bombs with the size and the cap in the message.
#include "voxel/support/input_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "voxel/support/size_limits.h"

namespace jointsynth {
namespace {

class InputFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("input_file_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path Write(const std::string& name, const std::string& text) {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::filesystem::path dir_;
};

TEST_F(InputFile, ReadsARegularFileWhole) {
  std::string text;
  for (int i = 0; i < 100000; ++i) text += static_cast<char>('a' + i % 26);
  const auto p = Write("a.txt", text);
  Expected<std::string> read = ReadRegularFile(p, kMiB, "test file");
  ASSERT_TRUE(read.ok()) << read.error().ToString();
  EXPECT_EQ(*read, text);
  EXPECT_EQ(InputFileProblem(p, kMiB, "test file"), "");
  // Exactly at the cap passes; one byte more does not.
  EXPECT_TRUE(ReadRegularFile(p, 100000, "test file").ok());
  EXPECT_EQ(ReadRegularFile(p, 99999, "test file").error().ToString(),
            p.string() + ": is 100000 bytes, more than the cap of 99999 bytes for a test file");
  const auto empty = Write("empty.txt", "");
  EXPECT_EQ(*ReadRegularFile(empty, kMiB), "");
}

TEST_F(InputFile, RefusesDirectoriesDevicesFifosAndMissingFiles) {
  EXPECT_EQ(ReadRegularFile(dir_, kMiB, "scene file").error().ToString(),
            dir_.string() + ": is a directory, not a scene file");
  EXPECT_EQ(ReadRegularFile("/dev/zero", kMiB, "scene file").error().ToString(),
            "/dev/zero: is not a regular file (a device, FIFO or socket); expected a scene file");
  const std::filesystem::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(ReadRegularFile(fifo, kMiB, "scene file").error().message,
            "is not a regular file (a device, FIFO or socket); expected a scene file");
  EXPECT_EQ(ReadRegularFile(dir_ / "nope", kMiB).error().message, "no such file");
  EXPECT_EQ(ReadRegularFile(dir_ / "nope" / "deeper", kMiB).error().message, "no such file");
}

TEST(ByteCount, FormatsWholeUnits) {
  EXPECT_EQ(FormatByteCount(kMaxSceneFileBytes), "1 MiB");
  EXPECT_EQ(FormatByteCount(kMaxKinematicsFileBytes), "64 MiB");
  EXPECT_EQ(FormatByteCount(kMaxMeshFileBytes), "2 GiB");
  EXPECT_EQ(FormatByteCount(1000), "1000 bytes");
}

TEST(GridSize, RealSizesPassAndBombsAreRefused) {
  EXPECT_EQ(GridSizeProblem(512, 512, 400), "");                  // a CT: 1.05e8 voxels
  EXPECT_EQ(GridSizeProblem(512, 512, 400, kMaxBodyVoxels), "");  // also as a body
  EXPECT_EQ(GridSizeProblem(1e5, 1e5, 1e5),
            "a grid of 100000 x 100000 x 100000 voxels has 100000 along x, more than the cap of 65536 (2^16) per axis");
  EXPECT_EQ(GridSizeProblem(2000, 2000, 1000),
            "a grid of 2000 x 2000 x 1000 = 4e+09 voxels is more than the cap of 2147483648 (2^31) voxels");
  EXPECT_EQ(GridSizeProblem(1000, 1000, 1000, kMaxBodyVoxels),
            "a grid of 1000 x 1000 x 1000 = 1e+09 voxels is more than the cap of 268435456 (2^28) voxels");
  EXPECT_NE(GridSizeProblem(std::nan(""), 1, 1), "");
  EXPECT_NE(GridSizeProblem(1, 1, INFINITY), "");
  // The caps' boundaries: 2^16 per axis passes, 2^16 + 1 does not; 2^31 in all passes.
  EXPECT_EQ(GridSizeProblem(65536, 32768, 1), "");
  EXPECT_NE(GridSizeProblem(65537, 1, 1), "");
  EXPECT_NE(GridSizeProblem(65536, 32768, 1.0001), "");
}

}  // namespace
}  // namespace jointsynth
