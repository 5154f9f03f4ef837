#include "tools/cli_util.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "tools/command.h"
#include "voxel/segmentation/seg_session.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth::tools {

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
  std::fprintf(stderr, "jointsynth: %s\n", error.ToString().c_str());
  return kExitBadInput;
}

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), enabled_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

void ProgressBar::Update(size_t done, size_t total, const std::string& detail) {
  if (!enabled_ || total == 0) return;
  const int width = 28;
  const int filled = static_cast<int>(width * done / total);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double left = done > 0 ? elapsed * (total - done) / done : 0;
  std::string bar(filled, '#');
  bar += std::string(width - filled, '.');
  std::fprintf(stderr, "\r%s [%s] %zu/%zu  %s  elapsed %.1fs, left ~%.1fs   ", label_.c_str(),
               bar.c_str(), done, total, detail.c_str(), elapsed, left);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::Finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace jointsynth::tools
