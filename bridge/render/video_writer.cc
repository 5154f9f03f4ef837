// PNG, MP4 and GIF writers. See video_writer.h. libav and giflib stay inside this file; PNGs go
// through the project's one PNG path (voxel/imaging/png_io.h).
#include "bridge/render/video_writer.h"

#include "voxel/support/atomic_file.h"
#include "voxel/imaging/png_io.h"

#include <gif_lib.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>
#include <vector>

#include "bridge/render/shared_library.h"

namespace jointsynth {
namespace {

// The FFmpeg entry points this file calls, resolved from its four libraries on the first MP4
// (bridge/render/shared_library.h: linked normally, FFmpeg and its codecs cost every process 52 ms at
// start-up), and called as ffmpeg->avcodec_open2(…) as in renderer.cc. GIF and PNG output never
// load them.
#define JOINTSYNTH_FFMPEG_FUNCTIONS(X) \
  X(av_frame_alloc) \
  X(av_frame_free) \
  X(av_frame_get_buffer) \
  X(av_frame_make_writable) \
  X(av_interleaved_write_frame) \
  X(av_log_set_level) \
  X(av_opt_set) \
  X(av_packet_alloc) \
  X(av_packet_free) \
  X(av_packet_rescale_ts) \
  X(av_packet_unref) \
  X(av_strerror) \
  X(av_write_trailer) \
  X(avcodec_alloc_context3) \
  X(avcodec_find_encoder_by_name) \
  X(avcodec_free_context) \
  X(avcodec_open2) \
  X(avcodec_parameters_from_context) \
  X(avcodec_receive_packet) \
  X(avcodec_send_frame) \
  X(avformat_alloc_output_context2) \
  X(avformat_free_context) \
  X(avformat_new_stream) \
  X(avformat_write_header) \
  X(avio_closep) \
  X(avio_open) \
  X(sws_freeContext) \
  X(sws_getContext) \
  X(sws_scale)

struct FfmpegApi {
  JOINTSYNTH_FFMPEG_FUNCTIONS(JOINTSYNTH_SHARED_FIELD)
};

const FfmpegApi* ffmpeg = nullptr;  // set once, by LoadFfmpeg, before any call through it

// Loads the four libraries and every entry point once per process (a function-local static). Each
// symbol is looked up in the libraries in turn (SharedLibraries::Find); FFmpeg's names are unique
// across them.
Expected<const FfmpegApi*> LoadFfmpeg() {
  static const Expected<const FfmpegApi*> loaded = []() -> Expected<const FfmpegApi*> {
    static FfmpegApi api;
    const Expected<SharedLibraries> opened =
        OpenSharedLibraries({JOINTSYNTH_AVFORMAT_SONAME, JOINTSYNTH_AVCODEC_SONAME, JOINTSYNTH_SWSCALE_SONAME,
                             JOINTSYNTH_AVUTIL_SONAME},
                            "MP4 encoding (FFmpeg)");
    if (!opened.ok()) return opened.error();
    const SharedLibraries& libraries = *opened;
    JOINTSYNTH_FFMPEG_FUNCTIONS(JOINTSYNTH_SHARED_RESOLVE)
    ffmpeg = &api;
    return &api;
  }();
  return loaded;
}

Error FileError(const std::filesystem::path& path, const std::string& message) {
  return Error{path.string(), 0, "", message};
}

std::string AvError(int code) {
  char buffer[AV_ERROR_MAX_STRING_SIZE] = {};
  ffmpeg->av_strerror(code, buffer, sizeof buffer);
  return buffer;
}

// Removes a temporary file unless released.
class TempFile {
 public:
  explicit TempFile(std::filesystem::path p) : path_(std::move(p)) {}
  ~TempFile() {
    if (!path_.empty()) DiscardTemporary(path_);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::filesystem::path& path() const { return path_; }
  void Release() { path_.clear(); }  // after it was renamed into place

 private:
  std::filesystem::path path_;
};

Expected<int64_t> Commit(TempFile& temp, const std::filesystem::path& target) {
  Expected<bool> committed = CommitTemporary(temp.path(), target);
  if (!committed) return committed.error();
  temp.Release();
  std::error_code ec;
  const auto size = std::filesystem::file_size(target, ec);
  return ec ? int64_t{0} : static_cast<int64_t>(size);
}

int FrameDelayCentiseconds(int fps) { return std::max(1, static_cast<int>(std::lround(100.0 / fps))); }

}  // namespace

Expected<std::filesystem::path> WritePng(const std::filesystem::path& path, const RgbaImage& image) {
  JOINTSYNTH_DEMAND(image.width > 0 && image.height > 0 &&
                    image.rgba.size() == static_cast<size_t>(image.width) * image.height * 4);
  Expected<bool> written = WritePngFile(path.string(), image.rgba.data(), image.width, image.height, 4);
  if (!written) return written.error();
  return path;
}

Expected<RgbaImage> ReadPng(const std::filesystem::path& path) {
  Expected<PngRgba> read = ReadPngRgba(path.string());
  if (!read) return read.error();
  RgbaImage out;
  out.width = read->width;
  out.height = read->height;
  out.rgba = std::move(read->rgba);
  return out;
}

Expected<VideoFormat> ParseVideoFormat(std::string_view name) {
  if (name == "mp4") return VideoFormat::kMp4;
  if (name == "gif") return VideoFormat::kGif;
  if (name == "png") return VideoFormat::kPngSequence;
  return Error{"", 0, "format", "unknown format '" + std::string(name) + "'; expected mp4, gif or png"};
}

struct VideoWriter::Impl {
  std::filesystem::path path;
  int width = 0, height = 0;
  VideoOptions options;
  int frames = 0;
  bool finished = false;
  int64_t png_bytes = 0;
  bool png_folder_created = false;  // the PNG sequence's folder was made by Open
  std::unique_ptr<TempFile> temp;  // MP4 and GIF

