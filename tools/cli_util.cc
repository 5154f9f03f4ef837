#include "tools/cli_util.h"

#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstdarg>
#include <cstdio>
#include <sstream>
#include <vector>

#include "sim/run/run_files.h"
#include "tools/command.h"
#include "voxel/segmentation/seg_session.h"
#include "voxel/imaging/volume_io.h"
#include "voxel/support/format.h"

namespace jointsynth::tools {

std::filesystem::path BundledScenesDir() {
  namespace fs = std::filesystem;
  const fs::path source = JOINTSYNTH_SCENES_DIR;
  std::error_code ec;
  if (fs::is_directory(source, ec)) return source;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return source;
  const fs::path installed = exe.parent_path().parent_path() / "share" / "jointsynth" / "scenes";
  return fs::is_directory(installed, ec) ? installed : source;
}

std::optional<PoseVector> ParsePoseArgument(const std::string& text) {
  PoseVector pose;
  std::stringstream in(text);
  std::string item;
  int n = 0;
  while (std::getline(in, item, ',')) {
    if (n >= 6) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || !end || *end != '\0' || !std::isfinite(v)) return std::nullopt;
    pose[n] = DofFromFileUnit(Dof(n), v);
    ++n;
  }
  if (n != 6) return std::nullopt;
  return pose;
}

Expected<LabelImage> ReadStartLabels(const ScalarImage& image, const std::string& labels_path) {
  LabelImage labels;
  if (labels_path.empty()) {
    labels.geometry = image.geometry;
    labels.data.assign(image.data.size(), 0);
    return labels;
  }
  Expected<LabelImage> read = ReadLabelImage(labels_path);
  if (!read) return read.error();
  if (Expected<bool> ok = SegSession::CheckCompatible(image, *read); !ok) {
    Error e = ok.error();
    e.file = labels_path;
    return e;
  }
  return read;
}

namespace {

// The messages Checked() produced in this process: ExitForParse tells a bad number (exit 1) from
// CLI11's own usage errors (exit 2) by them.
std::vector<std::string>& CheckedMessages() {
  static std::vector<std::string> messages;
  return messages;
}

std::string Shown(const std::string& text) {
  if (text.size() <= 24) return text;
  return text.substr(0, 16) + "… (" + std::to_string(text.size()) + " characters)";
}

std::string ExpectedNumber(const NumberRule& rule) {
  const auto num = [](double v) { return FormatDouble(v); };
  std::string range;
  if (rule.integer) {
    range = "an integer " + num(rule.lo) + " … " + num(rule.hi);
    // "or -1 for all steps" names what -1 stands for; the label is not repeated in parentheses.
    if (rule.minus_one_all) return "expected " + range + ", or -1 for all" + (rule.what.empty() ? "" : " " + rule.what);
  } else {
    range = std::string("a finite number in ") + (rule.lo_open ? "(" : "[") + num(rule.lo) + ", " + num(rule.hi) + "]";
  }
  return "expected " + range + (rule.what.empty() ? "" : " (" + rule.what + ")");
}

}  // namespace

NumberRule CountRule(double hi, bool minus_one_all, std::string what) {
  return NumberRule{0, hi, true, minus_one_all, false, std::move(what)};
}

NumberRule ThreadsRule() { return NumberRule{1, kMaxThreads, true, false, false, "worker threads"}; }

NumberRule RealRule(double lo, double hi, std::string what, bool lo_open) {
  return NumberRule{lo, hi, false, false, lo_open, std::move(what)};
}

