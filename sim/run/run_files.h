#pragma once
// The files of a run folder (docs/method.md#step-loop, docs/scenes.md):
//  - path.csv: one row per step. Header
//      step,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,volume_mm3,D_mm,area_mm2,f,iterations,evaluations,stop_reason,seconds,decision,
//      energy_mm4,elastic_energy_mm4,spring_energy_mm4,layer_area_mm2,mean_penetration_mm,peak_penetration_mm,load_residual_mm3,approach_mm,
//      dorsi_plantar_deg,inversion_eversion_deg,internal_external_deg,medial_lateral_mm,anterior_posterior_mm,superior_inferior_mm
//    energy_mm4 … approach_mm are the congruence criterion's (sim/search/contact_evaluator.h,
//    CongruenceMeasures; empty for the other criteria, whose volume_mm3 … f they leave empty in turn).
//    `step` is the stepped DOF's value (mm or degrees), rounded to the decimals that the scene's
//    `from` and `by` carry (MotionSpec::StepValueInFileUnit: −7.5, not −7.499999999999999), and so
//    is the stepped DOF's own pose column (it holds exactly from + k·by); pose columns are relative
//    to the scene's placement, in the motion frame; the last six are the same pose in the joint
//    coordinate system (sim/scene/joint_coordinates.h, docs/coordinates.md). An infeasible step has
//    empty pose, measure and joint-coordinate fields.
//    stop_reason and decision are StepStopName / StepDecisionName (the only place they become text).
//    Numbers are printed in the shortest form that reads back to the same double.
//  - transforms.csv: `step,m00,m01,...,m33`: the rigid motion (row-major 4×4, world mm) applied to the
//    moving body's placed geometry at each feasible step, for ParaView, OpenSim or MATLAB.
//  - run.json: the resolved scene, the resolved method (sim/search/method.h: MethodJson), the tool
//    version, the search, totals and timings, and the axis:
//    "axis": {"direction": [..], "point_mm": [..], "inclination_deg": .., "deviation_deg": .., ...},
//    "warnings": {"d_floor": N, "trust_region": N, "non_finite": N, "per_step": [{"step": .., ...}]}.
//  - scene.toml: the fully resolved scene (absolute paths), so that `render`/`plot`/`export` can
//    rebuild the bodies, and `--resume` can check that the scene has not changed.
//  - state.txt: every step's full pose and measures as exact hexadecimal floats, so that `--resume`
//    continues bit for bit (path.csv's degrees do not round-trip radians exactly).
// Every file is written atomically (temp + rename) after each step, so an interrupted run leaves a
// consistent folder that `--resume` continues.

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sim/run/output_folder.h"
#include "sim/search/axis_fit.h"
#include "sim/scene/joint_coordinates.h"
#include "sim/search/path_search.h"
#include "voxel/base/error.h"
#include "voxel/support/format.h"  // FormatDouble, for the files' numbers

