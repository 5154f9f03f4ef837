// See output_folder.h.
#include "sim/run/output_folder.h"

#include <system_error>

#include "voxel/support/atomic_file.h"

namespace jointsynth {

Expected<bool> OpenOutputFolder(const std::filesystem::path& dir, const OutputFolderRules& rules, bool resume,
                                bool force) {
  if (std::optional<Error> bad = CheckOutputPath(dir)) return *bad;
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    return Error{dir.string(), 0, "", "exists and is not a folder; expected a folder to write into"};
  const std::filesystem::path marker = dir / rules.marker;
  if (std::optional<Error> bad = CheckOutputPath(marker)) return *bad;
  if (!resume && !force && std::filesystem::exists(marker, ec))
    return Error{marker.string(), 0, "",
                 "an earlier " + rules.what + " is there; pass " +
                     (rules.can_resume ? "--resume to continue it or --force to replace it" : "--force to replace it")};
  if (!resume && !force) return true;
  if (Expected<int> removed = RemoveLeftoverTemporaries(dir); !removed.ok()) return removed.error();
  if (force)
    for (const std::string& rel : rules.stale) {
      std::filesystem::remove_all(dir / rel, ec);
      if (ec) return Error{(dir / rel).string(), 0, "", "cannot remove the earlier " + rules.what + "'s file: " + ec.message()};
    }
  return true;
}

}  // namespace jointsynth
