#pragma once
// Atomic file output: write to a temporary file in the destination's folder, then rename over the
// destination, so that a crash or an error never leaves a half-written output (POSIX rename is
// atomic within one file system).

#include <filesystem>
#include <string>
#include <string_view>

#include "voxel/error.h"

namespace jointsynth {

/// A temporary sibling path of `destination` that keeps its extension(s), e.g.
/// "out/labels.nii.gz" → "out/.labels.tmp-1234-0.nii.gz" (some writers pick the format from it).
std::filesystem::path TemporarySibling(const std::filesystem::path& destination);

/// Renames `temporary` over `destination`; on failure removes `temporary` and returns an Error
/// naming the destination.
Expected<bool> CommitTemporary(const std::filesystem::path& temporary,
                               const std::filesystem::path& destination);

/// Writes `contents` to `destination` atomically. Errors name the file.
Expected<bool> WriteFileAtomic(const std::filesystem::path& destination, std::string_view contents);

}  // namespace jointsynth