namespace jointsynth {

/// path.csv's pose columns in pose order, with units; compare.csv uses the same names.
inline constexpr const char* kPoseColumns[] = {"x_mm", "y_mm", "z_mm", "roll_deg", "pitch_deg", "yaw_deg"};

inline constexpr const char* kPathCsvHeader =
    "step,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,volume_mm3,D_mm,area_mm2,f,iterations,"
    "evaluations,stop_reason,seconds,decision,"
    "energy_mm4,elastic_energy_mm4,spring_energy_mm4,layer_area_mm2,mean_penetration_mm,"
    "peak_penetration_mm,load_residual_mm3,approach_mm,"
    "dorsi_plantar_deg,inversion_eversion_deg,internal_external_deg,medial_lateral_mm,anterior_posterior_mm,"
    "superior_inferior_mm";

/// converged | max_iterations | line_search_stalled | infeasible | grid | polish_failed
std::string_view StepStopName(StepStop stop);
/// warm_start | polished | capture | predicted | grid | none
std::string_view StepDecisionName(StepDecision decision);
/// The inverses (for state.txt); nullopt for any other text.
std::optional<StepStop> ParseStepStop(std::string_view name);
std::optional<StepDecision> ParseStepDecision(std::string_view name);

/// path.csv's text; `joint` measures the joint coordinates (JointFrameOf(scene)).
std::string PathCsv(const MotionSpec& motion, const JointFrame& joint, const std::vector<StepRecord>& steps);

/// The pose columns of a feasible pose as path.csv, rom.csv and compare.csv print them: the DOFs in
/// file units, those in `exact` (the stepped or grid DOFs, with their printed values) as given.
std::string PoseFields(const PoseVector& pose, std::span<const std::pair<Dof, double>> exact);
/// The six joint-coordinate fields of a pose (",a,b,c,d,e,f"), shortest round-trip numbers.
std::string JointCoordinateFields(const JointFrame& joint, const PoseVector& pose);

/// The progress text of a finished step, every figure rounded for people: "roll=2.5 deg  f=352.7 mm
/// DF 0.3 INV 1.9 IR -0.4 deg" (the step as path.csv prints it, f to 4 significant digits with its
/// unit, the joint angles to 0.1°; "U=12.35 mm4" for the congruence criterion), or "roll=2.5 deg  infeasible".
std::string StepProgressText(const MotionSpec& motion, const JointFrame& joint, const StepRecord& step);
/// The time left for the progress line, from the finished steps' (or nodes') own wall times only
/// (loading, set-up and resumed-run gaps do not count): their mean times the `total − seconds.size()`
/// left; 0 with none finished or none left.
double RemainingSecondsEstimate(std::span<const double> step_seconds, size_t total);
/// The time left of a loop whose items' own times are not recorded (frames, exported files, a
/// comparison's steps, stability variants), from the clock readings (s) at which items finished: the
/// mean time between finishes after the first one (`first_done` items at `first_s`; that first
/// finish also carries whatever ran before the loop: loading, the contact model, opening a video)
/// times the items left. −1 (unknown) until more than first_done items have finished; 0 with none left.
double RemainingSecondsBetweenFinishes(size_t first_done, double first_s, size_t done, double now_s, size_t total);
std::string TransformsCsv(const Scene& scene, const std::vector<StepRecord>& steps);

/// The first line of a run state (format v2).
inline constexpr std::string_view kStateHeaderLine = "# jointsynth run state v2";

/// Exact state for resuming: a "# jointsynth run state v2" header, one line per step, and a last
/// line "# checksum fnv1a64 <hex>" over every byte before it.
std::string StateText(const std::vector<StepRecord>& steps);
/// One step's line of StateText (21 fields and a newline), the unit that ParseStateText reads.
std::string StateRecordLine(const StepRecord& step);
/// `content` followed by its checksum line (how StateText ends a state). Used by StateText, and by the
/// state fuzzer to reach the line parser behind the checksum with arbitrary lines.
std::string SealStateText(std::string content);
/// The content before the checksum line that SealStateText added, once the checksum is checked.
/// Errors (line 0) say the file was cut short, changed or has no checksum, and to rerun with --force.
Expected<std::string> UnsealStateText(const std::string& text, const std::filesystem::path& file);
/// Reads StateText back, validated fully: the header, the checksum (a file cut short, edited or
/// replaced is refused), then every field of every line. A v1 state (no checksum, older
/// jointsynth) is refused with a message saying to rerun with --force. Errors name the file and line.
Expected<std::vector<StepRecord>> ParseStateText(const std::string& text, const std::filesystem::path& file);

/// The path's axis (sim/search/axis_fit.h) in the scene's anatomical frame.
AxisFit FitPathAxis(const Scene& scene, const std::vector<StepRecord>& steps);

struct RunInfo {
  std::string command;      // "simulate" | "exhaustive"
  SearchKind kind = SearchKind::kFletcherReeves;  // the command's search: run.json's "method" is ResolveMethod's for it
  std::string version;      // the tool version
  int threads = 1;
  bool cull = true;
  bool complete = true;     // false while steps remain (an interrupted or --max-steps run)
  double total_seconds = 0; // wall time of this invocation (a resumed run adds its earlier steps' seconds)
  /// run.json's "files": the FNV-1a 64 hash (16 hex digits) of each file written with it, by name
  /// (WriteRunFolder fills it for scene.toml, path.csv and transforms.csv).
  std::vector<std::pair<std::string, std::string>> file_hashes;
};

/// The hash run.json records for a file's bytes (16 hex digits of FNV-1a 64).
std::string RunFileHash(std::string_view bytes);

/// For the commands that read a finished run folder (render, plot, export): nullopt when run.json
/// records the hashes of the folder's scene.toml, path.csv and transforms.csv and each file still has
/// its hash; else an Error naming the file that disagrees (a scene.toml swapped for another scene's,
/// an edited, duplicated or emptied transforms.csv), which says to rerun the run. A folder written by
/// an older jointsynth (run.json without "files") passes unchecked.
std::optional<Error> CheckRunFolder(const std::filesystem::path& dir);

std::string RunJson(const Scene& scene, const std::vector<StepRecord>& steps, const AxisFit& axis,
                    const RunInfo& info);

/// The files of a run folder by name, in the order WriteRunFolder writes them: scene.toml, state.txt,
/// path.csv, transforms.csv, and run.json last, with the hashes of scene.toml, path.csv and
/// transforms.csv (`info.file_hashes` replaced).
std::vector<std::pair<std::string, std::string>> RunFolderTexts(const Scene& scene, const std::vector<StepRecord>& steps,
                                                                const RunInfo& info);

/// Writes RunFolderTexts into `dir` (created if needed), each file atomically, run.json last.
Expected<bool> WriteRunFolder(const std::filesystem::path& dir, const Scene& scene,
                              const std::vector<StepRecord>& steps, const RunInfo& info);

/// The lifecycle rules of a run folder (sim/run/output_folder.h): marker path.csv, resumable; --force
/// removes the earlier report (animation, poster, plots/, index.html), written only at a run's end.
OutputFolderRules RunFolderRules();

/// One line for stderr summarising the steps' warnings ("" when there are none; the command prints it
/// after its message prefix), e.g.
/// "warnings: 3 D below the V0 search's accuracy, ... (in 2 of 9 steps; per step in run.json)".
std::string WarningSummary(const std::vector<StepRecord>& steps);

/// For --resume: reads `dir`'s state.txt after checking that dir/scene.toml equals the scene's
/// resolved text (a different scene is an error naming the file).
Expected<std::vector<StepRecord>> ReadRunForResume(const std::filesystem::path& dir, const Scene& scene);

}  // namespace jointsynth
