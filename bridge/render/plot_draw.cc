// The page layout of the PLplot plots. See plot_draw.h.
#include "bridge/render/plot_draw.h"

#include <plplot.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "voxel/support/format.h"

namespace jointsynth::plot_draw {
namespace {

constexpr double kCharEm = 0.62;         // DejaVu Sans's mean advance, generously (em)
constexpr double kEmPerCh = 4.0 / 3.0;   // the svg driver's font size over PLplot's character height
constexpr double kHalfBox = 0.8;         // half a text box's height, character heights (PLplot centres it)
constexpr double kOuter = 0.6;           // the page's margin, character heights

// The page in units of the base character height ("ch"), y up; PLplot's world coordinates are set
// to it whenever page text is drawn.
struct Page {
  double w = 0, h = 0;  // page size, ch
};

struct Box {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // ch
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
  // A flat range (round-off around one value counts as flat: a span below 1e-6 of the values' size,
  // at least 1e-6) gets ±1 or ±5 % of its magnitude; any other a 5 % margin on each side.
  void Pad() {
    if (empty()) {
      lo = 0;
      hi = 1;
      return;
    }
    const double size = std::max({1.0, std::abs(lo), std::abs(hi)});
    if (hi - lo < 1e-6 * size) {
      const double centre = std::abs(0.5 * (lo + hi)) < 1e-6 * size ? 0.0 : 0.5 * (lo + hi);
      const double d = std::max(1.0, 0.05 * std::abs(centre));
      lo = centre - d;
      hi = centre + d;
      return;
    }
    const double d = 0.05 * (hi - lo);
    lo -= d;
    hi += d;
  }
};

// Sets PLplot's viewport to `box` (page ch) and its window to [xlo, xhi] × [ylo, yhi].
void Viewport(const Page& page, const Box& box, double xlo, double xhi, double ylo, double yhi) {
  plvpor(box.x0 / page.w, box.x1 / page.w, box.y0 / page.h, box.y1 / page.h);
  plwind(xlo, xhi, ylo, yhi);
}

// Text at (x, y) in page ch, its box centred vertically on y; just 0 left, 0.5 centre, 1 right.
void PageText(const Page& page, double x, double y, double just, double scale, const std::string& text) {
  Viewport(page, {0, page.w, 0, page.h}, 0, page.w, 0, page.h);
  plschr(0, scale);
  plptex(x, y, 1, 0, just, text.c_str());
  plschr(0, 1);
}

// The scale (≤ max_scale, ≥ 0.5) at which `text` fits `available` ch.
double FitScale(const std::string& text, double available, double max_scale = 1.0) {
  const double w = TextWidthCh(text);
  return w <= 0 ? max_scale : std::clamp(available / w, 0.5, max_scale);
}

// Text beside the current viewport (plmtex), drawn at the scale that fits `available` ch.
void EdgeText(const char* side, double disp, double pos, double just, const std::string& text, double available) {
  const double scale = FitScale(text, available);
  plschr(0, scale);
  plmtex(side, disp / scale, pos, just, text.c_str());
  plschr(0, 1);
}

double MaxWidth(const std::vector<std::string>& labels) {
  double w = 0;
  for (const std::string& l : labels) w = std::max(w, TextWidthCh(l));
  return w;
}

// Ticks along an axis of `length` ch: as many as fit with their labels (horizontal labels along x
// need their width plus 1.5 ch each; along y, 2.2 ch each).
Ticks AxisTicks(double lo, double hi, double length, bool along_x) {
  for (int n = 7; n >= 2; --n) {
    Ticks t = NiceTicks(lo, hi, n);
    const double each = along_x ? MaxWidth(t.labels) + 1.5 : 2.2;
    if (static_cast<double>(t.values.size()) * each <= length || n == 2) return t;
  }
  return NiceTicks(lo, hi, 2);
}

// The box, the axes, the grid, the tick labels and the three labels of one panel. The margins
// around `cell` are sized to the labels.
struct PanelFrame {
  Box plot;  // the data area
  Ticks x, y;
};

PanelFrame LayOutPanel(const Box& cell, double xlo, double xhi, double ylo, double yhi, double right_extra) {
  PanelFrame f;
  const double top = 2.3, bottom = 4.1;
  f.y = AxisTicks(ylo, yhi, cell.height() - top - bottom, false);
  const double left = 0.6 + MaxWidth(f.y.labels) + 2.3;
  const double guess_right = 1.2 + right_extra;
  f.x = AxisTicks(xlo, xhi, cell.width() - left - guess_right, true);
  const double right = std::max(1.2, 0.5 * MaxWidth(f.x.labels) + 0.3) + right_extra;
  f.plot = {cell.x0 + left, cell.x1 - right, cell.y0 + bottom, cell.y1 - top};
  return f;
}

void DrawFrame(const Page& page, const PanelFrame& f, double xlo, double xhi, double ylo, double yhi,
               const std::string& title, const std::string& x_label, const std::string& y_label, bool grid,
               double title_extra) {
  Viewport(page, f.plot, xlo, xhi, ylo, yhi);
  if (grid) {
    plcol0(kGridColour);
    plwidth(0.5);
    plbox("g", f.x.step, 0, "g", f.y.step, 0);
  }
  plcol0(1);
  plwidth(1);
  plbox("bct", f.x.step, 0, "bct", f.y.step, 0);
  for (size_t k = 0; k < f.x.values.size(); ++k)
    plmtex("b", 1.25, (f.x.values[k] - xlo) / (xhi - xlo), 0.5, f.x.labels[k].c_str());
  for (size_t k = 0; k < f.y.values.size(); ++k)
    plmtex("lv", 0.6, (f.y.values[k] - ylo) / (yhi - ylo), 1.0, f.y.labels[k].c_str());
  const double y_label_disp = 0.6 + MaxWidth(f.y.labels) + 1.4;
  EdgeText("b", 3.05, 0.5, 0.5, x_label, f.plot.width());
  EdgeText("l", y_label_disp, 0.5, 0.5, y_label, f.plot.height());
  EdgeText("t", 1.25, 0.5, 0.5, title, f.plot.width() + title_extra);
}

// The panels' cells: `n` panels in a grid of `columns` under the bands at the top (page ch).
std::vector<Box> Cells(const Page& page, int n, int columns, double top_bands) {
  const int rows = (n + columns - 1) / columns;
  const double x0 = kOuter, x1 = page.w - kOuter, y1 = page.h - kOuter - top_bands, y0 = kOuter;
  const double cw = (x1 - x0) / columns, chh = (y1 - y0) / rows;
  std::vector<Box> cells;
  for (int i = 0; i < n; ++i) {
    const int r = i / columns, c = i % columns;
    cells.push_back({x0 + c * cw, x0 + (c + 1) * cw, y1 - (r + 1) * chh, y1 - r * chh});
  }
  return cells;
}

// The page title in its band; returns the band's height.
double TitleBand(const Page& page, const std::string& title) {
  if (title.empty()) return 0;
  const double scale = FitScale(title, page.w - 2 * kOuter - 1, 1.2);
  PageText(page, 0.5 * page.w, page.h - kOuter - 1.2, 0.5, scale, title);
  return 2.5;
}

struct LegendEntry {
  std::string text;
  int colour = 1;
  bool points = false;
};

// One legend for the page, in rows centred under the title; returns its band's height.
double LegendBand(const Page& page, const std::vector<LegendEntry>& entries, double top) {
  if (entries.empty()) return 0;
  constexpr double kSample = 2.4, kGap = 0.5, kSpacing = 1.8, kRow = 1.9;
  std::vector<std::vector<size_t>> rows(1);
  std::vector<double> widths(1, 0);
  const double available = page.w - 2 * kOuter;
  for (size_t k = 0; k < entries.size(); ++k) {
    const double w = kSample + kGap + TextWidthCh(entries[k].text) + kSpacing;
    if (!rows.back().empty() && widths.back() + w > available) {
      rows.emplace_back();
      widths.push_back(0);
    }
    rows.back().push_back(k);
    widths.back() += w;
  }
  for (size_t r = 0; r < rows.size(); ++r) {
    const double y = page.h - kOuter - top - (r + 0.5) * kRow;
    double x = 0.5 * (page.w - widths[r] + kSpacing);
    for (size_t k : rows[r]) {
      const LegendEntry& e = entries[k];
      Viewport(page, {0, page.w, 0, page.h}, 0, page.w, 0, page.h);
      plcol0(e.colour);
      plwidth(2);
      if (e.points) {
        const PLFLT px = x + 0.5 * kSample, py = y;
        plpoin(1, &px, &py, 17);
      } else {
        const PLFLT xs[2] = {x, x + kSample}, ys[2] = {y, y};
        plline(2, xs, ys);
      }
      plwidth(1);
      plcol0(1);
      PageText(page, x + kSample + kGap, y, 0, 1, e.text);
      x += kSample + kGap + TextWidthCh(e.text) + kSpacing;
    }
  }
  return rows.size() * kRow + 0.4;
}

int Columns(int n, int requested) { return requested > 0 ? std::min(requested, n) : (n <= 2 ? n : n <= 4 ? 2 : 3); }

void DrawSeries(const PlotSeries& s, int colour) {
  plcol0(colour);
  plwidth(2);
  if (s.points) {
    for (size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) plpoin(1, &s.x[i], &s.y[i], 17);
    plwidth(1);
    return;
  }
  // One polyline per run of finite points; a lone finite point becomes a marker.
  size_t i = 0;
  while (i < s.x.size()) {
    if (!std::isfinite(s.y[i]) || !std::isfinite(s.x[i])) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < s.x.size() && std::isfinite(s.y[j]) && std::isfinite(s.x[j])) ++j;
    if (j - i == 1) plpoin(1, &s.x[i], &s.y[i], 17);
    else plline(static_cast<PLINT>(j - i), &s.x[i], &s.y[i]);
    i = j;
  }
  plwidth(1);
}

// The page's size in ch after choosing the base character height from the pixel size.
Page StartPage(const PlotOptions& options) {
  pladv(0);
  PLFLT x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  plgspa(&x0, &x1, &y0, &y1);
  const double px_per_mm = options.width_px / (x1 - x0);
  const double ch_px = std::clamp(std::min(options.width_px, options.height_px) / 75.0, 8.0, 14.0);
  const double ch_mm = ch_px / px_per_mm;
  plschr(ch_mm, 1.0);
  plssym(0, 0.9);
  return Page{(x1 - x0) / ch_mm, (y1 - y0) / ch_mm};
}

// Half a cell beyond the first and last centres of an evenly spaced axis.
std::pair<double, double> CellSpan(const std::vector<double>& v) {
  const double half = v.size() > 1 ? 0.5 * std::abs(v.back() - v.front()) / (v.size() - 1) : 0.5;
  return {std::min(v.front(), v.back()) - half, std::max(v.front(), v.back()) + half};
}

}  // namespace

