#pragma once
// The start of every command that writes a result folder (simulate, exhaustive, rom, invivo,
// compare): one rule for an earlier result, --resume, --force and a killed run's leftovers.
//  - the folder path: a symbolic link that loops or dangles, or a file where the folder should be, is
//    refused naming it (voxel/support/atomic_file.h, CheckOutputPath);
//  - an earlier result (its `marker` file, e.g. path.csv) is refused unless the command resumes it
//    or replaces it: "an earlier run is there; pass --resume to continue it or --force to replace
//    it" (without --resume where the command has none);
//  - with --resume or --force, the temporaries a killed run left (`.NAME.tmp-PID-N...`, whose process
//    is gone) are removed first; with --force also the earlier result's `stale` files, the ones written
//    only at the end of a run (plots, heat maps, boundary/), so that none outlives the new result.
// The folder itself is created by the first write (MakeOutputFolder).

#include <filesystem>
#include <string>
#include <vector>

#include "voxel/base/error.h"

namespace jointsynth {

struct OutputFolderRules {
  std::string marker;              // the file that says an earlier result is there
  std::string what = "run";        // "run", "map", "comparison", "result": in the message
  bool can_resume = true;          // the command has --resume
  std::vector<std::string> stale;  // relative paths (files or folders) that --force removes
};

/// Checks and prepares `dir` (header). Errors name the file or folder.
Expected<bool> OpenOutputFolder(const std::filesystem::path& dir, const OutputFolderRules& rules, bool resume,
                                bool force);

}  // namespace jointsynth
