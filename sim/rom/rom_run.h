#pragma once
// A range-of-motion map from start to finish (`jointsynth rom` and the Python module's jointsynth.rom
// call this one function): RunRomMap (sim/rom/rom_map.h) inside the map folder's lifecycle
// (sim/rom/rom_files.h):
//  - with an output folder, opened by sim/run/output_folder.h's rules (RomFolderRules): a looping or
//    dangling link or a file in its place is refused; an earlier map there (its state.txt) is refused
//    unless `resume` (continue it: same scene and grid, bit for bit) or `force` (replace it; the
//    earlier map's plots and boundary/, written only at its end, are removed first); either removes a
//    killed run's temporaries. The whole folder is written at the start, then per node its rom.csv
//    row, its journal line and the constant-size state.txt (AppendRomNode: I/O linear in the nodes);
//    when the map is complete its region is found and the heat maps (and unless `boundary` is false,
//    boundary/) written, then the whole folder once more with the region;
//  - without one, nothing is written (the region is still found for a complete map).

#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "sim/rom/rom_files.h"
#include "sim/rom/rom_map.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct RomRunOptions {
  int threads = 1;                           // results do not depend on it
  bool cull = true;
  int max_new_nodes = -1;                    // stop after this many new nodes (resumable); −1: all
  double threshold = 0.5;                    // the region: f ≥ threshold · best f; in (0, 1]
  std::optional<std::filesystem::path> out;  // the map folder; nullopt: nothing is written
  bool resume = false, force = false;
  bool boundary = true;                      // write boundary/ (the .vtp series) of a complete map
  std::optional<std::chrono::steady_clock::time_point> start;  // default: the call
  std::function<void(const std::vector<RomNode>& nodes, size_t total)> on_node;  // after the folder is written
  std::function<void(size_t finished_nodes)> on_resume;
  std::function<bool()> stop_requested;      // RomOptions::stop_requested
};

struct RomRun {
  std::vector<RomNode> nodes;       // plan order
  std::optional<RomRegion> region;  // when the map is complete
  RomInfo info;
  int boundary_written = 0;         // boundary nodes exported
  size_t resumed_nodes = 0;
  bool stopped = false;             // stop_requested ended the map before its last node
};

/// Runs the map (header). Errors: a scene of the congruence criterion (field "motion.criterion": it
/// has no f to map), resume without a folder, a folder path that OpenOutputFolder
/// refuses, an earlier map without resume or force,
/// a folder that cannot be resumed (ReadRomForResume), a threshold outside (0, 1], a file that
/// cannot be written (the error names it).
Expected<RomRun> MapRangeOfMotion(const Scene& scene, const RomGrid& grid, const RomRunOptions& options);

}  // namespace jointsynth