  // MP4
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  SwsContext* sws = nullptr;
  AVFrame* yuv = nullptr;
  AVPacket* packet = nullptr;
  bool header_written = false;

  // GIF
  GifFileType* gif = nullptr;
  std::vector<GifByteType> red, green, blue, indices;

  ~Impl() { Discard(); }

  // Closes everything; the temporary file (if any) is removed. Safe to call twice.
  void Discard() {
    if (gif) {
      int err = 0;
      EGifCloseFile(gif, &err);
    }
    if (ffmpeg) {  // FFmpeg's objects exist only once it is loaded (an MP4 was opened)
      if (format) {
        if (format->pb) ffmpeg->avio_closep(&format->pb);
        ffmpeg->avformat_free_context(format);
      }
      format = nullptr;
      ffmpeg->avcodec_free_context(&codec);
      ffmpeg->sws_freeContext(sws);
      sws = nullptr;
      ffmpeg->av_frame_free(&yuv);
      ffmpeg->av_packet_free(&packet);
    }
    gif = nullptr;
    temp.reset();  // removes the file unless it was committed
    // A PNG sequence that did not finish (a failed write, the writer destroyed early): its frames
    // are removed, and its folder if Open made it, so no partial sequence is left.
    if (options.format == VideoFormat::kPngSequence && !finished) {
      std::error_code ec;
      for (int k = 0; k < frames; ++k) std::filesystem::remove(PngFramePath(k), ec);
      if (png_folder_created) std::filesystem::remove(path, ec);  // only if empty
      frames = 0;
    }
  }

  Expected<bool> DrainPackets() {
    for (;;) {
      const int r = ffmpeg->avcodec_receive_packet(codec, packet);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return true;
      if (r < 0) return FileError(path, "H.264 encoding failed: " + AvError(r));
      // One frame each: without a duration the MP4 edit list ends at the last frame's start, and
      // demuxers drop that frame.
      if (packet->duration == 0) packet->duration = 1;
      ffmpeg->av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      const int w = ffmpeg->av_interleaved_write_frame(format, packet);
      ffmpeg->av_packet_unref(packet);
      if (w < 0) return FileError(path, "MP4 write failed: " + AvError(w));
    }
  }

