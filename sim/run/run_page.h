#pragma once
// A run folder's index.html (sim/run/run_report.h writes it), in page order:
//  - the title and the run in one line (scene, command, method, the stepped range with its anatomical
//    name where it has one, the side);
//  - "How much to trust this" (RunTrustItems): the axis's dispersion, how the steps' searches ended,
//    the warnings of run.json, the infeasible steps, and the axis beside the cadaver series
//    (sim/search/axis_fit.h, kCadaverAxisSeries);
//  - the animation beside the axis and the run's totals (the axis in bold only when well defined);
//  - the still views (medial, superior, the contact map) when the report rendered them;
//  - the plots; path.csv as a table in the joint coordinates (docs/coordinates.md), with the stop
//    reasons' legend.
// Pages share their style and pieces through sim/run/report_html.h.

#include <filesystem>
#include <string>
#include <vector>

#include "bridge/render/plot.h"
#include "sim/run/report_html.h"
#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth {

/// The trust panel's rows for a run (header), from run.json's text and path.csv. Errors: run.json
/// not an object with "totals" and "axis" (file = run_json_file).
Expected<std::vector<TrustItem>> RunTrustItems(const Scene& scene, const std::string& run_json,
                                               const std::filesystem::path& run_json_file, const PathTable& path);

struct RunPageMedia {
  int frames = 0;                  // animation frames rendered (0: none)
  bool rendered = true;            // false: rendering was skipped (--no-report's render part, or render = false)
  /// Still views (relative paths, e.g. "views/medial.png") with their captions, in page order.
  std::vector<std::pair<std::string, std::string>> views;
};

/// index.html's text. `present(rel)` says whether run_dir/rel was written. Errors: RunTrustItems'.
Expected<std::string> RunIndexHtml(const Scene& scene, const std::filesystem::path& run_dir, const std::string& run_json,
                                   const PathTable& path, const Present& present, const RunPageMedia& media,
                                   double wall_seconds);

}  // namespace jointsynth
