// Tests for bridge/render/plot.h: the SVG parses as XML and holds one polyline per DOF (per run) with one
// point per step; infeasible steps break the line; PNG output decodes; path.csv parsing and its
// errors.
#include "bridge/render/plot.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>

#include "bridge/render/video_writer.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

// A minimal XML reader for the tests: checks that tags nest and close, collects every element's
// attributes, and the text content with numeric character references decoded (ASCII only).
struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attributes;
};
struct XmlDocument {
  bool ok = false;
  std::string error;
  std::vector<XmlElement> elements;
  std::string text;
};

XmlDocument ParseXml(const std::string& s) {
  XmlDocument doc;
  std::vector<std::string> stack;
  size_t i = 0;
  const auto fail = [&](const std::string& why) {
    doc.error = why + " at offset " + std::to_string(i);
    return doc;
  };
  bool seen_root = false;
  while (i < s.size()) {
    if (s[i] != '<') {
      const size_t next = s.find('<', i);
      std::string chunk = s.substr(i, next == std::string::npos ? std::string::npos : next - i);
      for (size_t k = 0; k < chunk.size(); ++k) {
        if (chunk.compare(k, 3, "&#x") == 0) {
          const size_t semi = chunk.find(';', k);
          if (semi == std::string::npos) return fail("unterminated character reference");
          doc.text += static_cast<char>(std::stoi(chunk.substr(k + 3, semi - k - 3), nullptr, 16));
          k = semi;
        } else {
          doc.text += chunk[k];
        }
      }
      if (next == std::string::npos) break;
      i = next;
      continue;
    }
    if (s.compare(i, 4, "<!--") == 0) {
      const size_t end = s.find("-->", i);
      if (end == std::string::npos) return fail("unterminated comment");
      i = end + 3;
      continue;
    }
    if (s.compare(i, 2, "<?") == 0 || s.compare(i, 2, "<!") == 0) {
      const size_t end = s.find('>', i);
      if (end == std::string::npos) return fail("unterminated declaration");
      i = end + 1;
      continue;
    }
    if (s.compare(i, 2, "</") == 0) {
      const size_t end = s.find('>', i);
      if (end == std::string::npos) return fail("unterminated end tag");
      std::string name = s.substr(i + 2, end - i - 2);
      while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
      if (stack.empty() || stack.back() != name) return fail("mismatched </" + name + ">");
      stack.pop_back();
      i = end + 1;
      continue;
    }
    // Start tag.
    ++i;
    XmlElement e;
    while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i])) && s[i] != '>' && s[i] != '/') e.name += s[i++];
    if (e.name.empty()) return fail("empty tag name");
    if (stack.empty() && seen_root) return fail("second root element");
    seen_root = true;
    bool self_closing = false;
    for (;;) {
      while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      if (i >= s.size()) return fail("unterminated tag");
      if (s[i] == '>') {
        ++i;
        break;
      }
      if (s.compare(i, 2, "/>") == 0) {
        i += 2;
        self_closing = true;
        break;
      }
      std::string key;
      while (i < s.size() && s[i] != '=' && !std::isspace(static_cast<unsigned char>(s[i]))) key += s[i++];
      while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      if (i >= s.size() || s[i] != '=') return fail("attribute without value: " + key);
      ++i;
      while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      if (i >= s.size() || (s[i] != '"' && s[i] != '\'')) return fail("unquoted attribute " + key);
      const char q = s[i++];
      const size_t end = s.find(q, i);
      if (end == std::string::npos) return fail("unterminated attribute " + key);
      if (e.attributes.count(key)) return fail("duplicate attribute " + key);
      e.attributes[key] = s.substr(i, end - i);
      i = end + 1;
    }
    if (!self_closing) stack.push_back(e.name);
    doc.elements.push_back(std::move(e));
  }
  if (!stack.empty()) return fail("unclosed <" + stack.back() + ">");
  if (!seen_root) return fail("no root element");
  doc.ok = true;
  return doc;
}

