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
#include <map>
#include <array>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <gif_lib.h>
#include <gtest/gtest.h>

#include "bridge/render/renderer.h"
#include "bridge/render/video_writer.h"
#include "sim/search/path_search.h"
#include "sim/run/run_files.h"
#include "sim/run/run_page.h"
#include "sim/run/body_surfaces.h"
#include "sim/run/contact_depth.h"
#include "sim/search/contact_evaluator.h"
#include "voxel/base/warnings.h"
#include "tests/real_data.h"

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
      "transforms.csv", "views/contact.png", "views/medial.png", "views/superior.png"};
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
  // The still views: the frame size; the contact map hides the moving cube: it differs from the
  // superior view of both bodies.
  for (const char* view : {"views/medial.png", "views/superior.png", "views/contact.png"}) {
    Expected<RgbaImage> image = ReadPng(dir_ / view);
    ASSERT_TRUE(image.ok()) << view << ": " << image.error().ToString();
    EXPECT_EQ(image->width, 160) << view;
    EXPECT_EQ(image->height, 120) << view;
  }
  EXPECT_NE(ReadText(dir_ / "views/contact.png"), ReadText(dir_ / "views/superior.png"));
  ASSERT_EQ(report->views.size(), 3u);
  EXPECT_EQ(report->views[2].first, "views/contact.png");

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
  for (const char* f : {"animation.gif", "animation.mp4", "poster.png", "views/medial.png", "views/superior.png",
                        "views/contact.png", "plots/dofs.svg", "plots/dofs.png",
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
  // Angles to 0.1° and the point to 0.1 mm (people's precision), the direction to 4 decimals.
  for (const char* text : {"(0.6000, 0.0000, 0.8000)", "12.3&deg;", "-36.9&deg;", "0.5&deg;", "41.0&deg;",
                           "4 / 5 / 5", "1234 (246.8 per step)", "9.88 s (1.98 s per step)", "(1.0, 2.0, 3.0)"})
    EXPECT_NE(html.find(text), std::string::npos) << text;
  // The trust panel comes before the animation and the axis.
  const size_t trust = html.find("id=\"trust\""), axis_heading = html.find("Axis of rotation</h2>");
  ASSERT_NE(trust, std::string::npos);
  EXPECT_LT(trust, axis_heading);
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

// The trust panel on a planted run: run.json with the Norm_01 subject's poorly defined axis (15.7°,
// 49.9°, dispersion 60.6°) and two warnings, path.csv with 24 steps ended line_search_stalled and one
// infeasible. The verdicts follow from the thresholds (well defined up to 10°, poorly beyond 20°) and
// the published cadaver ranges (Manter 29–47° / 8–24°, Isman and Inman 20–68° / 4–47°).
TEST_F(RunReportTest, TrustPanelSaysHowMuchToTrustThePlantedRun) {
  const std::string warning_name(WarningName(Warning::kDFloor));
  const auto run_json = [&](double inclination, double deviation, double dispersion) {
    return "{\"totals\": {\"steps\": 25, \"steps_planned\": 25}, \"axis\": {\"direction\": [0, 0, 1], "
           "\"inclination_deg\": " + std::to_string(inclination) + ", \"deviation_deg\": " + std::to_string(deviation) +
           ", \"dispersion_deg\": " + std::to_string(dispersion) + ", \"total_rotation_deg\": 24}, \"warnings\": {\"" +
           warning_name + "\": 2, \"per_step\": [{}, {}]}}";
  };
  PathTable path;
  for (int k = 0; k < 25; ++k) {
    path.step.push_back(k - 12);
    path.stop_reason.push_back(k == 0 ? "infeasible" : "line_search_stalled");
    const double value = k == 0 ? std::nan("") : 1.0;  // every column as ReadPathCsv fills it
    for (std::vector<double>* column : {&path.volume_mm3, &path.D_mm, &path.area_mm2, &path.f, &path.seconds})
      column->push_back(value);
    for (std::vector<double>& dof : path.dof) dof.push_back(value);
    path.iterations.push_back(3);
    path.evaluations.push_back(30);
  }
  Expected<std::vector<TrustItem>> items = RunTrustItems(*scene_, run_json(15.7, 49.9, 60.6), dir_ / "run.json", path);
  ASSERT_TRUE(items.ok()) << items.error().ToString();
  ASSERT_EQ(items->size(), 5u);
  const auto has = [](const TrustItem& item, const std::string& text) {
    return item.detail.find(text) != std::string::npos;
  };
  EXPECT_EQ((*items)[0].level, Trust::kPoor);
  EXPECT_TRUE(has((*items)[0], "60.6&deg;") && has((*items)[0], "poorly defined")) << (*items)[0].detail;
  EXPECT_EQ((*items)[1].level, Trust::kCaution);
  EXPECT_TRUE(has((*items)[1], "0 of 24 feasible steps converged; 24 of 24 ended <code>line_search_stalled</code>"))
      << (*items)[1].detail;
  EXPECT_EQ((*items)[2].level, Trust::kCaution);
  EXPECT_TRUE(has((*items)[2], "24 of 25 steps reached the contact volume")) << (*items)[2].detail;
  EXPECT_EQ((*items)[3].level, Trust::kCaution);
  EXPECT_TRUE(has((*items)[3], "2 &times; ") && has((*items)[3], "in 2 steps")) << (*items)[3].detail;
  // 15.7° lies below both series' inclination ranges (29–47°, 20–68°).
  EXPECT_EQ((*items)[4].level, Trust::kCaution);
  EXPECT_TRUE(has((*items)[4], "Manter 1941 (16 specimens) 42&deg; (29&deg;&ndash;47&deg;) / 16&deg; (8&deg;&ndash;24&deg;): outside"))
      << (*items)[4].detail;
  EXPECT_TRUE(has((*items)[4], "Isman and Inman 1968 (46 specimens) 42&deg; (20&deg;&ndash;68&deg;) / 23&deg; "
                               "(4&deg;&ndash;47&deg;): outside"));
  // The page: the poorly defined axis is not shown in bold (class "weak"), and the panel says so.
  const Present none = [](const std::string&) { return false; };
  Expected<std::string> html = RunIndexHtml(*scene_, dir_, run_json(15.7, 49.9, 60.6), path, none, RunPageMedia{}, 1);
  ASSERT_TRUE(html.ok());
  EXPECT_NE(html->find("<td class=\"weak\">15.7&deg;</td>"), std::string::npos) << *html;
  EXPECT_NE(html->find("60.6&deg; (poorly defined)"), std::string::npos);
  EXPECT_NE(html->find("some results are poorly defined"), std::string::npos);
  // A well-defined axis inside both series' ranges: 42° / 20°, dispersion 5°.
  items = RunTrustItems(*scene_, run_json(42, 20, 5), dir_ / "run.json", path);
  ASSERT_TRUE(items.ok());
  // Well defined, but two_cubes steps a translation (horizontal): the axis only describes the small
  // rotations found on the way, so the verdict stays a caution.
  EXPECT_EQ((*items)[0].level, Trust::kCaution);
  EXPECT_TRUE(has((*items)[0], "well defined") && has((*items)[0], "steps a translation")) << (*items)[0].detail;
  EXPECT_EQ((*items)[4].level, Trust::kGood);
  EXPECT_TRUE(has((*items)[4], "inside its ranges")) << (*items)[4].detail;
  html = RunIndexHtml(*scene_, dir_, run_json(42, 20, 5), path, none, RunPageMedia{}, 1);
  ASSERT_TRUE(html.ok());
  EXPECT_NE(html->find("<td>42.0&deg;</td>"), std::string::npos);
}

// A 25-step run's plots (yaw −12 … 12°, every pose column and joint coordinate varying, full-precision
// numbers) as SVG: each under 100 kB (PLplot's per-panel legends and default ticks made 350–600 kB of
// 16 points), and each holds the six joint coordinates' axis labels with their units.
TEST_F(RunReportTest, PlotsOfATwentyFiveStepRunAreUnder100kB) {
  MotionSpec motion;
  motion.step = Dof::kYaw;
  motion.from = -12 * M_PI / 180;
  motion.to = 12 * M_PI / 180;
  motion.by = M_PI / 180;
  std::vector<StepRecord> steps;
  for (int k = 0; k < 25; ++k) {
    StepRecord s;
    s.step_value = motion.from + k * motion.by;
    s.measures.feasible = true;
    for (int d = 0; d < 6; ++d) s.measures.pose[d] = 0.01 * std::sin(0.3 * k + d) * (d < 3 ? 100 : 1);
    s.measures.pose[5] = s.step_value;
    s.measures.f = 370 + std::sin(0.2 * k) * 12.345678;
    s.measures.area_mm2 = 45.678901 + k;
    s.measures.D_mm = 0.1234567;
    s.stop_reason = StepStop::kConverged;
    steps.push_back(s);
  }
  std::ofstream(dir_ / "path25.csv", std::ios::binary) << PathCsv(motion, JointFrameOf(*scene_), steps);
  Expected<PathTable> table = ReadPathCsv(dir_ / "path25.csv", "run25");
  ASSERT_TRUE(table.ok()) << table.error().ToString();
  const std::vector<PathTable> runs{*table};
  Expected<std::vector<fs::path>> plots =
      WritePathPlots(runs, "yaw (deg)", dir_ / "plots25", PlotFormat::kSvg, 1200, 900, "run25", "f = A/D (mm)");
  ASSERT_TRUE(plots.ok()) << plots.error().ToString();
  ASSERT_EQ(plots->size(), 2u);
  for (const fs::path& svg : *plots) {
    EXPECT_LT(fs::file_size(svg), 100u * 1000) << svg;
    EXPECT_GT(fs::file_size(svg), 5u * 1000) << svg;  // and not empty
  }
  // PLplot's SVG writes every character as an entity: decode the ASCII ones before searching.
  std::string text = ReadText((*plots)[0]);
  const std::regex entity("&#x([0-9a-fA-F]+);");
  std::string decoded;
  auto at = text.cbegin();
  for (std::sregex_iterator it(text.begin(), text.end(), entity), end; it != end; ++it) {
    decoded.append(at, (*it)[0].first);
    decoded += static_cast<char>(std::stoi((*it)[1].str(), nullptr, 16));
    at = (*it)[0].second;
  }
  decoded.append(at, text.cend());
  for (const char* label : kJointCoordinateColumns) {
    std::string name = label;
    const size_t unit = name.rfind('_');
    name = name.substr(0, unit) + " (" + name.substr(unit + 1) + ")";  // "dorsi_plantar (deg)"
    EXPECT_NE(decoded.find(name), std::string::npos) << name;
  }
}

// A frame's caption shows the row's own measures: f, A and D for a Hamilton row; U, the layer's area
// and the approach for a congruence row (which has no f: it used to be captioned "infeasible"); and
// "infeasible" only for a row with neither.
TEST_F(RunReportTest, CaptionShowsTheRowsMeasuresForEitherCriterion) {
  const double nan = std::nan("");
  PathTable path;
  path.step = {0.0, 0.25, 0.5};
  for (std::vector<double>& d : path.dof) d = {0.0, 0.0, 0.0};
  path.volume_mm3 = {2.0, nan, nan};
  path.D_mm = {0.5, nan, nan};
  path.area_mm2 = {1.0, nan, nan};
  path.f = {2.0, nan, nan};
  path.energy_mm4 = {nan, 12.5, nan};
  path.layer_area_mm2 = {nan, 66.75, nan};
  path.approach_mm = {nan, 1.716, nan};
  path.seconds = {0.1, 0.1, 0.1};
  const std::string hamilton = StepCaption(*scene_, 0.0, &path);
  EXPECT_NE(hamilton.find("f 2 mm"), std::string::npos) << hamilton;
  EXPECT_NE(hamilton.find("D 0.50 mm"), std::string::npos) << hamilton;
  const std::string layer = StepCaption(*scene_, 0.25, &path);
  EXPECT_EQ(layer.find("infeasible"), std::string::npos) << layer;
  EXPECT_NE(layer.find("U 12.5 mm4"), std::string::npos) << layer;
  EXPECT_NE(layer.find("A 66.8 mm2"), std::string::npos) << layer;
  EXPECT_NE(layer.find("approach 1.72 mm"), std::string::npos) << layer;
  EXPECT_NE(StepCaption(*scene_, 0.5, &path).find("infeasible"), std::string::npos);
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

// The still views carry the triad: the report's medial view shows the superior arrow's colour
// straight above the triad's centre and the medial direction (towards the viewer) as a dot on it.
TEST_F(RunReportTest, StillViewsCarryTheAnatomicalTriad) {
  Expected<RunReport> report = WriteRunReport(*scene_, dir_, SmallOptions());
  ASSERT_TRUE(report.ok()) << report.error().ToString();
  const TriadPlacement at = TriadPlacementFor(160, 120);
  const auto is = [](const uint8_t* p, int k) {
    return p[0] == kTriadRgb[k][0] && p[1] == kTriadRgb[k][1] && p[2] == kTriadRgb[k][2];
  };
  Expected<RgbaImage> medial = ReadPng(dir_ / "views/medial.png");
  ASSERT_TRUE(medial.ok()) << medial.error().ToString();
  EXPECT_TRUE(is(medial->Pixel(at.centre_x, at.centre_y - at.length_px / 2), 0));  // S up
  EXPECT_TRUE(is(medial->Pixel(at.centre_x, at.centre_y), 2));                     // M towards the viewer
  Expected<RgbaImage> superior = ReadPng(dir_ / "views/superior.png");
  ASSERT_TRUE(superior.ok()) << superior.error().ToString();
  EXPECT_TRUE(is(superior->Pixel(at.centre_x, at.centre_y - at.length_px / 2), 1));  // A up
  EXPECT_TRUE(is(superior->Pixel(at.centre_x, at.centre_y), 0));                     // S towards the viewer
}

// A closed cube [-1, 1]³ as an OBJ file, each face split into n×n quads, welded (shared edges share
// vertices), counter-clockwise from outside: 12·n² triangles.
void WriteCubeObj(const fs::path& file, int n) {
  std::map<std::array<int, 3>, int> index;  // lattice coordinates (0..n) → 1-based OBJ index
  std::ostringstream v, f;
  const auto id = [&](std::array<int, 3> q) {
    auto [it, added] = index.emplace(q, static_cast<int>(index.size()) + 1);
    if (added) v << "v " << (2.0 * q[0] / n - 1) << " " << (2.0 * q[1] / n - 1) << " " << (2.0 * q[2] / n - 1) << "\n";
    return it->second;
  };
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side) {
      int u = (a + 1) % 3, w = (a + 2) % 3;  // e_u × e_w = e_a
      if (side == 0) std::swap(u, w);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const auto at = [&](int di, int dj) {
            std::array<int, 3> q{};
            q[a] = side ? n : 0;
            q[u] = i + di;
            q[w] = j + dj;
            return id(q);
          };
          f << "f " << at(0, 0) << " " << at(1, 0) << " " << at(1, 1) << "\n";
          f << "f " << at(0, 0) << " " << at(1, 1) << " " << at(0, 1) << "\n";
        }
    }
  std::ofstream(file) << v.str() << f.str();
}

// A scene whose bodies come from a mesh file is drawn with the file's triangles (the renderer is
// given 2·12·n² of them, not the voxel surfaces'), its contact patch carried over to the mesh; with
// source_meshes off, or for shape bodies, the display surfaces are drawn as before.
TEST(RunReportMeshes, MeshBodiesAreDrawnFromTheirFiles) {
  const fs::path dir = fs::temp_directory_path() / ("jointsynth_report_meshes_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int n = 4;
  WriteCubeObj(dir / "cube.obj", n);
  std::string toml = ReadText(fs::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "two_cubes.toml");
  for (size_t at; (at = toml.find("shape = { box = [2, 2, 2] }\ncenter_mm = [0.0, 0.0, 0.0]")) != std::string::npos;)
    toml.replace(at, std::string("shape = { box = [2, 2, 2] }\ncenter_mm = [0.0, 0.0, 0.0]").size(), "mesh = { file = \"cube.obj\" }");
  ASSERT_EQ(toml.find("shape"), std::string::npos);
  std::ofstream(dir / "cubes.toml") << toml;
  Expected<Scene> meshes = LoadScene(dir / "cubes.toml");
  ASSERT_TRUE(meshes.ok()) << meshes.error().ToString();
  ASSERT_EQ(meshes->fixed_surface_W.triangles.size(), size_t(12 * n * n));
  Expected<Scene> shapes = LoadScene(fs::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "two_cubes.toml");
  ASSERT_TRUE(shapes.ok()) << shapes.error().ToString();

  // The moving cube 1.8 mm above the fixed one (its zero pose coincides with it): 0.2 mm overlap.
  PathFrame frame;
  frame.motion_W = Eigen::Translation3d(0, 1.8, 0);
  FrameRenderOptions options;
  options.width = 160;
  options.height = 120;
  options.msaa = 0;
  const auto render = [&](const Scene& scene, const FrameRenderOptions& o, RgbaImage* image) {
    Expected<FrameRenderStats> stats = RenderPathFrames(scene, std::span<const PathFrame>(&frame, 1), o,
                                                        [&](size_t, const RgbaImage& im) -> Expected<bool> {
                                                          *image = im;
                                                          return true;
                                                        });
    EXPECT_TRUE(stats.ok()) << stats.error().ToString();
    return stats.ok() ? *stats : FrameRenderStats{};
  };
  RgbaImage from_mesh, from_voxels, from_shape;
  const FrameRenderStats mesh_stats = render(*meshes, options, &from_mesh);
  EXPECT_EQ(mesh_stats.triangles, 2 * 12 * n * n);
  EXPECT_TRUE(mesh_stats.fixed_mesh && mesh_stats.moving_mesh);
  FrameRenderOptions voxel_options = options;
  voxel_options.source_meshes = false;
  const FrameRenderStats voxel_stats = render(*meshes, voxel_options, &from_voxels);
  const BodySurfaces display(meshes->fixed, meshes->moving, ThesisAreaOptions(meshes->spec), false);
  EXPECT_EQ(voxel_stats.triangles, static_cast<int64_t>(display.fixed_G().triangles.size() + display.moving_G().triangles.size()));
  EXPECT_NE(voxel_stats.triangles, mesh_stats.triangles);
  EXPECT_FALSE(voxel_stats.fixed_mesh || voxel_stats.moving_mesh);
  EXPECT_NE(from_mesh.rgba, from_voxels.rgba);
  const FrameRenderStats shape_stats = render(*shapes, options, &from_shape);
  EXPECT_FALSE(shape_stats.fixed_mesh || shape_stats.moving_mesh);
  const BodySurfaces shape_display(shapes->fixed, shapes->moving, ThesisAreaOptions(shapes->spec), false);
  EXPECT_EQ(shape_stats.triangles,
            static_cast<int64_t>(shape_display.fixed_G().triangles.size() + shape_display.moving_G().triangles.size()));

  // The contact map of the mesh cubes: the fixed cube's top face from above, coloured by how deep it
  // lies inside the moving cube. The faces overlap by 0.2 mm, so the largest depth is 0.2 mm (the
  // meshes are exact) and the face is drawn in the heat scale's warm colours, the bar beside it.
  FrameRenderOptions map = options;
  map.view = "superior";
  map.contact_map = true;
  RgbaImage contact;
  const FrameRenderStats map_stats = render(*meshes, map, &contact);
  EXPECT_NEAR(map_stats.max_depth_mm, 0.2, 1e-7);  // a float
  EXPECT_EQ(map_stats.depth_quantity, "penetration");
  int warm = 0;
  for (int y = 0; y < contact.height; ++y)
    for (int x = 0; x < ColourBarPlacementFor(contact.width, contact.height).x0 - 40; ++x) {
      const uint8_t* p = contact.Pixel(x, y);
      if (p[0] > p[1] + 40 && p[0] > p[2] + 20) ++warm;
    }
  EXPECT_GT(warm, contact.width * contact.height / 10);
  fs::remove_all(dir);
}

// The contact map of a congruence path on real bones, on two render threads: the calcaneus coloured by
// the cartilage layer's compression, one scale over the frames, the talus pressed 0.03 mm further along
// the load at each frame.
TEST(RealContactMap, CongruenceLayerCompressionOnNorm01OnTwoThreads) {
  JOINTSYNTH_REQUIRE_DATA();
  SceneLoadOptions load;
  load.data_dir = jointsynth::testing::RealDataDir();
  Expected<Scene> scene = LoadScene(fs::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "real" / "jma_norm01.toml", load, 2);
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  ASSERT_TRUE(scene->congruence);
  const Eigen::Vector3d d_W = scene->congruence->load_direction_W;
  std::vector<PathFrame> frames;
  for (int k = 0; k < 24; ++k) {
    PathFrame f;
    f.motion_W = Eigen::Translation3d(0.03 * k * d_W) * Eigen::Isometry3d::Identity();
    f.caption = "frame " + std::to_string(k);
    frames.push_back(f);
  }
  FrameRenderOptions options;
  options.width = 480;
  options.height = 360;
  options.view = "superior";
  options.threads = 2;
  options.contact_map = true;
  std::vector<RgbaImage> images;
  Expected<FrameRenderStats> stats = RenderPathFrames(*scene, frames, options, [&](size_t, const RgbaImage& image) -> Expected<bool> {
    images.push_back(image);
    return true;
  });
  ASSERT_TRUE(stats.ok()) << stats.error().ToString();
  ASSERT_EQ(images.size(), frames.size());
  EXPECT_EQ(stats->depth_quantity, "compression");
  // The layer fills the scanned joint space, so at the scanned pose it is just touched everywhere
  // (compression 0). After the last frame's 0.69 mm along the load a sample's distance has fallen by at
  // most 0.69 mm (a distance closes no faster than the body moves), and by nearly that where the facets
  // face the load (the load is their mean normal).
  EXPECT_GT(stats->max_depth_mm, 0.5);
  EXPECT_LT(stats->max_depth_mm, 0.8);
  // The last frame is the most compressed: more of its pixels are warm than the first's.
  const auto warm = [](const RgbaImage& im) {
    int n = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < ColourBarPlacementFor(im.width, im.height).x0 - 30; ++x) {
        const uint8_t* p = im.Pixel(x, y);
        if (p[0] > p[1] + 60 && p[0] > p[2] + 40) ++n;
      }
    return n;
  };
  EXPECT_GT(warm(images.back()), warm(images.front()));
}

}  // namespace
}  // namespace jointsynth
