// Tests for sim/run/run_report.h: a tiny simulation of scenes/two_cubes.toml, in-process, into a
// temporary run folder, then the report: every file exists, the GIF decodes with one frame per
// feasible step, index.html links exactly the files that exist and shows run.json's numbers, and no
// temporary file is left.
#include "sim/run/run_report.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <gif_lib.h>
#include <gtest/gtest.h>

#include "sim/search/path_search.h"
#include "sim/run/run_files.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every file under `dir`, relative, sorted.
std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) names.push_back(fs::relative(e.path(), dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

class RunReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("jointsynth_report_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid())) / "run";
    fs::remove_all(dir_.parent_path());
    Expected<Scene> scene = LoadScene(fs::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "two_cubes.toml");
    ASSERT_TRUE(scene.ok()) << scene.error().ToString();
    scene_ = std::make_unique<Scene>(std::move(scene).value());
    const ContactModel model(*scene_);
    PathSearchOptions options;
    options.threads = 2;
    steps_ = RunPathSearch(model, options);
    RunInfo info;
    info.command = "simulate";
    info.version = "test";
    Expected<bool> ok = WriteRunFolder(dir_, *scene_, steps_, info);
    ASSERT_TRUE(ok.ok()) << ok.error().ToString();
  }
  void TearDown() override { fs::remove_all(dir_.parent_path()); }

  static RunReportOptions SmallOptions() {
    RunReportOptions o;
    o.frames.width = 160;
    o.frames.height = 120;
    o.frames.msaa = 0;
    o.frames.threads = 2;
    o.plot_width = 400;
    o.plot_height = 300;
    return o;
  }

  fs::path dir_;
  std::unique_ptr<Scene> scene_;
  std::vector<StepRecord> steps_;
};

TEST_F(RunReportTest, WritesEveryFileAndTheGifHasOneFramePerFeasibleStep) {
  // The scene steps 0..1 mm by 0.25: five steps (arithmetic, not the code's StepValues).
  ASSERT_EQ(steps_.size(), 5u);
  const int feasible = static_cast<int>(std::count_if(steps_.begin(), steps_.end(),
                                                      [](const StepRecord& s) { return s.measures.feasible; }));
  ASSERT_GT(feasible, 0);
  size_t progress_calls = 0;
  RunReportOptions options = SmallOptions();
  options.on_frame = [&](size_t done, size_t total) {
    ++progress_calls;
    EXPECT_EQ(done, progress_calls);
    EXPECT_EQ(total, static_cast<size_t>(feasible));
  };
  Expected<RunReport> report = WriteRunReport(*scene_, dir_, options);
  ASSERT_TRUE(report.ok()) << report.error().ToString();
  EXPECT_EQ(report->frames, feasible);
  EXPECT_EQ(progress_calls, static_cast<size_t>(feasible));
  EXPECT_EQ(report->index_html, dir_ / "index.html");

  // Exactly the run's files plus the report's: nothing temporary left behind.
  const std::vector<std::string> expected = {
      "animation.gif", "animation.mp4", "index.html", "path.csv", "plots/dofs.png", "plots/dofs.svg",
      "plots/measures.png", "plots/measures.svg", "poster.png", "run.json", "scene.toml", "state.txt",
      "transforms.csv"};
  EXPECT_EQ(Listing(dir_), expected);
  for (const fs::path& f : report->files) EXPECT_GT(fs::file_size(f), 0u) << f;

  int err = 0;
  GifFileType* gif = DGifOpenFileName((dir_ / "animation.gif").c_str(), &err);
  ASSERT_NE(gif, nullptr) << GifErrorString(err);
  ASSERT_EQ(DGifSlurp(gif), GIF_OK);
  EXPECT_EQ(gif->SWidth, 160);
  EXPECT_EQ(gif->SHeight, 120);
  EXPECT_EQ(gif->ImageCount, feasible);
  DGifCloseFile(gif, &err);

  // The poster is a PNG of the frame size (signature and IHDR width/height, read by hand).
  const std::string png = ReadText(dir_ / "poster.png");
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const auto be32 = [&](size_t at) {
    return (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) |
           (uint32_t(uint8_t(png[at + 2])) << 8) | uint32_t(uint8_t(png[at + 3]));
  };
  EXPECT_EQ(be32(16), 160u);
  EXPECT_EQ(be32(20), 120u);

  // index.html: well-formed enough (balanced main tags), every local link/src names a file that
  // exists, and the animation, plots and data files are all linked.
  const std::string html = ReadText(dir_ / "index.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  for (const char* tag : {"html", "head", "body", "table", "figure", "style", "title"}) {
    const std::string open = std::string("<") + tag, close = std::string("</") + tag + ">";
    size_t opens = 0, closes = 0;
    for (size_t at = html.find(open); at != std::string::npos; at = html.find(open, at + 1))
      if (at + open.size() < html.size() && (html[at + open.size()] == '>' || html[at + open.size()] == ' ')) ++opens;
    for (size_t at = html.find(close); at != std::string::npos; at = html.find(close, at + 1)) ++closes;
    EXPECT_EQ(opens, closes) << tag;
    EXPECT_GT(opens, 0u) << tag;
  }
  std::set<std::string> referenced;
  const std::regex ref(R"re((?:href|src)="([^"]*)")re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), ref); it != std::sregex_iterator(); ++it) {
    const std::string target = (*it)[1];
    EXPECT_EQ(target.find(':'), std::string::npos) << "not relative: " << target;
    EXPECT_TRUE(fs::is_regular_file(dir_ / target)) << target;
    referenced.insert(target);
  }
  for (const char* f : {"animation.gif", "animation.mp4", "poster.png", "plots/dofs.svg", "plots/dofs.png",
                        "plots/measures.svg", "plots/measures.png", "path.csv", "transforms.csv", "run.json"})
    EXPECT_TRUE(referenced.count(f)) << f;
  // One table row per path.csv row, plus the header row of that table.
  const std::string csv = ReadText(dir_ / "path.csv");
  const size_t csv_rows = std::count(csv.begin(), csv.end(), '\n') - 1;  // less the header
  const size_t table_start = html.find("<h2>Path (path.csv)</h2>");
  ASSERT_NE(table_start, std::string::npos);
  size_t trs = 0;
  for (size_t at = html.find("<tr", table_start); at != std::string::npos; at = html.find("<tr", at + 1)) ++trs;
  EXPECT_EQ(trs, csv_rows + 1);
}