  Expected<bool> OpenMp4() {
    if (Expected<const FfmpegApi*> api = LoadFfmpeg(); !api.ok()) return api.error();
    ffmpeg->av_log_set_level(AV_LOG_ERROR);
    const AVCodec* encoder = ffmpeg->avcodec_find_encoder_by_name("libx264");
    if (!encoder) return FileError(path, "libavcodec has no libx264 encoder (install libavcodec-extra or a build with x264)");
    if (ffmpeg->avformat_alloc_output_context2(&format, nullptr, "mp4", nullptr) < 0 || !format)
      return FileError(path, "libavformat has no mp4 muxer");
    format->flags |= AVFMT_FLAG_BITEXACT;
    stream = ffmpeg->avformat_new_stream(format, nullptr);
    codec = ffmpeg->avcodec_alloc_context3(encoder);
    if (!stream || !codec) return FileError(path, "out of memory setting up the encoder");
    codec->width = width;
    codec->height = height;
    codec->time_base = AVRational{1, options.fps};
    codec->framerate = AVRational{options.fps, 1};
    codec->pix_fmt = AV_PIX_FMT_YUV420P;
    codec->gop_size = 4 * options.fps;
    codec->thread_count = 1;  // x264's output depends on its thread count
    codec->flags |= AV_CODEC_FLAG_BITEXACT;
    if (format->oformat->flags & AVFMT_GLOBALHEADER) codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    ffmpeg->av_opt_set(codec->priv_data, "preset", "medium", 0);
    ffmpeg->av_opt_set(codec->priv_data, "crf", std::to_string(options.crf).c_str(), 0);
    if (const int r = ffmpeg->avcodec_open2(codec, encoder, nullptr); r < 0)
      return FileError(path, "cannot open the H.264 encoder: " + AvError(r));
    if (ffmpeg->avcodec_parameters_from_context(stream->codecpar, codec) < 0)
      return FileError(path, "cannot set the stream parameters");
    stream->time_base = codec->time_base;
    if (const int r = ffmpeg->avio_open(&format->pb, temp->path().c_str(), AVIO_FLAG_WRITE); r < 0)
      return FileError(path, "cannot open for writing: " + AvError(r));
    if (const int r = ffmpeg->avformat_write_header(format, nullptr); r < 0)
      return FileError(path, "cannot write the MP4 header: " + AvError(r));
    header_written = true;
    sws = ffmpeg->sws_getContext(width, height, AV_PIX_FMT_RGBA, width, height, AV_PIX_FMT_YUV420P,
                                 SWS_BICUBIC | SWS_ACCURATE_RND | SWS_BITEXACT, nullptr, nullptr, nullptr);
    yuv = ffmpeg->av_frame_alloc();
    packet = ffmpeg->av_packet_alloc();
    if (!sws || !yuv || !packet) return FileError(path, "out of memory setting up the encoder");
    yuv->format = AV_PIX_FMT_YUV420P;
    yuv->width = width;
    yuv->height = height;
    if (ffmpeg->av_frame_get_buffer(yuv, 0) < 0) return FileError(path, "out of memory for a frame");
    return true;
  }

  Expected<bool> AddMp4(const RgbaImage& frame) {
    if (ffmpeg->av_frame_make_writable(yuv) < 0) return FileError(path, "frame buffer not writable");
    const uint8_t* src[1] = {frame.rgba.data()};
    const int stride[1] = {4 * width};
    ffmpeg->sws_scale(sws, src, stride, 0, height, yuv->data, yuv->linesize);
    yuv->pts = frames;
    if (const int r = ffmpeg->avcodec_send_frame(codec, yuv); r < 0) return FileError(path, "H.264 encoding failed: " + AvError(r));
    return DrainPackets();
  }

