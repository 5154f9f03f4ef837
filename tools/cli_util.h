#pragma once
// Small helpers shared by the subcommands: pose parsing, error printing, the progress bar.

#include <chrono>
#include <optional>
#include <string>

#include "sim/scene/pose.h"
#include "voxel/base/error.h"
#include "voxel/imaging/volume.h"

namespace jointsynth::tools {

/// "x,y,z,roll,pitch,yaw" in mm and degrees → a PoseVector in mm and radians. nullopt if malformed.
std::optional<PoseVector> ParsePoseArgument(const std::string& text);

/// The --threads range of every command (issue 13: 0, -1 and 100000 must be refused, not crash).
inline constexpr int kMaxThreads = 256;
/// nullopt when 1 <= threads <= kMaxThreads; else the Error to report:
/// "--threads: expected 1 … 256 worker threads, got 0". Every command with --threads calls it.
std::optional<Error> CheckThreads(int threads);

/// Prints "jointsynth: <error>" as one line on stderr and returns kExitBadInput.
int ReportError(const Error& error);

/// The label map a segmentation starts from (segment, studio): read from `labels_path` and checked
/// against `image`'s geometry (SegSession::CheckCompatible; a mismatch is reported against
/// labels_path), or all background on `image`'s geometry when labels_path is empty.
Expected<LabelImage> ReadStartLabels(const ScalarImage& image, const std::string& labels_path);

/// ReadScalarImage, refusing a volume with a NaN or infinite voxel (named by its index): slice,
/// segment and the studio would otherwise draw or threshold nonsense without a word.
Expected<ScalarImage> ReadFiniteScalarImage(const std::string& path);

/// A one-line progress bar on stderr, drawn only when stderr is a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  /// done of total finished; `detail` is shown after the bar (e.g. "roll=2.5 f=19.8").
  void Update(size_t done, size_t total, const std::string& detail);
  /// Ends the line (if one was drawn).
  void Finish();

 private:
  std::string label_;
  bool enabled_ = false;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace jointsynth::tools
