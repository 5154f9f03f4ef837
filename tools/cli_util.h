#pragma once
// Small helpers shared by the subcommands: pose parsing, error printing, the progress bar.

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "sim/scene/pose.h"
#include "sim/scene/scene.h"
#include "sim/search/path_search.h"
#include "voxel/base/error.h"
#include "voxel/imaging/volume.h"

namespace jointsynth::tools {

/// "x,y,z,roll,pitch,yaw" in mm and degrees → a PoseVector in mm and radians. nullopt if malformed.
std::optional<PoseVector> ParsePoseArgument(const std::string& text);

/// The --threads range of every command (0, -1 and 100000 must be refused, not crash).
inline constexpr int kMaxThreads = 256;
/// nullopt when 1 <= threads <= kMaxThreads; else the Error to report:
/// "--threads: expected 1 … 256 worker threads, got 0". Every command with --threads calls it.
std::optional<Error> CheckThreads(int threads);

// ---------------------------------------------------------------------------------------------------
// Numeric options, checked in one place and by one rule: an option's text is checked before CLI11
// converts it (so "", "nan", "inf", "1e400", "2.5" for a count and a 309-digit number are each named
// as what they are), then its range. Counts are whole numbers >= 0; a count that also means "no
// limit" takes -1 for that (and says so in --help); no other negative count is accepted. A bad value
// is one line, "jointsynth <command>: --flag: expected ..., got ...", and exit 1 (kExitBadInput), as
// ExitForParse prints it.

struct NumberRule {
  double lo = 0, hi = 0;       // the accepted range, both ends included
  bool integer = false;        // a whole number (counts, indices, sizes, seeds)
  bool minus_one_all = false;  // a count that also takes -1 ("all", "no limit")
  bool lo_open = false;        // lo itself is refused (e.g. a length > 0)
  std::string what;            // what the number is, e.g. "worker threads", "mm", "degrees"
};

/// The largest "stop after N" count (steps, nodes) and the largest seed an option takes.
inline constexpr double kMaxCountOption = 2147483647;  // 2^31 - 1: an int
inline constexpr double kMaxSeed = 9007199254740991;   // 2^53 - 1: exact in a double

/// A count: an integer 0 … hi, and -1 too when `minus_one_all`.
NumberRule CountRule(double hi, bool minus_one_all, std::string what);
/// --threads: 1 … kMaxThreads worker threads.
NumberRule ThreadsRule();
/// A finite real in [lo, hi] ((lo, hi] when lo_open).
NumberRule RealRule(double lo, double hi, std::string what, bool lo_open = false);

/// nullopt when `text` is a number that `rule` accepts; else the message ("expected ..., got ...").
std::optional<std::string> CheckNumberText(const std::string& text, const NumberRule& rule);
/// The CLI11 check of an option by `rule` (ExitForParse reports its failure as bad input, exit 1).
CLI::Validator Checked(const NumberRule& rule);

/// The bundled scenes (scenes/): the source tree's when it is there (JOINTSYNTH_SCENES_DIR), else
/// the installed copy beside the executable, <prefix>/share/jointsynth/scenes (cmake/Install.cmake).
std::filesystem::path BundledScenesDir();

/// Prints "jointsynth <command>: <error>" as one line on stderr and returns kExitBadInput.
int ReportError(const Error& error);

/// The label map a segmentation starts from (segment, studio): read from `labels_path` and checked
/// against `image`'s geometry (SegSession::CheckCompatible; a mismatch is reported against
/// labels_path), or all background on `image`'s geometry when labels_path is empty.
Expected<LabelImage> ReadStartLabels(const ScalarImage& image, const std::string& labels_path);

/// ReadScalarImage, refusing a volume with a NaN or infinite voxel (named by its index): slice,
/// segment and the studio would otherwise draw or threshold nonsense without a word.
Expected<ScalarImage> ReadFiniteScalarImage(const std::string& path);

/// A one-line progress bar on stderr, drawn only when stderr is a terminal.
/// SIGINT and SIGTERM ask a long command to stop after its current step (or node), once it is written:
/// InstallStopSignals sets the handlers (each fires once; a second Ctrl-C ends the process at once),
/// StopSignal() is the signal received (0: none), and ExitForStop prints
/// "interrupted by SIGINT: the finished steps are written; continue with: RESUME" and returns
/// 128 + the signal (130 for SIGINT, 143 for SIGTERM), the shells' convention.
void InstallStopSignals();
int StopSignal();
int ExitForStop(const std::string& resume_command);
/// The same for a command without --resume: "interrupted by SIGINT: <what>" (what is written, and
/// how to go on), and 128 + the signal.
int ExitForStopSaying(const std::string& what);
/// The command line as the user can type it again: "jointsynth" and each argument (argv[0] is the
/// command's name), single-quoted where the shell would split or expand it.
std::string CommandLine(int argc, char** argv);
/// CommandLine, with " --force" appended when no argument is --force: how to rerun a command whose
/// interrupted run left files that the rerun must replace.
std::string CommandLineWithForce(int argc, char** argv);


class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  /// done of total finished; `detail` is shown after the bar (e.g. "roll=2.5 f=19.8"). `left_s`: the
  /// time left (e.g. RemainingSecondsEstimate of the steps' own times); negative: estimated from the
  /// times between updates after the first (RemainingSecondsBetweenFinishes), so that what ran before
  /// the first item finished (loading, set-up) does not count; no estimate is shown until then.
  void Update(size_t done, size_t total, const std::string& detail, double left_s = -1);
  /// Ends the line (if one was drawn).
  void Finish();