double TextWidthCh(const std::string& text) {
  int chars = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '#' && i + 1 < text.size()) {
      if (text[i + 1] == '#') ++chars;  // an escaped '#'
      ++i;                              // #u, #d, #g...: a control, no width
      continue;
    }
    if ((c & 0xC0) == 0x80) continue;  // a UTF-8 continuation byte
    ++chars;
  }
  return chars * kCharEm * kEmPerCh;
}

Ticks NiceTicks(double lo, double hi, int max_ticks) {
  Ticks t;
  if (!(hi > lo) || max_ticks < 2) {
    t.step = 1;
    t.values = {lo};
    t.labels = {FormatShort(lo, 4)};
    return t;
  }
  const double raw = (hi - lo) / (max_ticks - 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  const double unit = norm <= 1 ? 1 : norm <= 2 ? 2 : norm <= 5 ? 5 : 10;
  t.step = unit * magnitude;
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(t.step) + 1e-9)));
  const double first = std::ceil(lo / t.step - 1e-9), last = std::floor(hi / t.step + 1e-9);
  for (double k = first; k <= last; ++k) {
    const double v = k * t.step;
    t.values.push_back(v);
    const bool huge = std::abs(v) >= 1e6 || decimals > 6;
    t.labels.push_back(huge ? FormatShort(v, 4) : FormatFixed(v, decimals));
  }
  return t;
}

