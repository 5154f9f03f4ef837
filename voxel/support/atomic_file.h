#pragma once
// Atomic file output: write to a temporary file in the destination's folder, then rename over the
// destination, so that a crash or an error never leaves a half-written output (POSIX rename is
// atomic within one file system).
//
// Debris: every temporary handed out by TemporarySibling is registered until CommitTemporary (or
// DiscardTemporary) settles it. If the process dies on a signal it can catch (an internal error's
// abort, SIGINT, SIGTERM, SIGSEGV, ...), a handler unlinks every live temporary first, so no
// `.name.tmp-*` file is left behind; only SIGKILL can leave one.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "voxel/base/error.h"

namespace jointsynth {

/// A temporary sibling path of `destination` that keeps its extension(s), e.g.
/// "out/labels.nii.gz" → "out/.labels.tmp-1234-0.nii.gz" (some writers pick the format from it).
std::filesystem::path TemporarySibling(const std::filesystem::path& destination);

/// Removes `temporary` (if it exists) and forgets it. Use on every error path that abandons one.
void DiscardTemporary(const std::filesystem::path& temporary);

/// Renames `temporary` over `destination`; on failure removes `temporary` and returns an Error
/// naming the destination.
Expected<bool> CommitTemporary(const std::filesystem::path& temporary,
                               const std::filesystem::path& destination);

/// Writes `contents` to `destination` atomically. Every write(2) and the close are checked, so a
/// full disk or a file size limit is an Error naming `destination` ("write failed: No space left on
/// device"), and neither the destination nor a temporary is left changed or behind.
Expected<bool> WriteFileAtomic(const std::filesystem::path& destination, std::string_view contents);

/// Appends `bytes` to `path` (created if missing) for a file that grows line by line (a journal).
/// Every write is checked; on a failure the file is cut back to its size before the call and the
/// Error names it ("write failed: No space left on device"), so it never ends in part of `bytes`.
Expected<bool> AppendToFile(const std::filesystem::path& path, std::string_view bytes);

/// Creates the output folder `dir` and its missing parents. Errors are one line naming the path: a
/// symbolic link that loops ("points to itself") or dangles (naming its target), a file where a
/// folder is needed, or the system's reason (permission, read-only file system, a full disk).
Expected<bool> MakeOutputFolder(const std::filesystem::path& dir);

/// What is wrong with `path` as a place to write, when something is: a symbolic link that loops or
/// dangles. nullopt otherwise (a missing path is fine: it is to be created).
std::optional<Error> CheckOutputPath(const std::filesystem::path& path);

/// A file held in memory (a Linux memfd) for a library that writes by file name and does not report
/// a failed write (PLplot's svg driver, cairo's PNG writer): the library opens path()
/// ("/proc/self/fd/N") as any file; once it has closed it, Contents() reads back what it wrote and
/// the caller writes that with WriteFileAtomic, where a short write is seen and reported. The memory
/// is released with the object.
class MemoryFile {
 public:
  /// The memfd is labelled with destination's file name (shown in /proc); errors name `destination`.
  static Expected<MemoryFile> Create(const std::filesystem::path& destination);
  MemoryFile(MemoryFile&& other) noexcept;
  MemoryFile& operator=(MemoryFile&& other) noexcept;
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  ~MemoryFile();

  const std::string& path() const { return path_; }
  /// Everything written so far. Errors name the destination given to Create.
  Expected<std::string> Contents() const;

 private:
  MemoryFile(int fd, std::string path, std::string destination)
      : fd_(fd), path_(std::move(path)), destination_(std::move(destination)) {}
  int fd_ = -1;
  std::string path_, destination_;
};

/// Removes the temporaries (`.NAME.tmp-PID-N[.EXT]`) that a killed process (SIGKILL: no handler
/// runs) left directly in `folder` or in its subfolders up to `depth` levels down, and returns how
/// many. Only names of TemporarySibling's pattern are touched. A missing folder is not an error.
Expected<int> RemoveLeftoverTemporaries(const std::filesystem::path& folder, int depth = 2);

}  // namespace jointsynth
