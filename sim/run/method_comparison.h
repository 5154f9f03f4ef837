#pragma once
// `jointsynth compare SCENE --out DIR`: one scene run with
// both methods, method = "thesis" (docs/method.md#thesis-method) and method = "robust" (docs/method.md#robust-method), each loaded from
// the file as if its `method` key said so (SceneLoadOptions::method), so that the file's own
// [contact_volume], [contact_area] and [optimizer] keys apply to both, exactly as `simulate` would.
//
// DIR gets:
//  - thesis/ and robust/: complete run folders (sim/run/run_files.h), each openable by `plot`, `render`
//    and `export`;
//  - compare.md: the side-by-side table (axis, dispersion, feasible steps, evaluations and seconds
//    per step, f) and the angle between the two fitted axes;
//  - compare.csv: per step, both methods' poses, f, A, D and decision side by side;
//  - dofs.svg/png and measures.svg/png: both paths overlaid (sim/run/run_report.h WritePathPlots).
// Every file is written atomically.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sim/run/output_folder.h"
#include "sim/search/axis_fit.h"
#include "sim/search/path_search.h"
#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct MethodRun {
  Method method = Method::kRobust;
  std::vector<StepRecord> steps;
  AxisFit axis;
  int feasible_steps = 0;
  double evaluations_per_step = 0;
  double seconds = 0, seconds_per_step = 0;  // wall time of the path search
  bool stopped = false;  // stop_requested ended the search before its last step: no run folder written
};

struct MethodComparison {
  std::filesystem::path scene_file;
  std::string step_label;        // e.g. "roll (deg)"
  MethodRun thesis, robust;
  /// The angle between the two fitted axis lines (0–90°); meaningful when both axes are valid.
  double axes_angle_deg = 0;
  /// CompareOptions::stop_requested ended it: thesis.stopped (nothing written) or robust.stopped
  /// (thesis/ written, nothing else); the rest of the comparison is empty.
  bool stopped = false;
};

struct CompareOptions {
  SceneLoadOptions load;
  int threads = 1;
  bool cull = true;
  /// Called after every finished step of either method (for a progress bar).
  std::function<void(Method method, size_t done, size_t total)> on_step;
  /// Asked before every step of either method (PathSearchOptions::stop_requested): true ends the
  /// comparison there (MethodComparison::stopped). Empty: never stop.
  std::function<bool()> stop_requested;
};

/// Synthesises `scene`'s path (the search its spec selects) and writes the run folder `run_dir`:
/// the one way `compare` and `validate --phantoms` run a method. on_step (may be empty) gets the
/// steps done and the total; stop_requested (may be empty) is asked before each step, and when it
/// ends the search the run is returned with `stopped` and no folder is written.
Expected<MethodRun> RunMethodToFolder(const Scene& scene, const std::filesystem::path& run_dir, int threads,
                                      bool cull, const std::function<void(size_t done, size_t total)>& on_step = {},
                                      const std::function<bool()>& stop_requested = {});

/// The lifecycle rules of a comparison folder (sim/run/output_folder.h): marker compare.md, not
/// resumable; --force removes the whole earlier comparison (compare.md, compare.csv, thesis/, robust/,
/// the plots) before the new one starts.
OutputFolderRules ComparisonFolderRules();

/// Runs both methods (thesis first) and writes DIR's files. Errors: the scene's, or a file that
/// cannot be written (named). Infeasible steps are results (reported in the tables), not errors.
Expected<MethodComparison> CompareMethods(const std::filesystem::path& scene_file,
                                          const std::filesystem::path& out_dir, const CompareOptions& options);

/// compare.md's text.
std::string ComparisonMarkdown(const MethodComparison& comparison);
/// compare.csv's text: `step` (as path.csv prints it), then each method's path.csv columns prefixed
/// `thesis_` / `robust_` (thesis_x_mm, ..., thesis_f, thesis_area_mm2, thesis_D_mm, thesis_decision),
/// then each method's joint coordinates (thesis_dorsi_plantar_deg, ..., robust_superior_inferior_mm),
/// measured by `joint` (JointFrameOf(scene)).
std::string ComparisonCsv(const MethodComparison& comparison, const MotionSpec& motion, const JointFrame& joint);

}  // namespace jointsynth