void DrawLinePage(std::span<const PlotPanel> panels, const PlotOptions& options) {
  const Page page = StartPage(options);
  double bands = TitleBand(page, options.title);
  // One legend for the page: the labelled series of the first panel that has any (the panels of a
  // page show the same runs), when there are two or more or any marker series.
  std::vector<LegendEntry> legend;
  for (const PlotPanel& p : panels) {
    for (size_t k = 0; k < p.series.size(); ++k)
      if (!p.series[k].label.empty())
        legend.push_back({p.series[k].label, kFirstSeriesColour + static_cast<int>(k % kPaletteSize), p.series[k].points});
    if (!legend.empty()) break;
  }
  const bool any_points = std::any_of(legend.begin(), legend.end(), [](const LegendEntry& e) { return e.points; });
  if (legend.size() >= 2 || any_points) bands += LegendBand(page, legend, bands);
  const int n = static_cast<int>(panels.size());
  const std::vector<Box> cells = Cells(page, n, Columns(n, options.columns), bands);
  for (int i = 0; i < n; ++i) {
    const PlotPanel& panel = panels[i];
    Range xr, yr;
    for (const PlotSeries& s : panel.series) {
      for (size_t k = 0; k < s.x.size(); ++k)
        if (std::isfinite(s.y[k])) {
          xr.Add(s.x[k]);
          yr.Add(s.y[k]);
        }
      if (xr.empty())
        for (double x : s.x) xr.Add(x);
    }
    xr.Pad();
    yr.Pad();
    const PanelFrame f = LayOutPanel(cells[i], xr.lo, xr.hi, yr.lo, yr.hi, 0);
    DrawFrame(page, f, xr.lo, xr.hi, yr.lo, yr.hi, panel.title, panel.x_label, panel.y_label, true, 0);
    Viewport(page, f.plot, xr.lo, xr.hi, yr.lo, yr.hi);
    for (size_t k = 0; k < panel.series.size(); ++k)
      DrawSeries(panel.series[k], kFirstSeriesColour + static_cast<int>(k % kPaletteSize));
  }
}