std::optional<std::string> CheckNumberText(const std::string& text, const NumberRule& rule) {
  if (text.empty()) return ExpectedNumber(rule) + ", got an empty value";
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  const bool whole_text = end != begin && *end == '\0' && !std::isspace(static_cast<unsigned char>(text[0]));
  if (!whole_text) return ExpectedNumber(rule) + ", got '" + Shown(text) + "', which is not a number";
  if (std::isnan(v)) return ExpectedNumber(rule) + ", got " + Shown(text);
  if (!std::isfinite(v)) return ExpectedNumber(rule) + ", got " + Shown(text) + ", which is not finite";
  if (rule.integer) {
    if (v != std::floor(v) || text.find_first_of(".eExXpP") != std::string::npos)
      return ExpectedNumber(rule) + ", got " + Shown(text) + ", which is not a whole number";
    if (rule.minus_one_all && v == -1) return std::nullopt;
  }
  if (v < rule.lo || v > rule.hi || (rule.lo_open && v == rule.lo)) return ExpectedNumber(rule) + ", got " + Shown(text);
  return std::nullopt;
}

CLI::Validator Checked(const NumberRule& rule) {
  return CLI::Validator(
      [rule](std::string& text) -> std::string {
        std::optional<std::string> bad = CheckNumberText(text, rule);
        if (!bad) return {};
        CheckedMessages().push_back(*bad);
        return *bad;
      },
      "");
}

std::optional<Error> CheckThreads(int threads) {
  if (threads >= 1 && threads <= kMaxThreads) return std::nullopt;
  return Error{"", 0, "--threads",
               "expected 1 … " + std::to_string(kMaxThreads) + " worker threads, got " + std::to_string(threads)};
}

Expected<ScalarImage> ReadFiniteScalarImage(const std::string& path) {
  Expected<ScalarImage> image = ReadScalarImage(path);
  if (!image) return image;
  const std::vector<float>& data = image->data;
  for (size_t v = 0; v < data.size(); ++v) {
    if (std::isfinite(data[v])) continue;
    const int64_t nx = image->geometry.dims.x(), ny = image->geometry.dims.y(), iv = static_cast<int64_t>(v);
    std::ostringstream msg;
    msg << "voxel (" << iv % nx << ", " << (iv / nx) % ny << ", " << iv / (nx * ny) << ") holds " << data[v]
        << "; expected finite intensities";
    return Error{path, 0, "", msg.str()};
  }
  return image;
}

int ReportError(const Error& error) {
  std::fprintf(stderr, "%s%s\n", MessagePrefix().c_str(), error.ToString().c_str());
  return kExitBadInput;
}

