#pragma once
// A simulation from start to finish (`jointsynth simulate`/`exhaustive` and the Python module's
// Scene.simulate call this one function): the step loop (sim/search/path_search.h) inside the run
// folder's lifecycle (sim/run/run_files.h):
//  - with an output folder, opened by sim/run/output_folder.h's rules (RunFolderRules): a looping or
//    dangling link or a file in its place is refused; an earlier run there (its path.csv) is refused
//    unless `resume` (continue it from state.txt: same scene, bit for bit) or `force` (replace it, and
//    remove the earlier report); either removes a killed run's temporaries; the whole folder (path.csv,
//    transforms.csv, state.txt, scene.toml, run.json) is written atomically after every step and
//    once more at the end, so an interrupted run is consistent and resumable;
//  - without one, nothing is written.
// The report (animation, plots, index.html: sim/run/run_report.h) is the caller's choice, after.

#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sim/run/run_files.h"
#include "sim/search/path_search.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct SimulationOptions {
  SearchKind kind = SearchKind::kFletcherReeves;
  int threads = 1;                          // results do not depend on it
  bool cull = true;                         // false: the plain narrow phase (--no-cull)
  int max_new_steps = -1;                   // stop after this many new steps (resumable); −1: all
  std::optional<std::filesystem::path> out; // the run folder; nullopt: nothing is written
  bool resume = false;                      // continue the run in `out` (requires out)
  bool force = false;                       // replace an earlier run in `out`
  /// When the invocation started (run.json's total_seconds counts from it; default: the call).
  std::optional<std::chrono::steady_clock::time_point> start;
  /// After the folder holds `steps` (or after each step without a folder): progress.
  std::function<void(const std::vector<StepRecord>& steps, size_t total)> on_step;
  /// Progress within a congruence path's first sweep, before its steps reach on_step
  /// (PathSearchOptions::on_sweep_step). May be empty.
  std::function<void(const std::vector<StepRecord>& sweep, size_t total)> on_sweep_step;
  /// Once, before the first new step, when `resume` found finished steps.
  std::function<void(size_t finished_steps)> on_resume;
  /// Asked before each new step (PathSearchOptions::stop_requested): true ends the run there,
  /// resumable; Simulation::stopped says so.
  std::function<bool()> stop_requested;
};

struct Simulation {
  std::vector<StepRecord> steps;  // every step so far (resumed ones first)
  RunInfo info;                   // as run.json has it (command, threads, cull, complete, seconds)
  size_t resumed_steps = 0;       // steps read back from state.txt
  bool stopped = false;           // stop_requested ended the run before its last step
};

/// Runs the scene's path (header). Errors (nothing run): resume without a folder, a folder path that
/// OpenOutputFolder refuses, an earlier run without resume or force, a folder that cannot be resumed
/// (ReadRunForResume); a folder that cannot
/// be written (the run stops at the first failed write and the error names the file).
Expected<Simulation> Simulate(const Scene& scene, const SimulationOptions& options);

}  // namespace jointsynth