// Point counts of the polylines drawn in `stroke`, in document order.
std::vector<int> PolylinePoints(const XmlDocument& doc, const std::string& stroke) {
  std::vector<int> out;
  for (const XmlElement& e : doc.elements) {
    if (e.name != "polyline") continue;
    const auto st = e.attributes.find("stroke");
    if (st == e.attributes.end() || st->second != stroke) continue;
    std::istringstream ss(e.attributes.at("points"));
    std::string pair;
    int n = 0;
    while (ss >> pair) n += pair.find(',') != std::string::npos;
    out.push_back(n);
  }
  return out;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

PathTable MakeRun(const std::string& name, int n, int infeasible_row = -1) {
  PathTable t;
  t.name = name;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < n; ++i) {
    const double s = -10 + 2.5 * i;
    t.step.push_back(s);
    for (int k = 0; k < 6; ++k) t.dof[k].push_back(std::sin(0.3 * i + k) * (k < 3 ? 2.0 : 5.0));
    const bool bad = i == infeasible_row;
    t.volume_mm3.push_back(bad ? nan : 20);
    t.D_mm.push_back(bad ? nan : 0.5 + 0.01 * i);
    t.area_mm2.push_back(bad ? nan : 30 + i);
    t.f.push_back(bad ? nan : (30 + i) / (0.5 + 0.01 * i));
    t.iterations.push_back(3);
    t.evaluations.push_back(40);
    t.stop_reason.push_back(bad ? "infeasible" : "converged");
    t.seconds.push_back(0.1);
  }
  return t;
}

class PlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("jointsynth_plot_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

constexpr const char* kFirstColour = "#1F77B4";   // palette entry 0
constexpr const char* kSecondColour = "#FF7F0E";  // palette entry 1

TEST_F(PlotTest, DofSvgHasOneSeriesPerDofWithOnePointPerStep) {
  const PathTable run = MakeRun("a", 9);
  const std::vector<PlotPanel> panels = PathDofPanels(std::span(&run, 1), "roll (deg)");
  ASSERT_EQ(panels.size(), 6u);
  Expected<fs::path> out = WritePlot(dir_ / "dofs.svg", panels);
  ASSERT_TRUE(out.ok()) << out.error().ToString();
  const XmlDocument doc = ParseXml(ReadAll(dir_ / "dofs.svg"));
  ASSERT_TRUE(doc.ok) << doc.error;
  EXPECT_EQ(doc.elements.front().name, "svg");
  EXPECT_EQ(PolylinePoints(doc, kFirstColour), std::vector<int>(6, 9));
  for (const char* label : {"roll (deg)", "x (mm)", "y (mm)", "z (mm)", "pitch (deg)", "yaw (deg)"})
    EXPECT_NE(doc.text.find(label), std::string::npos) << label;
  // Only the plot remains in the folder (the temporary was renamed).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(PlotTest, OverlayOfTwoRunsHasBothSeriesInEveryPanel) {
  const PathTable runs[2] = {MakeRun("run_a", 9), MakeRun("run_b", 5)};
  ASSERT_TRUE(WritePlot(dir_ / "dofs.svg", PathDofPanels(runs, "roll (deg)")).ok());
  const XmlDocument doc = ParseXml(ReadAll(dir_ / "dofs.svg"));
  ASSERT_TRUE(doc.ok) << doc.error;
  std::vector<int> first = PolylinePoints(doc, kFirstColour), second = PolylinePoints(doc, kSecondColour);
  // The legend (first panel) adds one 2-point sample line per run.
  EXPECT_EQ(std::count(first.begin(), first.end(), 9), 6);
  EXPECT_EQ(std::count(second.begin(), second.end(), 5), 6);
  EXPECT_EQ(first.size() + second.size(), 12u + 2u);
  EXPECT_NE(doc.text.find("run_a"), std::string::npos);
  EXPECT_NE(doc.text.find("run_b"), std::string::npos);
}

TEST_F(PlotTest, MeasuresBreakAtAnInfeasibleStep) {
  const PathTable run = MakeRun("a", 9, /*infeasible_row=*/4);
  const std::vector<PlotPanel> panels = PathMeasurePanels(std::span(&run, 1), "roll (deg)");
  ASSERT_EQ(panels.size(), 3u);
  EXPECT_EQ(panels[1].y_label, "A (mm#u2#d)");
  EXPECT_EQ(panels[2].y_label, "D (mm)");
  ASSERT_TRUE(WritePlot(dir_ / "measures.svg", panels).ok());
  const XmlDocument doc = ParseXml(ReadAll(dir_ / "measures.svg"));
  ASSERT_TRUE(doc.ok) << doc.error;
  EXPECT_EQ(PolylinePoints(doc, kFirstColour), std::vector<int>(6, 4));  // f, A, D: 4 + 4 points each
}

TEST_F(PlotTest, PngThroughCairoDecodesAtTheRequestedSize) {
  const PathTable run = MakeRun("a", 9);
  PlotOptions o;
  o.format = PlotFormat::kPng;
  o.width_px = 640;
  o.height_px = 480;
  Expected<fs::path> out = WritePlot(dir_ / "measures.png", PathMeasurePanels(std::span(&run, 1), "step (mm)"), o);
  ASSERT_TRUE(out.ok()) << out.error().ToString();
  Expected<RgbaImage> img = ReadPng(dir_ / "measures.png");
  ASSERT_TRUE(img.ok()) << img.error().ToString();
  EXPECT_EQ(img->width, 640);
  EXPECT_EQ(img->height, 480);
  int64_t series = 0, white = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const uint8_t* p = img->Pixel(x, y);
      series += std::abs(p[0] - 31) < 20 && std::abs(p[1] - 119) < 20 && std::abs(p[2] - 180) < 20;
      white += p[0] == 255 && p[1] == 255 && p[2] == 255;
    }
  EXPECT_GT(series, 300);  // three curves 2 px wide
  EXPECT_GT(white, 640 * 480 / 2);
}

