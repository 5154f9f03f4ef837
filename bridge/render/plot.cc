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

#include "voxel/support/atomic_file.h"
#include "voxel/support/input_file.h"

namespace jointsynth {
namespace {

std::mutex& PlplotMutex() {
  static std::mutex m;
  return m;
}

// Series colours (cmap0 entries 2…), a fixed colour-blind-friendly palette (Tableau 10).
constexpr int kPalette[][3] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},   {148, 103, 189},
                               {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
constexpr int kPaletteSize = sizeof kPalette / sizeof kPalette[0];
constexpr int kGridColour = 2 + kPaletteSize;  // light grey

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

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
  // A 5 % margin; a flat range gets ±1 (or ±5 % of its magnitude, whichever is larger).
  void Pad() {
    if (empty()) {
      lo = 0;
      hi = 1;
      return;
    }
    if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
      const double d = std::max(1.0, 0.05 * std::abs(hi));
      lo -= d;
      hi += d;
      return;
    }
    const double d = 0.05 * (hi - lo);
    lo -= d;
    hi += d;
  }
};

void DrawPanel(const PlotPanel& panel, bool with_legend) {
  pladv(0);
  plvsta();
  Range xr, yr;
  for (const PlotSeries& s : panel.series) {
    for (size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.y[i])) {
        xr.Add(s.x[i]);
        yr.Add(s.y[i]);
      }
    if (xr.empty())
      for (double x : s.x) xr.Add(x);
  }
  xr.Pad();
  yr.Pad();
  plwind(xr.lo, xr.hi, yr.lo, yr.hi);
  plwidth(1);
  plcol0(kGridColour);
  pllsty(2);  // short dashes
  plbox("g", 0, 0, "g", 0, 0);
  pllsty(1);
  plcol0(1);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  pllab(panel.x_label.c_str(), panel.y_label.c_str(), panel.title.c_str());
  for (size_t k = 0; k < panel.series.size(); ++k) {
    const PlotSeries& s = panel.series[k];
    plcol0(2 + static_cast<int>(k % kPaletteSize));
    plwidth(2);
    // One polyline per run of finite points; a lone finite point becomes a marker.
    size_t i = 0;
    while (i < s.x.size()) {
      if (!std::isfinite(s.y[i]) || !std::isfinite(s.x[i])) {
        ++i;
        continue;
      }
      size_t j = i;
      while (j < s.x.size() && std::isfinite(s.y[j]) && std::isfinite(s.x[j])) ++j;
      if (j - i == 1) {
        plpoin(1, &s.x[i], &s.y[i], 17);
      } else {
        plline(static_cast<PLINT>(j - i), &s.x[i], &s.y[i]);
      }
      i = j;
    }
  }
  if (!with_legend) return;
  std::vector<PLINT> opts, colours, styles;
  std::vector<PLFLT> widths;
  std::vector<const char*> texts;
  for (size_t k = 0; k < panel.series.size(); ++k) {
    if (panel.series[k].label.empty()) continue;
    opts.push_back(PL_LEGEND_LINE);
    colours.push_back(2 + static_cast<int>(k % kPaletteSize));
    styles.push_back(1);
    widths.push_back(2);
    texts.push_back(panel.series[k].label.c_str());
  }
  if (texts.size() < 2) return;
  const std::vector<PLINT> text_colours(texts.size(), 1);
  PLFLT legend_w = 0, legend_h = 0;
  plwidth(1);
  pllegend(&legend_w, &legend_h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_TOP | PL_POSITION_RIGHT | PL_POSITION_INSIDE, 0.02, 0.02, 0.08, 0, 1, 1, 0, 0,
           static_cast<PLINT>(texts.size()), opts.data(), 0.8, 0.7, 2.0, 0.0, text_colours.data(), texts.data(),
           nullptr, nullptr, nullptr, nullptr, colours.data(), styles.data(), widths.data(), nullptr, nullptr,
           nullptr, nullptr);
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

Expected<PlotFormat> ParsePlotFormat(std::string_view name) {
  if (name == "svg") return PlotFormat::kSvg;
  if (name == "png") return PlotFormat::kPng;
  return Error{"", 0, "format", "unknown plot format '" + std::string(name) + "'; expected svg or png"};
}

