#pragma once
// The files of a run folder (DESIGN §9, §15):
//  - path.csv: one row per step. Header
//      step,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,volume_mm3,D_mm,area_mm2,f,iterations,evaluations,stop_reason,seconds
//    `step` is the stepped DOF's value (mm or degrees); pose columns are relative to the scene's
//    placement, in the motion frame; an infeasible step has empty pose and measure fields.
//    Numbers are printed in the shortest form that reads back to the same double.
//  - transforms.csv: `step,m00,m01,...,m33`: the rigid motion (row-major 4×4, world mm) applied to the
//    moving body's placed geometry at each feasible step, for ParaView, OpenSim or MATLAB.
//  - run.json: the resolved scene, the tool version, the search, totals and timings, and the axis:
//    "axis": {"direction": [..], "point_mm": [..], "inclination_deg": .., "deviation_deg": .., ...}.
//  - scene.toml: the fully resolved scene (absolute paths), so that `render`/`plot`/`export` can
//    rebuild the bodies, and `--resume` can check that the scene has not changed.
//  - state.txt: every step's full pose and measures as exact hexadecimal floats, so that `--resume`
//    continues bit for bit (path.csv's degrees do not round-trip radians exactly).
// Every file is written atomically (temp + rename) after each step, so an interrupted run leaves a
// consistent folder that `--resume` continues.

#include <filesystem>
#include <string>
#include <vector>

#include "sim/search/axis_fit.h"
#include "sim/search/path_search.h"
#include "voxel/base/error.h"

namespace jointsynth {

inline constexpr const char* kPathCsvHeader =
    "step,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,volume_mm3,D_mm,area_mm2,f,iterations,"
    "evaluations,stop_reason,seconds,decision";

/// The shortest decimal text that reads back to exactly `value` (std::to_chars).
std::string FormatDouble(double value);

std::string PathCsv(const MotionSpec& motion, const std::vector<StepRecord>& steps);
std::string TransformsCsv(const Scene& scene, const std::vector<StepRecord>& steps);

/// Exact state for resuming: a "# jointsynth run state v2" header, one line per step, and a last
/// line "# checksum fnv1a64 <hex>" over every byte before it.
std::string StateText(const std::vector<StepRecord>& steps);
/// Reads StateText back, validated fully: the header, the checksum (a file cut short, edited or
/// replaced is refused), then every field of every line. A v1 state (no checksum, older
/// jointsynth) is refused with a message saying to rerun with --force. Errors name the file and line.
Expected<std::vector<StepRecord>> ParseStateText(const std::string& text, const std::filesystem::path& file);

/// The path's axis (sim/axis_fit.h) in the scene's anatomical frame.
AxisFit FitPathAxis(const Scene& scene, const std::vector<StepRecord>& steps);

struct RunInfo {
  std::string command;      // "simulate" | "exhaustive"
  std::string version;      // the tool version
  int threads = 1;
  bool cull = true;
  bool complete = true;     // false while steps remain (an interrupted or --max-steps run)
  double total_seconds = 0; // wall time of this invocation (a resumed run adds its earlier steps' seconds)
};

std::string RunJson(const Scene& scene, const std::vector<StepRecord>& steps, const AxisFit& axis,
                    const RunInfo& info);

/// Writes path.csv, transforms.csv, state.txt, scene.toml and run.json into `dir` (created if
/// needed), each atomically.
Expected<bool> WriteRunFolder(const std::filesystem::path& dir, const Scene& scene,
                              const std::vector<StepRecord>& steps, const RunInfo& info);

/// For --resume: reads `dir`'s state.txt after checking that dir/scene.toml equals the scene's
/// resolved text (a different scene is an error naming the file).
Expected<std::vector<StepRecord>> ReadRunForResume(const std::filesystem::path& dir, const Scene& scene);

}  // namespace jointsynth
