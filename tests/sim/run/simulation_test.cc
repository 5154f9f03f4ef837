// Tests sim/run/simulation.h's run-folder lifecycle on scenes/two_cubes.toml (5 steps, thesis method):
// without a folder nothing is written; an earlier run is refused unless resumed or forced; a run
// stopped by stop_requested after two steps is consistent on disk and, resumed, ends with the same
// path.csv (apart from seconds) and state as an uninterrupted run; a resume needs a folder.
#include "sim/run/simulation.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "sim/scene/scene.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// path.csv without its `seconds` column (the only column that differs between runs).
// path.csv without its `seconds` column (the only one that differs between runs), found by its name
// in the header.
std::string WithoutSeconds(const std::string& csv) {
  const auto fields = [](const std::string& line) {
    std::vector<std::string> out;
    size_t at = 0;
    for (size_t comma; (comma = line.find(',', at)) != std::string::npos; at = comma + 1)
      out.push_back(line.substr(at, comma - at));
    out.push_back(line.substr(at));
    return out;
  };
  std::string out;
  size_t seconds = std::string::npos;
  for (size_t at = 0; at < csv.size();) {
    const size_t end = csv.find('\n', at);
    const std::vector<std::string> row = fields(csv.substr(at, end - at));
    at = end == std::string::npos ? csv.size() : end + 1;
    if (seconds == std::string::npos) {
      seconds = static_cast<size_t>(std::find(row.begin(), row.end(), "seconds") - row.begin());
      EXPECT_LT(seconds, row.size()) << "no seconds column in the header";
    }
    for (size_t c = 0; c < row.size(); ++c)
      if (c != seconds) out += row[c] + (c + 1 < row.size() ? "," : "");
    out += "\n";
  }
  return out;
}

TEST(Simulation, RunFolderLifecycle) {
  Expected<Scene> scene = LoadScene(fs::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "two_cubes.toml");
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const fs::path dir = fs::temp_directory_path() / ("jointsynth_simulation_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);

  // No folder: the steps only.
  Expected<Simulation> bare = Simulate(*scene, {});
  ASSERT_TRUE(bare.ok()) << bare.error().ToString();
  ASSERT_EQ(bare->steps.size(), 5u);
  EXPECT_TRUE(bare->info.complete);
  EXPECT_FALSE(bare->stopped);
  EXPECT_FALSE(fs::exists(dir));

  SimulationOptions options;
  options.out = dir / "whole";
  ASSERT_TRUE(Simulate(*scene, options).ok());
  const std::string whole = Read(dir / "whole" / "path.csv");
  // An earlier run is refused, by name; --force replaces it.
  Expected<Simulation> again = Simulate(*scene, options);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().ToString().find("whole/path.csv"), std::string::npos) << again.error().ToString();
  EXPECT_NE(again.error().ToString().find("--resume"), std::string::npos);
  options.force = true;
  ASSERT_TRUE(Simulate(*scene, options).ok());
  EXPECT_EQ(WithoutSeconds(Read(dir / "whole" / "path.csv")), WithoutSeconds(whole));

  // Stopped after two steps: two rows on disk, resumable to the same path.
  options.out = dir / "part";
  options.force = false;
  size_t written = 0;
  options.on_step = [&](const std::vector<StepRecord>& steps, size_t) { written = steps.size(); };
  options.stop_requested = [&] { return written >= 2; };
  Expected<Simulation> part = Simulate(*scene, options);
  ASSERT_TRUE(part.ok()) << part.error().ToString();
  EXPECT_TRUE(part->stopped);
  EXPECT_FALSE(part->info.complete);
  ASSERT_EQ(part->steps.size(), 2u);
  const std::string whole_rows = WithoutSeconds(whole);
  size_t third_row = 0;
  for (int lines = 0; lines < 3; ++lines) third_row = whole_rows.find('\n', third_row) + 1;
  EXPECT_EQ(WithoutSeconds(Read(dir / "part" / "path.csv")), whole_rows.substr(0, third_row));  // header + 2 rows
  options.stop_requested = nullptr;
  options.resume = true;
  size_t resumed = 0;
  options.on_resume = [&](size_t finished) { resumed = finished; };
  Expected<Simulation> rest = Simulate(*scene, options);
  ASSERT_TRUE(rest.ok()) << rest.error().ToString();
  EXPECT_EQ(resumed, 2u);
  EXPECT_EQ(rest->resumed_steps, 2u);
  EXPECT_TRUE(rest->info.complete);
  EXPECT_EQ(WithoutSeconds(Read(dir / "part" / "path.csv")), WithoutSeconds(whole));

  // A resume needs a folder.
  SimulationOptions no_folder;
  no_folder.resume = true;
  EXPECT_FALSE(Simulate(*scene, no_folder).ok());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace jointsynth