TEST_F(RunReportTest, PageShowsRunJsonAxisAndTotals) {
  // Replace run.json's axis and totals with numbers of our own and check the page prints them.
  std::string json = ReadText(dir_ / "run.json");
  const size_t axis = json.find("\"axis\"");
  ASSERT_NE(axis, std::string::npos);
  json = json.substr(0, axis) +
         "\"axis\": {\"direction\": [0.6, 0.0, 0.8], \"point_mm\": [1, 2, 3], \"inclination_deg\": 12.344,"
         " \"deviation_deg\": -36.87, \"dispersion_deg\": 0.5, \"total_rotation_deg\": 41.0}\n}\n";
  const size_t totals = json.find("\"totals\"");
  ASSERT_NE(totals, std::string::npos);
  const size_t end = json.find('}', totals);
  json = json.substr(0, totals) +
         "\"totals\": {\"steps\": 5, \"steps_planned\": 5, \"feasible_steps\": 4, \"evaluations\": 1234,"
         " \"seconds_in_steps\": 9.876, \"seconds_this_invocation\": 10.5, \"seconds_per_step\": 1.9752,"
         " \"evaluations_per_step\": 246.8}" + json.substr(end + 1);
  {
    std::ofstream out(dir_ / "run.json", std::ios::binary);
    out << json;
  }
  RunReportOptions options = SmallOptions();
  options.render = false;
  Expected<RunReport> report = WriteRunReport(*scene_, dir_, options);
  ASSERT_TRUE(report.ok()) << report.error().ToString();
  EXPECT_EQ(report->frames, 0);
  EXPECT_FALSE(fs::exists(dir_ / "animation.gif"));
  const std::string html = ReadText(dir_ / "index.html");
  for (const char* text : {"(0.6000, 0.0000, 0.8000)", "12.34&deg;", "-36.87&deg;", "0.50&deg;", "41.00&deg;",
                           "4 / 5 / 5", "1234 (246.8 per step)", "9.88 s (1.98 s per step)", "(1.00, 2.00, 3.00)"})
    EXPECT_NE(html.find(text), std::string::npos) << text;
  // The wall time includes making the report: run.json's 10.5 s plus this call's own time.
  const std::string wall = "wall time (search and this report)</td><td>";
  const size_t at = html.find(wall);
  ASSERT_NE(at, std::string::npos);
  const double wall_s = std::stod(html.substr(at + wall.size()));
  EXPECT_GE(wall_s, 10.5);
  EXPECT_LT(wall_s, 10.5 + 60);
  EXPECT_EQ(html.find("animation.gif"), std::string::npos);  // nothing rendered: not linked
  EXPECT_NE(html.find("rendering skipped"), std::string::npos);
}

TEST_F(RunReportTest, MissingRunFilesAreErrorsNamingTheFile) {
  fs::remove(dir_ / "run.json");
  Expected<RunReport> report = WriteRunReport(*scene_, dir_, SmallOptions());
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.error().ToString().find("run.json"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "index.html"));
}

TEST_F(RunReportTest, BadViewIsAnErrorAndLeavesNoPartialAnimation) {
  RunReportOptions options = SmallOptions();
  options.frames.view = "sideways";
  Expected<RunReport> report = WriteRunReport(*scene_, dir_, options);
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.error().ToString().find("view"), std::string::npos);
  const std::vector<std::string> expected = {"path.csv", "run.json", "scene.toml", "state.txt", "transforms.csv"};
  EXPECT_EQ(Listing(dir_), expected);
}

}  // namespace
}  // namespace jointsynth
