// PLplot line plots and the path.csv reader. See plot.h.
#include "bridge/render/plot.h"

#include <plplot.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <optional>
#include <limits>
#include <mutex>
#include <sstream>

#include "bridge/render/plot_draw.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/input_file.h"

namespace jointsynth {
namespace {

std::mutex& PlplotMutex() {
  static std::mutex m;
  return m;
}

// Series colours (cmap0 entries 2…), a fixed colour-blind-friendly palette (Tableau 10); then the
// grid's grey and the heat maps' category colours.
constexpr int kPalette[][3] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},   {148, 103, 189},
                               {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
static_assert(sizeof kPalette / sizeof kPalette[0] == plot_draw::kPaletteSize);
constexpr int kCategoryColours[][3] = {{224, 224, 224}, {158, 202, 225}, {33, 113, 181}, {8, 48, 107}};
constexpr int kMaxCategories = 4;

std::string* g_abort_message = nullptr;  // guarded by PlplotMutex
void OnPlplotAbort(const char* message) {
  if (g_abort_message && g_abort_message->empty()) *g_abort_message = message ? message : "unknown PLplot error";
}

bool DeviceAvailable(const char* name) {
  // plgDevs fills caller-owned arrays; *n is their capacity on entry and the count on return.
  constexpr int kCapacity = 256;
  std::vector<const char*> menu(kCapacity), devices(kCapacity);
  const char** menu_p = menu.data();
  const char** devices_p = devices.data();
  int n = kCapacity;
  plgDevs(&menu_p, &devices_p, &n);
  for (int i = 0; i < n && i < kCapacity; ++i)
    if (devices[i] && std::string(devices[i]) == name) return true;
  return false;
}

// PLplot treats '#' as its escape character.
std::string EscapeText(const std::string& s) {
  std::string out;
  for (char c : s) {
    out += c;
    if (c == '#') out += '#';
  }
  return out;
}

Error CsvError(const std::filesystem::path& file, int line, const std::string& field, const std::string& message) {
  return Error{file.string(), line, field, message};
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

std::string EscapePlotText(const std::string& text) { return EscapeText(text); }

Expected<PlotFormat> ParsePlotFormat(std::string_view name) {
  if (name == "svg") return PlotFormat::kSvg;
  if (name == "png") return PlotFormat::kPng;
  return Error{"", 0, "format", "unknown plot format '" + std::string(name) + "'; expected svg or png"};
}

namespace {

// Opens a PLplot stream on `path` (through a temporary), calls draw() to draw the page (one subpage)
// and commits the file. Serialised on the PLplot mutex.
Expected<std::filesystem::path> WritePage(const std::filesystem::path& path, const PlotOptions& options,
                                          const std::function<void()>& draw) {
  const char* device = options.format == PlotFormat::kSvg ? "svg" : "pngcairo";
  // PLplot's drivers neither report a failed write (a full disk leaves an SVG cut mid-element, a
  // 0-byte PNG) nor survive an unopenable file (they exit the process): they draw into a file in
  // memory, and WriteFileAtomic then puts it beside `path` with every write checked and renames it.
  Expected<MemoryFile> memory = MemoryFile::Create(path);
  if (!memory.ok()) return memory.error();

  std::string abort_message;
  {
    std::lock_guard lock(PlplotMutex());
    if (!DeviceAvailable(device)) {
      return Error{path.string(), 0, "", std::string("PLplot has no '") + device +
                                             "' driver (install libplplot-dev and plplot-driver-cairo)"};
    }
    g_abort_message = &abort_message;
    plsabort(OnPlplotAbort);
    PLINT previous = 0, stream = 0;
    plgstrm(&previous);
    plmkstrm(&stream);
    plsdev(device);
    plsfnam(memory->path().c_str());
    plspage(0, 0, options.width_px, options.height_px, 0, 0);
    plscolbg(255, 255, 255);
    plscmap0n(plot_draw::kGridColour + 1 + kMaxCategories);
    plscol0(0, 255, 255, 255);
    plscol0(1, 0, 0, 0);
    for (int k = 0; k < plot_draw::kPaletteSize; ++k)
      plscol0(plot_draw::kFirstSeriesColour + k, kPalette[k][0], kPalette[k][1], kPalette[k][2]);
    plscol0(plot_draw::kGridColour, 215, 215, 215);
    for (int c = 0; c < kMaxCategories; ++c)
      plscol0(plot_draw::kGridColour + 1 + c, kCategoryColours[c][0], kCategoryColours[c][1], kCategoryColours[c][2]);
    plssub(1, 1);
    plinit();
    plfontld(1);
    draw();
    plend1();
    plsstrm(previous);
    plsabort(nullptr);
    g_abort_message = nullptr;
  }
  if (!abort_message.empty()) return Error{path.string(), 0, "", "PLplot: " + abort_message};
  Expected<std::string> bytes = memory->Contents();
  if (!bytes.ok()) return bytes.error();
  if (bytes->empty()) return Error{path.string(), 0, "", "PLplot wrote nothing"};
  Expected<bool> written = WriteFileAtomic(path, *bytes);
  if (!written.ok()) return written.error();
  return path;
}

std::optional<Error> CheckSize(const PlotOptions& options) {
  if (options.width_px < 100 || options.height_px < 100 || options.width_px > 8000 || options.height_px > 8000)
    return Error{"", 0, "size", "expected a plot size within 100..8000 × 100..8000, got " +
                                    std::to_string(options.width_px) + "x" + std::to_string(options.height_px)};
  return std::nullopt;
}

}  // namespace

Expected<std::filesystem::path> WritePlot(const std::filesystem::path& path, std::span<const PlotPanel> panels,
                                          const PlotOptions& options) {
  JOINTSYNTH_DEMAND(!panels.empty());
  if (std::optional<Error> e = CheckSize(options)) return *e;
  for (const PlotPanel& p : panels)
    for (const PlotSeries& s : p.series)
      if (s.x.size() != s.y.size())
        return Error{"", 0, "series", "series '" + s.label + "' of panel '" + p.title + "' has " +
                                          std::to_string(s.x.size()) + " x values and " +
                                          std::to_string(s.y.size()) + " y values"};
  return WritePage(path, options, [&] { plot_draw::DrawLinePage(panels, options); });
}

Expected<std::filesystem::path> WriteHeatMaps(const std::filesystem::path& path,
                                              std::span<const HeatMapPanel> panels, const PlotOptions& options) {
  JOINTSYNTH_DEMAND(!panels.empty());
  if (std::optional<Error> e = CheckSize(options)) return *e;
  const auto even = [](const std::vector<double>& v) {
    if (v.empty()) return false;
    for (double x : v)
      if (!std::isfinite(x)) return false;
    if (v.size() < 2) return true;
    const double d = (v.back() - v.front()) / (v.size() - 1);
    if (d == 0) return false;
    for (size_t k = 0; k < v.size(); ++k)
      if (std::abs(v[k] - (v.front() + k * d)) > 1e-6 * std::abs(d)) return false;
    return true;
  };
  for (const HeatMapPanel& p : panels) {
    if (!even(p.x) || !even(p.y))
      return Error{"", 0, "heat_map", "panel '" + p.title + "': x and y must be non-empty and evenly spaced"};
    if (p.z.size() != p.x.size() * p.y.size())
      return Error{"", 0, "heat_map", "panel '" + p.title + "' has " + std::to_string(p.z.size()) +
                                          " values for a " + std::to_string(p.x.size()) + " × " +
                                          std::to_string(p.y.size()) + " grid"};
    if (p.dots_x.size() != p.dots_y.size())
      return Error{"", 0, "heat_map", "panel '" + p.title + "': dots_x and dots_y differ in length"};
    if (p.categories.size() > static_cast<size_t>(kMaxCategories))
      return Error{"", 0, "heat_map", "panel '" + p.title + "': more than " + std::to_string(kMaxCategories) + " categories"};
  }
  return WritePage(path, options, [&] {
    // A perceptually ordered colour map (viridis, 5 control points) for cmap1.
    static const PLFLT pos[] = {0.0, 0.25, 0.5, 0.75, 1.0};
    static const PLFLT r[] = {0.267, 0.231, 0.129, 0.369, 0.993};
    static const PLFLT g[] = {0.005, 0.322, 0.569, 0.788, 0.906};
    static const PLFLT b[] = {0.329, 0.546, 0.553, 0.383, 0.144};
    plscmap1n(256);
    plscmap1l(1, 5, pos, r, g, b, nullptr);
    plot_draw::DrawHeatPage(panels, options);
  });
}

const std::vector<double>* PathTable::Column(std::string_view column) const {
  const auto it = columns.find(column);
  return it == columns.end() ? nullptr : &it->second;
}

Expected<PathTable> ReadPathCsv(const std::filesystem::path& file, std::string name) {
  if (std::string problem = InputFileProblem(file, kMaxStateFileBytes, "path.csv file"); !problem.empty())
    return CsvError(file, 0, "", problem);
  std::ifstream in(file, std::ios::binary);
  if (!in) return CsvError(file, 0, "", "cannot open the file");
  PathTable t;
  t.name = std::move(name);
  std::string line;
  if (!std::getline(in, line)) return CsvError(file, 1, "", "empty file; expected the path.csv header");
  const std::vector<std::string> header = SplitCsv(line);
  std::string expected_header;
  for (std::string_view c : kPathCsvColumns) {
    if (!expected_header.empty()) expected_header += ',';
    expected_header.append(c);
  }
  // Later columns (e.g. the lead's `decision`) are allowed and ignored; the first 15 are fixed.
  if (header.size() < kPathCsvColumns.size() ||
      !std::equal(kPathCsvColumns.begin(), kPathCsvColumns.end(), header.begin()))
    return CsvError(file, 1, "", "unexpected header; expected it to start with " + expected_header);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // A congruence row leaves V, D, A and f empty and has its energy instead.
  int energy_col = -1;
  for (size_t c = kPathCsvColumns.size(); c < header.size(); ++c)
    if (header[c] == "energy_mm4") energy_col = static_cast<int>(c);
  // The columns after the fixed 15, by name; `decision` is text.
  std::vector<std::pair<size_t, std::vector<double>*>> extra;
  for (size_t c = kPathCsvColumns.size(); c < header.size(); ++c) {
    if (header[c] == "decision" || header[c].empty()) continue;
    if (t.columns.count(header[c])) return CsvError(file, 1, header[c], "the column appears twice in the header");
    extra.push_back({c, &t.columns[header[c]]});
  }
  const auto number = [](const std::string& text, double* out) {
    std::istringstream ss(text);
    ss.imbue(std::locale::classic());
    return static_cast<bool>(ss >> *out) && (ss >> std::ws).eof();
  };
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = SplitCsv(line);
    if (f.size() != header.size())
      return CsvError(file, line_no, "", "expected " + std::to_string(header.size()) + " fields, got " +
                                             std::to_string(f.size()));
    const bool infeasible = f[13] == "infeasible";
    const bool congruence = energy_col >= 0 && !f[energy_col].empty();
    double v[15];
    for (int c = 0; c < 15; ++c) {
      if (c == 13) continue;
      const std::string col(kPathCsvColumns[c]);
      if (f[c].empty()) {
        // Measures (and the counts) may be empty on infeasible rows only; V, D, A and f on congruence rows.
        if ((infeasible && c >= 1) || (congruence && c >= 7 && c <= 10)) {
          v[c] = nan;
          continue;
        }
        return CsvError(file, line_no, col, "empty value");
      }
      double d = 0;
      if (!number(f[c], &d)) return CsvError(file, line_no, col, "expected a number, got '" + f[c] + "'");
      v[c] = d;
    }
    for (const auto& [c, values] : extra) {
      double d = nan;
      if (!f[c].empty() && !number(f[c], &d))
        return CsvError(file, line_no, header[c], "expected a number, got '" + f[c] + "'");
      values->push_back(d);
    }
    t.step.push_back(v[0]);
    for (int k = 0; k < 6; ++k) t.dof[k].push_back(v[1 + k]);
    t.volume_mm3.push_back(infeasible ? nan : v[7]);
    t.D_mm.push_back(infeasible ? nan : v[8]);
    t.area_mm2.push_back(infeasible ? nan : v[9]);
    t.f.push_back(infeasible ? nan : v[10]);
    t.iterations.push_back(std::isfinite(v[11]) ? static_cast<int>(v[11]) : 0);
    t.evaluations.push_back(std::isfinite(v[12]) ? static_cast<int>(v[12]) : 0);
    t.stop_reason.push_back(f[13]);
    t.seconds.push_back(v[14]);
  }
  if (t.rows() == 0) return CsvError(file, line_no, "", "no rows after the header");
  for (auto [column, out] : {std::pair{"energy_mm4", &t.energy_mm4}, {"layer_area_mm2", &t.layer_area_mm2},
                             {"approach_mm", &t.approach_mm}}) {
    const std::vector<double>* values = t.Column(column);
    *out = values ? *values : std::vector<double>(t.rows(), nan);
  }
  return t;
}

std::vector<PlotPanel> PathDofPanels(std::span<const PathTable> runs, const std::string& step_label) {
  static const char* kTitles[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  static const char* kUnits[6] = {"x (mm)", "y (mm)", "z (mm)", "roll (deg)", "pitch (deg)", "yaw (deg)"};
  std::vector<PlotPanel> panels(6);
  for (int k = 0; k < 6; ++k) {
    panels[k].title = kTitles[k];
    panels[k].x_label = step_label;
    panels[k].y_label = kUnits[k];
    for (const PathTable& run : runs) panels[k].series.push_back({EscapeText(run.name), run.step, run.dof[k]});
  }
  return panels;
}

bool PathTable::HasEnergy() const {
  return std::any_of(energy_mm4.begin(), energy_mm4.end(), [](double v) { return std::isfinite(v); });
}

std::vector<PlotPanel> PathMeasurePanels(std::span<const PathTable> runs, const std::string& step_label,
                                         const std::string& f_label) {
  if (!runs.empty() && std::all_of(runs.begin(), runs.end(), [](const PathTable& r) { return r.HasEnergy(); })) {
    std::vector<PlotPanel> panels(3);
    panels[0] = {"layer energy U (minimised)", step_label, "U per unit stiffness (mm#u4#d)", {}};
    panels[1] = {"layer contact area", step_label, "area (mm#u2#d)", {}};
    panels[2] = {"approach along the load", step_label, "approach (mm)", {}};
    for (const PathTable& run : runs) {
      const std::string label = EscapeText(run.name);
      panels[0].series.push_back({label, run.step, run.energy_mm4});
      panels[1].series.push_back({label, run.step, run.layer_area_mm2});
      panels[2].series.push_back({label, run.step, run.approach_mm});
    }
    return panels;
  }
  std::vector<PlotPanel> panels(3);
  panels[0] = {"criterion f", step_label, f_label, {}};
  panels[1] = {"contact area A", step_label, "A (mm#u2#d)", {}};
  panels[2] = {"distance D", step_label, "D (mm)", {}};
  for (const PathTable& run : runs) {
    const std::string label = EscapeText(run.name);
    panels[0].series.push_back({label, run.step, run.f});
    panels[1].series.push_back({label, run.step, run.area_mm2});
    panels[2].series.push_back({label, run.step, run.D_mm});
  }
  return panels;
}

}  // namespace jointsynth
