#pragma once
// Reading a user's input file whole, safely: refuse what is not a regular file (a directory, a
// device such as /dev/zero, a FIFO, a socket) and anything larger than a cap, before reading a byte
// of it, so that a mistyped path can neither hang a reader nor exhaust memory. Every reader of a
// user's file (scenes, meshes, ops scripts, run state, kinematics) goes through here.

#include <cstdint>
#include <filesystem>
#include <string>

#include "voxel/base/error.h"

namespace jointsynth {

inline constexpr int64_t kMiB = int64_t{1} << 20;
/// The caps, by kind of file: generous for real data, small enough to fail fast.
inline constexpr int64_t kMaxSceneFileBytes = 1 * kMiB;
inline constexpr int64_t kMaxKinematicsFileBytes = 64 * kMiB;
inline constexpr int64_t kMaxMeshFileBytes = 2048 * kMiB;
inline constexpr int64_t kMaxScriptFileBytes = 16 * kMiB;
inline constexpr int64_t kMaxStateFileBytes = 256 * kMiB;

/// Why `path` cannot be read as an input file of at most `cap_bytes`, or an empty string when it
/// can: "no such file", "is a directory, not a <what>", "is not a regular file (a device, FIFO or
/// socket)", "is N bytes, more than the cap of M bytes for a <what>". `what` names the kind of
/// file for the messages, e.g. "scene file".
std::string InputFileProblem(const std::filesystem::path& path, int64_t cap_bytes, const std::string& what);

/// The whole content of the regular file `path` (at most `cap_bytes`). Errors (line 0) name the
/// file: see InputFileProblem; also a read error, or a file that grew past the cap while read.
Expected<std::string> ReadRegularFile(const std::filesystem::path& path, int64_t cap_bytes,
                                      const std::string& what = "file");

/// "1 MiB", "64 MiB", "2 GiB", or bytes when not a whole number of MiB.
std::string FormatByteCount(int64_t bytes);

}  // namespace jointsynth