// A 4 × 3 heat map as PNG: the cell centres (computed here from the data area's frame, found in the
// image as the first two long dark vertical lines and the long dark horizontal lines between them, and
// the cells centred on the values) show the colour map's ends for the lowest and the highest value,
// and a NaN cell stays white; the SVG carries the labels.
TEST_F(PlotTest, HeatMapCellsShowTheColourMapAndBlankNaN) {
  HeatMapPanel p;
  p.title = "f";
  p.x_label = "yaw (deg)";
  p.y_label = "roll (deg)";
  p.z_label = "f (mm)";
  p.x = {-3, -1, 1, 3};
  p.y = {10, 5, 0};  // descending
  p.z.assign(12, 5.0);
  p.z[0 * 3 + 0] = 0.0;                                       // (−3, 10): the lowest
  p.z[3 * 3 + 2] = 10.0;                                      // (3, 0): the highest
  p.z[1 * 3 + 1] = std::numeric_limits<double>::quiet_NaN();  // (−1, 5): blank
  p.markers.push_back({0.0, 2.5, "scan"});
  PlotOptions o;
  o.format = PlotFormat::kPng;
  o.width_px = 800;
  o.height_px = 600;
  ASSERT_TRUE(WriteHeatMaps(dir_ / "f.png", std::span(&p, 1), o).ok());
  Expected<RgbaImage> img = ReadPng(dir_ / "f.png");
  ASSERT_TRUE(img.ok()) << img.error().ToString();
  // The frame: dark pixels (every channel below 60; the colour map's dark end, 68,1,84, is not) in
  // more than 40 % of a column or of a row between the frame's sides.
  const auto dark = [&](int x, int y) {
    const uint8_t* q = img->Pixel(x, y);
    return q[0] < 60 && q[1] < 60 && q[2] < 60;
  };
  std::vector<int> columns, rows;
  for (int x = 0; x < 800; ++x) {
    int n = 0;
    for (int y = 0; y < 600; ++y) n += dark(x, y);
    if (n > 0.4 * 600 && (columns.empty() || x > columns.back() + 50)) columns.push_back(x);
  }
  ASSERT_GE(columns.size(), 2u);
  const int x0 = columns[0], x1 = columns[1];
  for (int y = 0; y < 600; ++y) {
    int n = 0;
    for (int x = x0; x <= x1; ++x) n += dark(x, y);
    if (n > 0.9 * (x1 - x0) && (rows.empty() || y > rows.back() + 50)) rows.push_back(y);
  }
  ASSERT_GE(rows.size(), 2u);
  const int y0 = rows[0], y1 = rows[1];
  const auto pixel = [&](double x, double y) {
    const double u = (x - -4.0) / 8.0, v = (y - -2.5) / 15.0;  // cell span: half a cell beyond the ends
    const int px = static_cast<int>(x0 + (x1 - x0) * u), py = static_cast<int>(y1 - (y1 - y0) * v);
    const uint8_t* q = img->Pixel(px, py);
    return std::array<int, 3>{q[0], q[1], q[2]};
  };
  const auto near = [](std::array<int, 3> c, int r, int g, int b) {
    return std::abs(c[0] - r) < 25 && std::abs(c[1] - g) < 25 && std::abs(c[2] - b) < 25;
  };
  const auto text = [](std::array<int, 3> c) {
    return std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]);
  };
  EXPECT_TRUE(near(pixel(-3, 10), 68, 1, 84)) << "lowest value: the dark end, got " << text(pixel(-3, 10));
  EXPECT_TRUE(near(pixel(3, 0), 253, 231, 37)) << "highest value: the yellow end, got " << text(pixel(3, 0));
  EXPECT_TRUE(near(pixel(-1, 5), 255, 255, 255)) << "NaN: blank, got " << text(pixel(-1, 5));
  EXPECT_FALSE(near(pixel(1, 5), 255, 255, 255)) << "a finite cell is coloured";
  if (HasFailure()) fs::copy_file(dir_ / "f.png", fs::temp_directory_path() / "jointsynth_heat_map_failed.png",
                                  fs::copy_options::overwrite_existing);
  ASSERT_TRUE(WriteHeatMaps(dir_ / "f.svg", std::span(&p, 1)).ok());
  const XmlDocument doc = ParseXml(ReadAll(dir_ / "f.svg"));
  ASSERT_TRUE(doc.ok) << doc.error;
  for (const char* label : {"yaw (deg)", "roll (deg)", "f (mm)", "scan"})
    EXPECT_NE(doc.text.find(label), std::string::npos) << label;
  HeatMapPanel bad = p;
  bad.z.pop_back();
  EXPECT_EQ(WriteHeatMaps(dir_ / "x.svg", std::span(&bad, 1)).error().field, "heat_map");
  bad = p;
  bad.x = {0, 1, 3, 4};
  EXPECT_EQ(WriteHeatMaps(dir_ / "x.svg", std::span(&bad, 1)).error().field, "heat_map");
}