  Expected<bool> FinishMp4() {
    if (const int r = ffmpeg->avcodec_send_frame(codec, nullptr); r < 0) return FileError(path, "H.264 flush failed: " + AvError(r));
    Expected<bool> drained = DrainPackets();
    if (!drained) return drained;
    if (const int r = ffmpeg->av_write_trailer(format); r < 0) return FileError(path, "cannot finish the MP4: " + AvError(r));
    if (ffmpeg->avio_closep(&format->pb) < 0) return FileError(path, "cannot close the file");
    return true;
  }

  Expected<bool> OpenGif() {
    int err = 0;
    gif = EGifOpenFileName(temp->path().c_str(), false, &err);
    if (!gif) return FileError(path, std::string("cannot open for writing: ") + GifErrorString(err));
    EGifSetGifVersion(gif, true);
    if (EGifPutScreenDesc(gif, width, height, 8, 0, nullptr) == GIF_ERROR)
      return FileError(path, std::string("GIF write failed: ") + GifErrorString(gif->Error));
    if (options.loop) {
      const GifByteType app[11] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
      const GifByteType loop[3] = {1, 0, 0};  // sub-block 1, loop count 0 = forever
      if (EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
          EGifPutExtensionBlock(gif, sizeof app, app) == GIF_ERROR ||
          EGifPutExtensionBlock(gif, sizeof loop, loop) == GIF_ERROR || EGifPutExtensionTrailer(gif) == GIF_ERROR)
        return FileError(path, std::string("GIF write failed: ") + GifErrorString(gif->Error));
    }
    const size_t n = static_cast<size_t>(width) * height;
    red.resize(n);
    green.resize(n);
    blue.resize(n);
    indices.resize(n);
    return true;
  }

  Expected<bool> AddGif(const RgbaImage& frame) {
    const size_t n = static_cast<size_t>(width) * height;
    for (size_t i = 0; i < n; ++i) {
      red[i] = frame.rgba[4 * i];
      green[i] = frame.rgba[4 * i + 1];
      blue[i] = frame.rgba[4 * i + 2];
    }
    int colours = 256;
    GifColorType palette[256] = {};
    if (GifQuantizeBuffer(width, height, &colours, red.data(), green.data(), blue.data(), indices.data(), palette) ==
        GIF_ERROR)
      return FileError(path, "GIF colour quantisation failed");
    // A colour map's size must be a power of two; unused entries stay black.
    ColorMapObject* map = GifMakeMapObject(256, palette);
    if (!map) return FileError(path, "out of memory for a GIF palette");
    GraphicsControlBlock gcb{};
    gcb.DisposalMode = DISPOSE_DO_NOT;
    gcb.DelayTime = FrameDelayCentiseconds(options.fps);
    gcb.TransparentColor = NO_TRANSPARENT_COLOR;
    GifByteType ext[4];
    const size_t ext_len = EGifGCBToExtension(&gcb, ext);
    bool ok = EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(ext_len), ext) != GIF_ERROR &&
              EGifPutImageDesc(gif, 0, 0, width, height, false, map) != GIF_ERROR;
    for (int y = 0; ok && y < height; ++y)
      ok = EGifPutLine(gif, &indices[static_cast<size_t>(y) * width], width) != GIF_ERROR;
    GifFreeMapObject(map);
    if (!ok) return FileError(path, std::string("GIF write failed: ") + GifErrorString(gif->Error));
    return true;
  }

  Expected<bool> FinishGif() {
    int err = 0;
    const int r = EGifCloseFile(gif, &err);
    gif = nullptr;  // freed by EGifCloseFile even on failure
    if (r == GIF_ERROR) return FileError(path, std::string("cannot finish the GIF: ") + GifErrorString(err));
    return true;
  }