Expected<bool> RefuseSegmentationVolume(const std::string& in, const std::string& out, bool labels) {
  const auto seg = [](const std::string& p) {
    const std::string suffix = ".seg.nrrd";
    return p.size() >= suffix.size() && p.compare(p.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (seg(out))
    return Error{out, 0, "OUT",
                 "cannot write a .seg.nrrd: its 3D Slicer segment keys (names, colours) would be lost; write "
                 ".nrrd or .nii.gz with --labels, or re-run `jointsynth segment` on the new volume"};
  if (seg(in) && !labels)
    return Error{in, 0, "--labels", "a .seg.nrrd is a label map: pass --labels (nearest neighbour, integer labels)"};
  return true;
}

std::optional<Error> RefuseExistingOutput(const std::filesystem::path& path, bool force) {
  std::error_code ec;
  if (force || !std::filesystem::exists(path, ec)) return std::nullopt;
  if (std::filesystem::is_directory(path, ec) && std::filesystem::is_empty(path, ec)) return std::nullopt;
  return Error{path.string(), 0, "", "exists; pass --force to replace it"};
}

namespace {
std::string& Prefix() {
  static std::string prefix = "jointsynth: ";
  return prefix;
}
}  // namespace

void SetCommandName(std::string_view name) { Prefix() = "jointsynth " + std::string(name) + ": "; }

const std::string& MessagePrefix() { return Prefix(); }

void Note(const char* format, ...) {
  char buffer[4096];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  std::string line = MessagePrefix() + buffer;
  if (line.empty() || line.back() != '\n') line += '\n';
  std::fputs(line.c_str(), stderr);
}

int ExitForParse(const CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == 0) {  // --help, --version: CLI11 prints them to stdout
    app.exit(e);
    return kExitOk;
  }
  std::string what = e.what();
  while (!what.empty() && (what.back() == '\n' || what.back() == ' ')) what.pop_back();
  if (dynamic_cast<const CLI::ValidationError*>(&e) != nullptr) {
    for (const std::string& m : CheckedMessages()) {
      if (what.size() >= m.size() && what.compare(what.size() - m.size(), m.size(), m) == 0) {
        Note("%s", what.c_str());  // "--flag: expected ..., got ...": bad input, not bad usage
        return kExitBadInput;
      }
    }
  }
  Note("%s (see %s --help)", what.c_str(), app.get_name().c_str());
  return kExitUsage;
}

namespace {
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void OnStopSignal(int signal) { g_stop_signal = signal; }
}  // namespace

void InstallStopSignals() {
  struct sigaction action = {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND | SA_RESTART;  // once; then the default (terminate) again
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int StopSignal() { return g_stop_signal; }

int ExitForStopSaying(const std::string& what) {
  const int signal = g_stop_signal;
  Note("interrupted by %s: %s", signal == SIGTERM ? "SIGTERM" : "SIGINT", what.c_str());
  return 128 + signal;
}

int ExitForStop(const std::string& resume_command) {
  return ExitForStopSaying("the finished steps are written; continue with: " + resume_command);
}

std::string CommandLine(int argc, char** argv) {
  std::string line = "jointsynth";
  for (int i = 0; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const bool plain = !arg.empty() && arg.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                             "0123456789_-+=.,:/@%") == std::string_view::npos;
    line += ' ';
    if (plain) {
      line += arg;
      continue;
    }
    line += '\'';
    for (char c : arg) line += c == '\'' ? std::string("'\\''") : std::string(1, c);
    line += '\'';
  }
  return line;
}

std::string CommandLineWithForce(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string_view(argv[i]) == "--force") return CommandLine(argc, argv);
  return CommandLine(argc, argv) + " --force";
}

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), enabled_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

void ProgressBar::Update(size_t done, size_t total, const std::string& detail, double left_s) {
  if (!enabled_ || total == 0) return;
  const int width = 28;
  const int filled = static_cast<int>(width * done / total);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (!first_seen_) {
    first_seen_ = true;
    first_done_ = done;
    first_s_ = elapsed;
  }
  const double left = left_s >= 0 ? left_s : RemainingSecondsBetweenFinishes(first_done_, first_s_, done, elapsed, total);
  std::string bar(filled, '#');
  bar += std::string(width - filled, '.');
  std::string eta;
  if (left >= 0) eta.append(", left ~").append(FormatFixed(left, 1)).append("s");
  std::fprintf(stderr, "\r%s [%s] %zu/%zu  %s  elapsed %.1fs%s   ", label_.c_str(), bar.c_str(), done, total,
               detail.c_str(), elapsed, eta.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::Finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

namespace {
void ShowSteps(ProgressBar& bar, const Scene& scene, const std::vector<StepRecord>& steps, size_t total) {
  std::vector<double> seconds;
  for (const StepRecord& step : steps) seconds.push_back(step.seconds);
  bar.Update(steps.size(), total, StepProgressText(scene.spec.motion, JointFrameOf(scene), steps.back()),
             RemainingSecondsEstimate(seconds, total));
}
}  // namespace

PathProgress::PathProgress(std::string label, const Scene& scene)
    : label_(std::move(label)), scene_(scene), path_(label_) {}

void PathProgress::Sweep(const std::vector<StepRecord>& sweep, size_t total) {
  if (!sweep_) sweep_.emplace(label_ + " approach sweep");
  ShowSteps(*sweep_, scene_, sweep, total);
}

void PathProgress::Step(const std::vector<StepRecord>& steps, size_t total) {
  if (sweep_) {
    sweep_->Finish();
    sweep_.reset();
  }
  ShowSteps(path_, scene_, steps, total);
}

void PathProgress::Finish() {
  if (sweep_) sweep_->Finish();
  path_.Finish();
}

}  // namespace jointsynth::tools