namespace {

// The colour bar at the right of a heat map (a one-column image of lo..hi with its ticks and label).
void ColourBar(const Page& page, const Box& plot, double lo, double hi, const std::string& z_label) {
  constexpr int kBarSteps = 48;
  std::vector<PLFLT> bar(kBarSteps + 1);
  for (int k = 0; k <= kBarSteps; ++k) bar[k] = lo + (hi - lo) * (k + 0.5) / kBarSteps;
  const PLFLT* bar_rows[] = {bar.data(), bar.data()};  // two corner rows: one column of cells
  const Box box{plot.x1 + 1.0, plot.x1 + 2.2, plot.y0, plot.y1};
  Viewport(page, box, 0, 1, lo, hi);
  plimagefr(bar_rows, 2, kBarSteps + 1, 0, 1, lo, hi, lo, hi, lo, hi, nullptr, nullptr);
  plcol0(1);
  const Ticks t = AxisTicks(lo, hi, box.height(), false);
  plbox("bc", 0, 0, "bct", t.step, 0);
  for (size_t k = 0; k < t.values.size(); ++k) plmtex("rv", 0.5, (t.values[k] - lo) / (hi - lo), 0.0, t.labels[k].c_str());
  EdgeText("r", 0.5 + MaxWidth(t.labels) + 1.4, 0.5, 0.5, z_label, box.height());
}

// The width right of a heat map's data area that its colour bar or category legend needs.
double RightExtra(const HeatMapPanel& p, double zlo, double zhi, double height) {
  if (!p.categories.empty()) return 1.0 + 1.2 + 0.6 + MaxWidth(p.categories) + 0.4;
  const Ticks t = AxisTicks(zlo, zhi, height, false);
  return 1.0 + 1.2 + 0.5 + MaxWidth(t.labels) + 2.3;
}

// Category legend: one swatch per category, top down, beside the map.
void CategoryLegend(const Page& page, const Box& plot, const std::vector<std::string>& categories) {
  for (size_t c = 0; c < categories.size(); ++c) {
    const double y = plot.y1 - 1.0 - 1.9 * static_cast<double>(c);
    const double x = plot.x1 + 1.0;
    Viewport(page, {0, page.w, 0, page.h}, 0, page.w, 0, page.h);
    const PLFLT xs[4] = {x, x + 1.2, x + 1.2, x}, ys[4] = {y - 0.6, y - 0.6, y + 0.6, y + 0.6};
    plcol0(kGridColour + 1 + static_cast<int>(c));
    plfill(4, xs, ys);
    plcol0(1);
    plline(4, xs, ys);
    PageText(page, x + 1.8, y, 0, 1, categories[c]);
  }
}

void HeatCells(const HeatMapPanel& panel, double x_lo, double x_hi, double y_lo, double y_hi, double zlo, double zhi) {
  const int nx = static_cast<int>(panel.x.size()), ny = static_cast<int>(panel.y.size());
  if (!panel.categories.empty()) {
    // Categories: each cell a filled rectangle in its category's colour.
    const double dx = (x_hi - x_lo) / nx, dy = (y_hi - y_lo) / ny;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) {
        const double z = panel.z[static_cast<size_t>(i) * ny + j];
        if (!std::isfinite(z)) continue;
        const int c = std::clamp(static_cast<int>(std::lround(z)), 0, static_cast<int>(panel.categories.size()) - 1);
        const double cx = panel.x[i], cy = panel.y[j];
        const PLFLT xs[4] = {cx - dx / 2, cx + dx / 2, cx + dx / 2, cx - dx / 2};
        const PLFLT ys[4] = {cy - dy / 2, cy - dy / 2, cy + dy / 2, cy + dy / 2};
        plcol0(kGridColour + 1 + c);
        plfill(4, xs, ys);
      }
    return;
  }
  // The image's cell (a, b) covers [x_lo + a·dx, …] with a counted from the low end: flip descending axes.
  const bool x_desc = nx > 1 && panel.x.back() < panel.x.front();
  const bool y_desc = ny > 1 && panel.y.back() < panel.y.front();
  // plimagefr without a transform treats its nx × ny values as the corners of (nx − 1) × (ny − 1)
  // cells, each coloured by its lower-left corner: so pass one extra row and column (never shown).
  const int cx = nx + 1, cy = ny + 1;
  std::vector<PLFLT> storage(static_cast<size_t>(cx) * cy);
  std::vector<PLFLT*> rows(cx);
  const double blank = zlo - 1.0 - std::abs(zlo);  // outside [lo, hi]: not drawn
  for (int a = 0; a < cx; ++a) {
    rows[a] = storage.data() + static_cast<size_t>(a) * cy;
    for (int b = 0; b < cy; ++b) {
      if (a == nx || b == ny) {
        rows[a][b] = blank;
        continue;
      }
      const int i = x_desc ? nx - 1 - a : a, j = y_desc ? ny - 1 - b : b;
      const double z = panel.z[static_cast<size_t>(i) * ny + j];
      rows[a][b] = std::isfinite(z) ? std::clamp(z, zlo, zhi) : blank;
    }
  }
  plimagefr(const_cast<const PLFLT* const*>(rows.data()), cx, cy, x_lo, x_hi, y_lo, y_hi, zlo, zhi, zlo, zhi, nullptr,
            nullptr);
}

