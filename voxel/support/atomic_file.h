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
#include <string>
#include <string_view>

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

/// Writes `contents` to `destination` atomically. Errors name the file.
Expected<bool> WriteFileAtomic(const std::filesystem::path& destination, std::string_view contents);

}  // namespace jointsynth