namespace {

// Opens a PLplot stream on `path` (through a temporary), lays out n panels, calls draw(i) for each
// and commits the file. Serialised on the PLplot mutex.
Expected<std::filesystem::path> WritePage(const std::filesystem::path& path, int n, const PlotOptions& options,
                                          const std::function<void(int)>& draw) {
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
    plscmap0n(3 + kPaletteSize);
    plscol0(0, 255, 255, 255);
    plscol0(1, 0, 0, 0);
    for (int k = 0; k < kPaletteSize; ++k) plscol0(2 + k, kPalette[k][0], kPalette[k][1], kPalette[k][2]);
    plscol0(kGridColour, 200, 200, 200);
    const int columns = options.columns > 0 ? options.columns : (n <= 2 ? n : n <= 4 ? 2 : 3);
    const int rows = (n + columns - 1) / columns;
    plssub(columns, rows);
    plinit();
    plfontld(1);
    for (int i = 0; i < n; ++i) draw(i);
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

// Half a cell beyond the first and last centres of an evenly spaced axis.
std::pair<double, double> CellSpan(const std::vector<double>& v) {
  const double half = v.size() > 1 ? 0.5 * std::abs(v.back() - v.front()) / (v.size() - 1) : 0.5;
  return {std::min(v.front(), v.back()) - half, std::max(v.front(), v.back()) + half};
}

void DrawHeatPanel(const HeatMapPanel& panel) {
  pladv(0);
  plvpor(0.12, 0.78, 0.12, 0.88);
  const auto [x_lo, x_hi] = CellSpan(panel.x);
  const auto [y_lo, y_hi] = CellSpan(panel.y);
  plwind(x_lo, x_hi, y_lo, y_hi);
  Range zr;
  for (double z : panel.z) zr.Add(z);
  if (std::isfinite(panel.z_min) && std::isfinite(panel.z_max)) {
    zr.lo = panel.z_min;
    zr.hi = panel.z_max;
  }
  if (zr.empty()) {
    zr.lo = 0;
    zr.hi = 1;
  } else if (zr.hi - zr.lo < 1e-12 * std::max(1.0, std::abs(zr.hi))) {
    const double d = std::max(1e-3, 0.05 * std::abs(zr.hi));
    zr.lo -= d;
    zr.hi += d;
  }
  const int nx = static_cast<int>(panel.x.size()), ny = static_cast<int>(panel.y.size());
  // The image's cell (a, b) covers [x_lo + a·dx, …] with a counted from the low end: flip descending axes.
  const bool x_desc = nx > 1 && panel.x.back() < panel.x.front();
  const bool y_desc = ny > 1 && panel.y.back() < panel.y.front();
  // plimagefr without a transform treats its nx × ny values as the corners of (nx − 1) × (ny − 1)
  // cells over [x_lo, x_hi] × [y_lo, y_hi], each cell coloured by its lower-left corner: so pass one
  // extra row and column (never shown) to get one cell per value.
  const int cx = nx + 1, cy = ny + 1;
  std::vector<PLFLT> storage(static_cast<size_t>(cx) * cy);
  std::vector<PLFLT*> rows(cx);
  const double blank = zr.lo - 1.0 - std::abs(zr.lo);  // outside [lo, hi]: not drawn
  for (int a = 0; a < cx; ++a) {
    rows[a] = storage.data() + static_cast<size_t>(a) * cy;
    for (int b = 0; b < cy; ++b) {
      if (a == nx || b == ny) {
        rows[a][b] = blank;
        continue;
      }
      const int i = x_desc ? nx - 1 - a : a, j = y_desc ? ny - 1 - b : b;
      const double z = panel.z[static_cast<size_t>(i) * ny + j];
      rows[a][b] = std::isfinite(z) ? std::clamp(z, zr.lo, zr.hi) : blank;
    }
  }
  // Cells outside [lo, hi] are not drawn; lo..hi spans cmap1.
  plimagefr(const_cast<const PLFLT* const*>(rows.data()), cx, cy, x_lo, x_hi, y_lo, y_hi, zr.lo, zr.hi, zr.lo, zr.hi,
            nullptr, nullptr);
  plcol0(1);
  plwidth(1);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  pllab(panel.x_label.c_str(), panel.y_label.c_str(), panel.title.c_str());
  if (!panel.dots_x.empty()) {
    plcol0(1);
    plssym(0, 0.6);
    plpoin(static_cast<PLINT>(panel.dots_x.size()), panel.dots_x.data(), panel.dots_y.data(), 17);
    plssym(0, 1.0);
  }
  for (const HeatMapMarker& m : panel.markers) {
    plcol0(2 + 3);  // red (palette entry 3)
    plwidth(3);
    plpoin(1, &m.x, &m.y, 5);
    plwidth(1);
    plcol0(1);
    if (!m.label.empty()) plptex(m.x, m.y + 0.04 * (y_hi - y_lo), 1, 0, 0.5, EscapeText(m.label).c_str());
  }
  // The colour bar at the right: a one-column image of lo..hi with its own axis and label (drawn by
  // hand: with several subpages, plcolorbar's gradient is placed off its subpage, even off the page).
  constexpr int kBarSteps = 128;
  std::vector<PLFLT> bar(kBarSteps + 1);
  for (int k = 0; k <= kBarSteps; ++k) bar[k] = zr.lo + (zr.hi - zr.lo) * (k + 0.5) / kBarSteps;
  const PLFLT* bar_rows[] = {bar.data(), bar.data()};  // two corner rows: one column of cells
  plvpor(0.81, 0.84, 0.12, 0.88);
  plwind(0, 1, zr.lo, zr.hi);
  plimagefr(bar_rows, 2, kBarSteps + 1, 0, 1, zr.lo, zr.hi, zr.lo, zr.hi, zr.lo, zr.hi, nullptr, nullptr);
  plcol0(1);
  plbox("bc", 0, 0, "bcmstv", 0, 0);
  plmtex("r", 5.0, 0.5, 0.5, panel.z_label.c_str());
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
  return WritePage(path, static_cast<int>(panels.size()), options, [&](int i) {
    PlotPanel panel = panels[i];
    if (i == 0 && !options.title.empty())
      panel.title = panel.title.empty() ? options.title : options.title + ": " + panel.title;
    DrawPanel(panel, /*with_legend=*/i == 0);
  });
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
  }
  return WritePage(path, static_cast<int>(panels.size()), options, [&](int i) {
    // A perceptually ordered colour map (viridis, 5 control points) for cmap1.
    static const PLFLT pos[] = {0.0, 0.25, 0.5, 0.75, 1.0};
    static const PLFLT r[] = {0.267, 0.231, 0.129, 0.369, 0.993};
    static const PLFLT g[] = {0.005, 0.322, 0.569, 0.788, 0.906};
    static const PLFLT b[] = {0.329, 0.546, 0.553, 0.383, 0.144};
    plscmap1n(256);
    plscmap1l(1, 5, pos, r, g, b, nullptr);
    HeatMapPanel panel = panels[i];
    if (i == 0 && !options.title.empty())
      panel.title = panel.title.empty() ? options.title : options.title + ": " + panel.title;
    DrawHeatPanel(panel);
  });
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
  // The congruence columns, by name where the file has them.
  const auto column_of = [&](std::string_view column) -> int {
    for (size_t c = kPathCsvColumns.size(); c < header.size(); ++c)
      if (header[c] == column) return static_cast<int>(c);
    return -1;
  };
  const int energy_col = column_of("energy_mm4"), layer_area_col = column_of("layer_area_mm2"),
            approach_col = column_of("approach_mm");
  const auto optional_number = [&](int col, const std::vector<std::string>& f, int line_no, double* out) -> std::optional<Error> {
    *out = nan;
    if (col < 0 || f[col].empty()) return std::nullopt;
    std::istringstream ss(f[col]);
    ss.imbue(std::locale::classic());
    if (!(ss >> *out) || !(ss >> std::ws).eof() || !std::isfinite(*out))
      return CsvError(file, line_no, header[col], "expected a number, got '" + f[col] + "'");
    return std::nullopt;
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
    double energy = nan, layer_area = nan, approach = nan;
    for (const auto& [col, out] : {std::pair{energy_col, &energy}, {layer_area_col, &layer_area}, {approach_col, &approach}})
      if (std::optional<Error> e = optional_number(col, f, line_no, out)) return *e;
    const bool congruence = std::isfinite(energy);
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
      std::istringstream ss(f[c]);
      ss.imbue(std::locale::classic());
      double d = 0;
      if (!(ss >> d) || !(ss >> std::ws).eof())
        return CsvError(file, line_no, col, "expected a number, got '" + f[c] + "'");
      v[c] = d;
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
    t.energy_mm4.push_back(energy);
    t.layer_area_mm2.push_back(layer_area);
    t.approach_mm.push_back(approach);
  }
  if (t.rows() == 0) return CsvError(file, line_no, "", "no rows after the header");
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