void HeatMarkers(const HeatMapPanel& panel, double x_lo, double x_hi, double y_lo, double y_hi) {
  if (!panel.dots_x.empty()) {
    plcol0(1);
    plssym(0, 0.6);
    plpoin(static_cast<PLINT>(panel.dots_x.size()), panel.dots_x.data(), panel.dots_y.data(), 17);
    plssym(0, 0.9);
  }
  for (const HeatMapMarker& m : panel.markers) {
    if (m.x < x_lo || m.x > x_hi || m.y < y_lo || m.y > y_hi) continue;  // off the map
    plcol0(kRedColour);
    plwidth(3);
    plpoin(1, &m.x, &m.y, 5);
    plwidth(1);
    plcol0(1);
    if (m.label.empty()) continue;
    // The label beside the cross, on the side with room, inside the map.
    const double fx = (m.x - x_lo) / (x_hi - x_lo), fy = (m.y - y_lo) / (y_hi - y_lo);
    const double just = fx > 0.66 ? 1.0 : fx < 0.34 ? 0.0 : 0.5;
    const double ty = m.y + (fy > 0.8 ? -0.07 : 0.07) * (y_hi - y_lo);
    const double tx = m.x + (just == 1.0 ? -0.02 : just == 0.0 ? 0.02 : 0.0) * (x_hi - x_lo);
    plptex(tx, ty, 1, 0, just, EscapePlotText(m.label).c_str());
  }
}

}  // namespace

