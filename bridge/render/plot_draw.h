#pragma once
// The page layout and drawing of bridge/render/plot.h, inside an open PLplot stream (plot.cc opens
// and commits the file and holds PLplot's mutex). Internal to the render room.
//
// Every text on the page is placed from an estimate of its size, so that nothing leaves the page or
// its panel and no text overlaps another: the drivers (svg, pngcairo) draw device text in DejaVu Sans,
// whose glyphs average under 0.62 em; PLplot centres a string's box (1.55 character heights tall) on
// its reference point; the svg driver's em is 4/3 of PLplot's character height. Tick labels are ours
// (round steps of 1, 2 or 5 × 10ⁿ, printed with the step's decimals), so their widths are known and
// the margins are sized to them; a title too long for its space is drawn smaller (down to half size)
// rather than clipped. The page title and one legend for the whole page sit in bands above the
// panels, so that the legend never covers a curve. tests/bridge/render/plot_test.cc checks the
// layout against these rules; tests/tools/report_e2e measures every text of the SVGs in Chromium.

#include <span>
#include <string>
#include <vector>

#include "bridge/render/plot.h"

namespace jointsynth::plot_draw {

inline constexpr int kFirstSeriesColour = 2;  // cmap0 index of the first palette colour
inline constexpr int kPaletteSize = 10;
inline constexpr int kGridColour = kFirstSeriesColour + kPaletteSize;  // light grey
inline constexpr int kRedColour = kFirstSeriesColour + 3;

/// Tick positions and their labels over [lo, hi]: multiples of a round step, at most `max_ticks`.
struct Ticks {
  double step = 1;
  std::vector<double> values;
  std::vector<std::string> labels;
};
Ticks NiceTicks(double lo, double hi, int max_ticks);

/// The estimated width of `text` in character heights at scale 1 (PLplot escapes such as #u, #d
/// count as nothing).
double TextWidthCh(const std::string& text);

/// Draws the whole page (called once after plinit). width_px, height_px: the page size.
void DrawLinePage(std::span<const PlotPanel> panels, const PlotOptions& options);
void DrawHeatPage(std::span<const HeatMapPanel> panels, const PlotOptions& options);

}  // namespace jointsynth::plot_draw