 private:
  std::string label_;
  bool enabled_ = false;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  bool first_seen_ = false;  // the first Update: its time and count anchor the estimate
  size_t first_done_ = 0;
  double first_s_ = 0;
};

/// The progress of a path search (simulate, exhaustive, invivo) on stderr: a congruence path's first
/// sweep (PathSearchOptions::on_sweep_step, the approach from the scan to `from`) on its own line,
/// "<label> approach sweep", counted in the sweep's steps; then the path's steps on "<label>"'s line.
/// Each shows StepProgressText of the last step and the time left from the steps' own times.
/// `scene` is read at every update (invivo sets its motion to the path's range before the first step).
class PathProgress {
 public:
  PathProgress(std::string label, const Scene& scene);
  /// For on_sweep_step.
  void Sweep(const std::vector<StepRecord>& sweep, size_t total);
  /// For on_step: ends the sweep's line first.
  void Step(const std::vector<StepRecord>& steps, size_t total);
  /// Ends whichever line is drawn.
  void Finish();

 private:
  std::string label_;
  const Scene& scene_;
  ProgressBar path_;
  std::optional<ProgressBar> sweep_;
};

// ---------------------------------------------------------------------------------------------------
// CLI manners, the same in every command: results on stdout; progress, logs, warnings and errors on
// stderr, each line starting "jointsynth <command>: ".

/// resample and reformat cannot carry a 3D Slicer segmentation's Segment* keys: an OUT ending in
/// .seg.nrrd is refused (field "OUT"), and so is an IN ending in .seg.nrrd without --labels (its
/// labels would be interpolated as floats; field "--labels"). One-line errors naming the file.
Expected<bool> RefuseSegmentationVolume(const std::string& in, const std::string& out, bool labels);

/// --force, the same in every command that writes files: an output that is already there (a file,
/// or a folder that is not empty) is refused as "PATH: exists; pass --force to replace it" unless
/// `force`, and replaced by the command's atomic write when it is given. nullopt: go on.
std::optional<Error> RefuseExistingOutput(const std::filesystem::path& path, bool force);

/// Names the running subcommand (main does this before dispatching).
void SetCommandName(std::string_view name);
/// "jointsynth <command>: " ("jointsynth: " before a command is known).
const std::string& MessagePrefix();
/// One line on stderr: MessagePrefix(), then printf-style text, then '\n' (added if missing).
void Note(const char* format, ...) __attribute__((format(printf, 1, 2)));
/// For `catch (const CLI::ParseError& e)`: --help and --version print to stdout and give kExitOk;
/// a usage error is one prefixed line on stderr and kExitUsage.
int ExitForParse(const CLI::App& app, const CLI::ParseError& e);

}  // namespace jointsynth::tools
