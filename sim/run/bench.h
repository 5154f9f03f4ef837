#pragma once
// The user-facing benchmark behind `jointsynth bench SCENE`: on the user's own scene and
// machine, it times loading (scene file, voxelisation, the contact model: blur, surfaces), one
// V0-solved evaluation at the scene's initial pose, and N steps of the path from the scene's `from`
// at its `by`, in several configurations (threads, culling), and says whether the paths agree bit
// for bit. Wall-clock figures: they include whatever else the machine is doing.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sim/scene/scene_file.h"
#include "sim/search/path_search.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct BenchConfig {
  std::string label;  // e.g. "default", "--threads 1 --no-cull"
  int threads = 1;
  bool cull = true;
};

struct BenchOptions {
  int steps = -1;                    // steps of the path to time; −1: all of them
  int evaluation_repeats = 5;        // the one evaluation is timed this often (median)
  std::vector<BenchConfig> configs;  // in order; the first is the reference for "identical"
  SceneLoadOptions load;
  /// Before each configuration is timed (its index in `configs`, their count), for progress.
  std::function<void(const BenchConfig& config, size_t index, size_t total)> on_config;
};

struct BenchCase {
  BenchConfig config;
  double load_s = 0;             // scene file + voxelising both bodies
  double model_s = 0;            // the contact model (blurred fields, surfaces, masks)
  std::string criterion;         // the scene's: "hamilton", "contact_area" or "congruence" (load solves, not V0 searches)
  double evaluation_ms = 0;      // one V0-solved (or load-solved) evaluation at the initial pose (median)
  int evaluation_overlaps = 0;   // overlap evaluations of that V0 solve
  int evaluation_layer_passes = 0;  // layer passes of that load solve
  double steps_s = 0;            // the N steps
  int steps = 0;
  int evaluations = 0;           // V0-solved evaluations in the N steps
  int64_t overlap_evaluations = 0;  // overlap calls of all the V0 searches in them
  int64_t layer_passes = 0;         // layer passes of all the load solves in them
  int64_t full_layer_passes = 0;    // of them, the full ones (the rest read an earlier pass's candidates)
  bool identical_to_first = true;   // every step's pose and f bitwise equal to the first config's
  std::vector<StepRecord> records;
};

Expected<std::vector<BenchCase>> RunBench(const std::filesystem::path& scene_file, const BenchOptions& options);

/// The table `jointsynth bench` prints (Markdown).
std::string FormatBenchTable(const std::vector<BenchCase>& cases, const std::string& scene_name);

/// What `jointsynth bench --json` prints: one JSON object (one line) with "scene", "identical" (every
/// configuration's path bitwise equal to the first's) and "configs", one object per case with its
/// label, threads, cull and the table's figures under their units' names (load_s, model_s,
/// evaluation_ms, evaluation_overlaps, evaluation_layer_passes, steps, steps_s, evaluations,
/// overlap_evaluations, layer_passes, full_layer_passes, ms_per_evaluation (null without evaluations), total_s,
/// identical_to_first); and the scene's "criterion". Unrounded.
std::string BenchJson(const std::vector<BenchCase>& cases, const std::string& scene_name);

}  // namespace jointsynth
