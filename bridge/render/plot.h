#pragma once
// Line plots of a path of motion with PLplot (docs/method.md#step-loop): every DOF against the stepped value, and
// the measures f, A (mm²) and D (mm) against it, optionally overlaying a second run. PLplot does the
// axis layout, ticks and labels; this file only arranges panels and series.
//
// Devices: SVG through PLplot's own "svg" driver (one <polyline> per continuous piece of a
// series), PNG through the cairo driver's "pngcairo" (Debian: plplot-driver-cairo). A missing
// driver is reported as an Error naming the package.
//
// Files appear atomically (temp + rename). PLplot keeps global state, so the functions here
// serialise on an internal mutex; they may be called from any thread.

#include <array>
#include <filesystem>
#include <limits>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "voxel/base/error.h"

namespace jointsynth {

/// One curve. x and y have the same length; a non-finite y (an infeasible step) breaks the line.
/// A point with no finite neighbour is drawn as a marker.
struct PlotSeries {
  std::string label;  // legend text; empty: no legend entry
  std::vector<double> x, y;
  bool points = false;  // markers only, no line (e.g. measured samples); the legend shows the marker
};

/// One set of axes. Labels may use PLplot's escapes (e.g. "mm#u2#d" for mm²).
struct PlotPanel {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;  // drawn in order, colours from a fixed palette by index
};

enum class PlotFormat { kSvg, kPng };

/// `text` with PLplot's escape character '#' doubled, for a label drawn as written (a run's name).
std::string EscapePlotText(const std::string& text);

/// "svg" or "png". Error (field "format") otherwise.
Expected<PlotFormat> ParsePlotFormat(std::string_view name);

struct PlotOptions {
  PlotFormat format = PlotFormat::kSvg;
  int width_px = 1200, height_px = 900;  // each in [100, 8000]
  int columns = 0;                       // panels per row; 0: n for n ≤ 2, 2 up to 4, else 3
  std::string title;                     // optional page title, one line across the top of the page
};

/// Draws `panels` (at least one) on one page into `path`: the page title, then one legend for the
/// page (the first labelled panel's series, when two or more or any are markers), then the panels in
/// a grid, every text sized to fit its place (bridge/render/plot_draw.h). Errors: a bad size (field "size"),
/// mismatched series lengths (field "series"), an unavailable driver or an unwritable file
/// (file = path).
Expected<std::filesystem::path> WritePlot(const std::filesystem::path& path, std::span<const PlotPanel> panels,
                                          const PlotOptions& options = {});

/// A marked point of a heat map (e.g. the scanned pose), drawn as a cross with its label.
struct HeatMapMarker {
  double x = 0, y = 0;
  std::string label;
};

/// A heat map over a regular grid (the range-of-motion maps): z[i·y.size() + j] is the value
/// of the cell centred on (x[i], y[j]); x and y are evenly spaced (ascending or descending). A
/// non-finite z leaves its cell blank. The colour bar spans the finite values (or z_min..z_max when
/// both are finite) and is labelled z_label; `dots` are drawn as small filled circles on top (e.g.
/// the boundary of a region). With `categories`, z holds category indices 0 … n−1 instead, each
/// drawn in its own colour (light grey, light blue, blue, ...) with a legend of swatches in place of
/// the colour bar.
struct HeatMapPanel {
  std::string title, x_label, y_label, z_label;
  std::vector<double> x, y, z;
  double z_min = std::numeric_limits<double>::quiet_NaN(), z_max = std::numeric_limits<double>::quiet_NaN();
  std::vector<HeatMapMarker> markers;
  std::vector<double> dots_x, dots_y;
  std::vector<std::string> categories;  // at most 4
};

/// Draws heat maps (at least one) on one page into `path`, like WritePlot. Errors: as WritePlot, and
/// a panel whose z does not have x.size()·y.size() values, an empty or unevenly spaced axis, or
/// dots_x/dots_y of different lengths (field "heat_map").
Expected<std::filesystem::path> WriteHeatMaps(const std::filesystem::path& path,
                                              std::span<const HeatMapPanel> panels,
                                              const PlotOptions& options = {});

/// One run's path (path.csv, docs/method.md#step-loop) as columns, in the file's units: lengths mm, angles degrees.
/// Infeasible rows hold NaN in the measures (f, volume, D, A); their pose columns are kept as read
/// (NaN when empty).
struct PathTable {
  std::string name;                    // legend label, e.g. the run folder's name
  std::vector<double> step;            // the stepped DOF's value (mm or deg)
  std::array<std::vector<double>, 6> dof;  // x_mm, y_mm, z_mm, roll_deg, pitch_deg, yaw_deg
  std::vector<double> volume_mm3, D_mm, area_mm2, f;
  /// The congruence criterion's columns (energy_mm4, layer_area_mm2, approach_mm), when the file has
  /// them; NaN where a row leaves them empty (the other criteria's rows, infeasible rows).
  std::vector<double> energy_mm4, layer_area_mm2, approach_mm;
  bool HasEnergy() const;  // some row holds a congruence energy
  std::vector<int> iterations, evaluations;
  std::vector<std::string> stop_reason;
  std::vector<double> seconds;
  /// Every numeric column after the first 15 (decision, a text column, left out), by its header
  /// name, e.g. the joint coordinates "dorsi_plantar_deg" ... "superior_inferior_mm"; NaN where a row
  /// leaves it empty. Readers look columns up by name, never by position.
  std::map<std::string, std::vector<double>, std::less<>> columns;
  size_t rows() const { return step.size(); }
  /// The column `name` (nullptr when the file has none).
  const std::vector<double>* Column(std::string_view column) const;
};

/// The column names of path.csv, in order (the header row).
inline constexpr std::array<std::string_view, 15> kPathCsvColumns = {
    "step", "x_mm", "y_mm", "z_mm", "roll_deg", "pitch_deg", "yaw_deg", "volume_mm3", "D_mm",
    "area_mm2", "f", "iterations", "evaluations", "stop_reason", "seconds"};

/// Reads path.csv. Columns after the 15 of kPathCsvColumns are read into PathTable::columns by
/// name (`decision` and any other non-numeric column are skipped); the congruence columns
/// energy_mm4, layer_area_mm2 and approach_mm also into their own fields. Errors name the file, the
/// line and the column: a missing file, a header that does not start with kPathCsvColumns, a row with
/// the wrong number of fields, a non-numeric value, an empty pose field in a feasible row, an empty
/// measure in a feasible row that has no congruence energy either, or no rows.
Expected<PathTable> ReadPathCsv(const std::filesystem::path& file, std::string name = "");

/// Panels for the DOFs: one per DOF (x, y, z in mm; roll, pitch, yaw in deg) against the step, one
/// series per run. `step_label` names the x axis, e.g. "roll (deg)".
std::vector<PlotPanel> PathDofPanels(std::span<const PathTable> runs, const std::string& step_label);

/// Panels for the measures: f, A (mm²) and D (mm) against the step, one series per run. `f_label`
/// is f's axis label with its unit (PLplot text escapes), e.g. "f = A/D (mm)". When every run holds
/// congruence energies instead (PathTable::HasEnergy), the panels are the layer's energy U (mm⁴), its
/// contact area (mm²) and the approach along the load (mm).
std::vector<PlotPanel> PathMeasurePanels(std::span<const PathTable> runs, const std::string& step_label,
                                         const std::string& f_label = "f");

}  // namespace jointsynth
