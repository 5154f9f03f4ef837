#pragma once
// Writing rendered frames: single PNGs (libpng), H.264 MP4 (libx264 through libavcodec and
// libavformat, yuv420p), animated GIF (giflib, a palette quantised per frame), and numbered PNG
// sequences. Every file appears atomically: it is written under a temporary name in the target's
// folder (voxel/support/atomic_file.h) and renamed into place when complete, so a failed or interrupted write leaves no partial
// output (the temporary file is removed).
//
// Determinism: the same frames give byte-identical files. The H.264 encoder runs single-threaded
// with libav's bit-exact flags (x264's output depends on its thread count otherwise), the GIF
// palette comes from giflib's deterministic median cut, and PNGs carry no time stamp.
//
// Side effect: opening an MP4 sets libav's global log level to errors only, so that x264's
// statistics do not clutter stderr.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string_view>

#include "bridge/render/renderer.h"
#include "voxel/base/error.h"

namespace jointsynth {

/// Writes `image` as an 8-bit RGB PNG (alpha dropped; every rendered pixel is opaque).
/// Error (file = path) when the folder does not exist or the file cannot be written.
Expected<std::filesystem::path> WritePng(const std::filesystem::path& path, const RgbaImage& image);

/// Reads an 8-bit or 16-bit grey/RGB/RGBA PNG into RGBA (alpha 255 where the file has none).
/// Error (file = path) for a missing or malformed file.
Expected<RgbaImage> ReadPng(const std::filesystem::path& path);

enum class VideoFormat { kMp4, kGif, kPngSequence };

/// "mp4", "gif" or "png" (a numbered PNG sequence). Error (field "format") otherwise.
Expected<VideoFormat> ParseVideoFormat(std::string_view name);

struct VideoOptions {
  VideoFormat format = VideoFormat::kMp4;
  int fps = 8;        // frames per second, 1..120 (GIF delays are rounded to 1/100 s)
  int crf = 18;       // MP4: x264's constant rate factor, 0 (lossless) .. 51
  bool loop = true;   // GIF: loop forever (NETSCAPE2.0 extension)
};

struct VideoResult {
  std::filesystem::path path;  // the file written (MP4, GIF) or the folder holding the PNGs
  int frames = 0;
  int64_t bytes = 0;           // total size on disk
};

/// Streams frames into one animation. Open, AddFrame for every frame (all of the size given to
/// Open), then Finish. Destroying the writer before Finish discards everything written so far.
class VideoWriter {
 public:
  /// `path` is the output file (MP4, GIF; its folder must exist) or, for a PNG sequence, a folder
  /// that is created if missing and receives frame_00000.png, frame_00001.png, … (each written
  /// atomically). width, height ≥ 1; MP4 needs both even (yuv420p). Errors name the path (file)
  /// or the option (field "size", "fps", "crf") and say what was expected.
  static Expected<std::unique_ptr<VideoWriter>> Open(const std::filesystem::path& path, int width, int height,
                                                     const VideoOptions& options);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame; returns the number of frames written so far. Error for a frame of the
  /// wrong size (field "frame") or a failed write (file = the output path).
  Expected<int> AddFrame(const RgbaImage& frame);

  /// Completes the file and moves it into place. At least one frame must have been added
  /// (Error, field "frames", otherwise). After Finish the writer accepts nothing more.
  Expected<VideoResult> Finish();

  struct Impl;

 private:
  explicit VideoWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace jointsynth