TEST_F(PlotTest, BadInputsAreErrors) {
  PlotPanel p;
  p.series.push_back({"bad", {1, 2, 3}, {1, 2}});
  Expected<fs::path> r = WritePlot(dir_ / "x.svg", std::span(&p, 1));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "series");
  p.series[0].y.push_back(3);
  EXPECT_EQ(WritePlot(dir_ / "x.svg", std::span(&p, 1), PlotOptions{PlotFormat::kSvg, 10, 10, 0, ""}).error().field,
            "size");
  Expected<fs::path> nofolder = WritePlot(dir_ / "missing" / "x.svg", std::span(&p, 1));
  ASSERT_FALSE(nofolder.ok());
  EXPECT_NE(nofolder.error().file.find("x.svg"), std::string::npos);
  EXPECT_EQ(ParsePlotFormat("pdf").error().field, "format");
}

void WriteText(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

constexpr const char* kHeader =
    "step,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,volume_mm3,D_mm,area_mm2,f,iterations,evaluations,stop_reason,"
    "seconds\n";

TEST_F(PlotTest, ReadPathCsvReadsFeasibleAndInfeasibleRows) {
  WriteText(dir_ / "path.csv", std::string(kHeader) +
                                   "-10,0.1,3.2,-0.05,-10,0.5,1.25,20.0,0.52,31.5,60.58,4,52,converged,0.12\n"
                                   "-7.5,0.2,3.4,0.0,-7.5,0.4,1.0,,,,,7,90,infeasible,0.30\n");
  Expected<PathTable> t = ReadPathCsv(dir_ / "path.csv", "run");
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  ASSERT_EQ(t->rows(), 2u);
  EXPECT_EQ(t->name, "run");
  EXPECT_EQ(t->step[1], -7.5);
  EXPECT_EQ(t->dof[1][0], 3.2);
  EXPECT_EQ(t->dof[5][0], 1.25);
  EXPECT_EQ(t->f[0], 60.58);
  EXPECT_TRUE(std::isnan(t->f[1]));
  EXPECT_TRUE(std::isnan(t->area_mm2[1]));
  EXPECT_EQ(t->stop_reason[1], "infeasible");
  EXPECT_EQ(t->evaluations[1], 90);
}

TEST_F(PlotTest, ReadPathCsvIgnoresLaterColumns) {
  WriteText(dir_ / "path.csv", std::string(kHeader).insert(std::string(kHeader).size() - 1, ",decision") +
                                   "0,0,0,0,0,0,0,1,2,3,4,1,1,converged,0,warm_start\n");
  Expected<PathTable> t = ReadPathCsv(dir_ / "path.csv");
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  EXPECT_EQ(t->f[0], 4);
  WriteText(dir_ / "short.csv", std::string(kHeader).insert(std::string(kHeader).size() - 1, ",decision") +
                                    "0,0,0,0,0,0,0,1,2,3,4,1,1,converged,0\n");
  EXPECT_EQ(ReadPathCsv(dir_ / "short.csv").error().line, 2);
}

TEST_F(PlotTest, ReadPathCsvErrorsNameTheLineAndColumn) {
  WriteText(dir_ / "a.csv", "step,x\n1,2\n");
  Expected<PathTable> a = ReadPathCsv(dir_ / "a.csv");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().line, 1);
  EXPECT_NE(a.error().message.find("header"), std::string::npos);
  WriteText(dir_ / "b.csv", std::string(kHeader) + "0,0,0,0,0,0,0,1,1,1,1,1,1,converged,0\n"
                                                   "1,0,0,zero,0,0,0,1,1,1,1,1,1,converged,0\n");
  Expected<PathTable> b = ReadPathCsv(dir_ / "b.csv");
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().line, 3);
  EXPECT_EQ(b.error().field, "z_mm");
  EXPECT_NE(b.error().ToString().find("b.csv:3: z_mm:"), std::string::npos);
  WriteText(dir_ / "c.csv", std::string(kHeader) + "0,0,0\n");
  EXPECT_EQ(ReadPathCsv(dir_ / "c.csv").error().line, 2);
  WriteText(dir_ / "d.csv", std::string(kHeader) + "0,0,0,0,0,0,0,,1,1,1,1,1,converged,0\n");
  EXPECT_EQ(ReadPathCsv(dir_ / "d.csv").error().field, "volume_mm3");  // empty only when infeasible
  WriteText(dir_ / "e.csv", kHeader);
  EXPECT_FALSE(ReadPathCsv(dir_ / "e.csv").ok());
  EXPECT_FALSE(ReadPathCsv(dir_ / "missing.csv").ok());
}

}  // namespace
}  // namespace jointsynth