  std::filesystem::path PngFramePath(int index) const {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", index);
    return path / name;
  }
};

VideoWriter::VideoWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VideoWriter::~VideoWriter() = default;

Expected<std::unique_ptr<VideoWriter>> VideoWriter::Open(const std::filesystem::path& path, int width, int height,
                                                         const VideoOptions& options) {
  if (width < 1 || height < 1)
    return Error{"", 0, "size", "expected a positive frame size, got " + std::to_string(width) + "x" + std::to_string(height)};
  if (options.format == VideoFormat::kMp4 && (width % 2 || height % 2))
    return Error{"", 0, "size", "MP4 (yuv420p) needs an even width and height, got " + std::to_string(width) + "x" +
                                    std::to_string(height)};
  if (options.fps < 1 || options.fps > 120)
    return Error{"", 0, "fps", "expected 1..120 frames per second, got " + std::to_string(options.fps)};
  if (options.crf < 0 || options.crf > 51)
    return Error{"", 0, "crf", "expected a constant rate factor in 0..51, got " + std::to_string(options.crf)};
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->width = width;
  impl->height = height;
  impl->options = options;
  if (options.format == VideoFormat::kPngSequence) {
    std::error_code ec;
    impl->png_folder_created = !std::filesystem::exists(path, ec);
    std::filesystem::create_directories(path, ec);
    if (ec || !std::filesystem::is_directory(path))
      return FileError(path, "cannot create the frame folder" + (ec ? ": " + ec.message() : std::string()));
  } else {
    const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
    if (!std::filesystem::is_directory(folder)) return FileError(path, "the folder does not exist");
    impl->temp = std::make_unique<TempFile>(TemporarySibling(path));
    Expected<bool> opened = options.format == VideoFormat::kMp4 ? impl->OpenMp4() : impl->OpenGif();
    if (!opened) return opened.error();
  }
  return std::unique_ptr<VideoWriter>(new VideoWriter(std::move(impl)));
}

Expected<int> VideoWriter::AddFrame(const RgbaImage& frame) {
  Impl& im = *impl_;
  JOINTSYNTH_DEMAND(!im.finished);
  if (frame.width != im.width || frame.height != im.height ||
      frame.rgba.size() != static_cast<size_t>(im.width) * im.height * 4)
    return Error{"", 0, "frame", "frame " + std::to_string(im.frames) + " is " + std::to_string(frame.width) + "x" +
                                     std::to_string(frame.height) + ", expected " + std::to_string(im.width) + "x" +
                                     std::to_string(im.height)};
  Expected<bool> added = true;
  switch (im.options.format) {
    case VideoFormat::kMp4: added = im.AddMp4(frame); break;
    case VideoFormat::kGif: added = im.AddGif(frame); break;
    case VideoFormat::kPngSequence: {
      const std::filesystem::path file = im.PngFramePath(im.frames);
      Expected<std::filesystem::path> written = WritePng(file, frame);
      if (!written) {
        im.Discard();
        return written.error();
      }
      std::error_code ec;
      im.png_bytes += static_cast<int64_t>(std::filesystem::file_size(file, ec));
      break;
    }
  }
  if (!added) return added.error();
  return ++im.frames;
}

Expected<VideoResult> VideoWriter::Finish() {
  Impl& im = *impl_;
  JOINTSYNTH_DEMAND(!im.finished);
  im.finished = true;
  if (im.frames == 0) {
    im.Discard();
    return Error{"", 0, "frames", "no frames were added; nothing written"};
  }
  VideoResult result;
  result.path = im.path;
  result.frames = im.frames;
  if (im.options.format == VideoFormat::kPngSequence) {
    result.bytes = im.png_bytes;
    return result;
  }
  Expected<bool> done = im.options.format == VideoFormat::kMp4 ? im.FinishMp4() : im.FinishGif();
  if (!done) {
    im.Discard();
    return done.error();
  }
  Expected<int64_t> bytes = Commit(*im.temp, im.path);
  im.Discard();
  if (!bytes) return bytes.error();
  result.bytes = *bytes;
  return result;
}

}  // namespace jointsynth