void DrawHeatPage(std::span<const HeatMapPanel> panels, const PlotOptions& options) {
  const Page page = StartPage(options);
  const double bands = TitleBand(page, options.title);
  const int n = static_cast<int>(panels.size());
  const std::vector<Box> cells = Cells(page, n, Columns(n, options.columns), bands);
  for (int i = 0; i < n; ++i) {
    const HeatMapPanel& panel = panels[i];
    const auto [x_lo, x_hi] = CellSpan(panel.x);
    const auto [y_lo, y_hi] = CellSpan(panel.y);
    Range zr;
    for (double z : panel.z) zr.Add(z);
    if (std::isfinite(panel.z_min) && std::isfinite(panel.z_max)) {
      zr.lo = panel.z_min;
      zr.hi = panel.z_max;
    }
    if (zr.empty()) {
      zr.lo = 0;
      zr.hi = 1;
    } else if (zr.hi - zr.lo < 1e-6 * std::max({1.0, std::abs(zr.lo), std::abs(zr.hi)})) {
      const double d = std::max(1e-3, 0.05 * std::abs(zr.hi));
      zr.lo -= d;
      zr.hi += d;
    }
    const double extra = RightExtra(panel, zr.lo, zr.hi, cells[i].height() - 6.4);
    const PanelFrame f = LayOutPanel(cells[i], x_lo, x_hi, y_lo, y_hi, extra);
    Viewport(page, f.plot, x_lo, x_hi, y_lo, y_hi);
    HeatCells(panel, x_lo, x_hi, y_lo, y_hi, zr.lo, zr.hi);
    DrawFrame(page, f, x_lo, x_hi, y_lo, y_hi, panel.title, panel.x_label, panel.y_label, false, extra);
    Viewport(page, f.plot, x_lo, x_hi, y_lo, y_hi);
    HeatMarkers(panel, x_lo, x_hi, y_lo, y_hi);
    if (panel.categories.empty()) ColourBar(page, f.plot, zr.lo, zr.hi, panel.z_label);
    else CategoryLegend(page, f.plot, panel.categories);
  }
}

}  // namespace jointsynth::plot_draw
