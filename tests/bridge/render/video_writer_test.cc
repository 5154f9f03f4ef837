// Tests for bridge/render/video_writer.h: files decode back (libavformat/libavcodec for MP4, giflib for
// GIF, libpng for PNG) with the right frame count, size and colours; writes are atomic and
// deterministic; bad options are errors.
#include "bridge/render/video_writer.h"

#include <gtest/gtest.h>

#include <gif_lib.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
}

#include <fstream>
#include <iterator>

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

class VideoWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("jointsynth_video_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Only these names in the folder (no temporary left behind).
  std::vector<std::string> Listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

// Frame k: left half a flat colour that changes with k, right half grey; a white bar at row k.
RgbaImage TestFrame(int w, int h, int k) {
  RgbaImage img{w, h, std::vector<uint8_t>(static_cast<size_t>(w) * h * 4, 255)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &img.rgba[4 * (static_cast<size_t>(y) * w + x)];
      if (x < w / 2) {
        p[0] = static_cast<uint8_t>(40 * k);
        p[1] = static_cast<uint8_t>(200 - 30 * k);
        p[2] = 90;
      } else {
        p[0] = p[1] = p[2] = 128;
      }
      if (y == k) p[0] = p[1] = p[2] = 255;
    }
  return img;
}

Expected<VideoResult> WriteFrames(const fs::path& path, VideoFormat format, int w, int h, int n) {
  VideoOptions o;
  o.format = format;
  o.fps = 10;
  Expected<std::unique_ptr<VideoWriter>> writer = VideoWriter::Open(path, w, h, o);
  if (!writer) return writer.error();
  for (int k = 0; k < n; ++k) {
    Expected<int> added = (*writer)->AddFrame(TestFrame(w, h, k));
    if (!added) return added.error();
  }
  return (*writer)->Finish();
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

struct Decoded {
  int frames = 0, width = 0, height = 0;
  std::string codec;
  std::vector<uint8_t> first_luma;  // Y plane of frame 0, row-major
};

Decoded DecodeVideo(const fs::path& path) {
  Decoded d;
  AVFormatContext* fmt = nullptr;
  if (avformat_open_input(&fmt, path.c_str(), nullptr, nullptr) < 0) return d;
  avformat_find_stream_info(fmt, nullptr);
  const int s = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (s < 0) {
    avformat_close_input(&fmt);
    return d;
  }
  const AVCodec* codec = avcodec_find_decoder(fmt->streams[s]->codecpar->codec_id);
  d.codec = codec ? codec->name : "";
  AVCodecContext* ctx = avcodec_alloc_context3(codec);
  avcodec_parameters_to_context(ctx, fmt->streams[s]->codecpar);
  avcodec_open2(ctx, codec, nullptr);
  AVPacket* pkt = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  const auto receive = [&] {
    while (avcodec_receive_frame(ctx, frame) == 0) {
      if (d.frames == 0) {
        d.width = frame->width;
        d.height = frame->height;
        for (int y = 0; y < frame->height; ++y)
          d.first_luma.insert(d.first_luma.end(), frame->data[0] + y * frame->linesize[0],
                              frame->data[0] + y * frame->linesize[0] + frame->width);
      }
      ++d.frames;
    }
  };
  while (av_read_frame(fmt, pkt) >= 0) {
    if (pkt->stream_index == s) {
      avcodec_send_packet(ctx, pkt);
      receive();
    }
    av_packet_unref(pkt);
  }
  avcodec_send_packet(ctx, nullptr);
  receive();
  av_frame_free(&frame);
  av_packet_free(&pkt);
  avcodec_free_context(&ctx);
  avformat_close_input(&fmt);
  return d;
}

TEST_F(VideoWriterTest, Mp4DecodesWithTheRightFrameCountAndSize) {
  const fs::path out = dir_ / "a.mp4";
  Expected<VideoResult> r = WriteFrames(out, VideoFormat::kMp4, 64, 48, 7);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->frames, 7);
  EXPECT_EQ(r->bytes, static_cast<int64_t>(fs::file_size(out)));
  EXPECT_EQ(Listing(), std::vector<std::string>{"a.mp4"});
  const Decoded d = DecodeVideo(out);
  EXPECT_EQ(d.codec, "h264");
  EXPECT_EQ(d.frames, 7);
  EXPECT_EQ(d.width, 64);
  EXPECT_EQ(d.height, 48);
  // Frame 0's grey right half decodes to luma ≈ 128 (BT.601 limited range: 16 + 219·128/255 ≈ 126).
  ASSERT_EQ(d.first_luma.size(), 64u * 48u);
  EXPECT_NEAR(d.first_luma[24 * 64 + 48], 126, 4);
}

TEST_F(VideoWriterTest, Mp4IsDeterministic) {
  ASSERT_TRUE(WriteFrames(dir_ / "a.mp4", VideoFormat::kMp4, 64, 48, 5).ok());
  ASSERT_TRUE(WriteFrames(dir_ / "b.mp4", VideoFormat::kMp4, 64, 48, 5).ok());
  EXPECT_EQ(ReadAll(dir_ / "a.mp4"), ReadAll(dir_ / "b.mp4"));
}

TEST_F(VideoWriterTest, GifDecodesWithTheRightFramesColoursAndDelay) {
  const fs::path out = dir_ / "a.gif";
  Expected<VideoResult> r = WriteFrames(out, VideoFormat::kGif, 40, 30, 5);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(Listing(), std::vector<std::string>{"a.gif"});
  int err = 0;
  GifFileType* gif = DGifOpenFileName(out.c_str(), &err);
  ASSERT_NE(gif, nullptr);
  ASSERT_EQ(DGifSlurp(gif), GIF_OK);
  EXPECT_EQ(gif->SWidth, 40);
  EXPECT_EQ(gif->SHeight, 30);
  ASSERT_EQ(gif->ImageCount, 5);
  for (int k = 0; k < gif->ImageCount; ++k) {
    const SavedImage& im = gif->SavedImages[k];
    EXPECT_EQ(im.ImageDesc.Width, 40);
    EXPECT_EQ(im.ImageDesc.Height, 30);
    const ColorMapObject* map = im.ImageDesc.ColorMap ? im.ImageDesc.ColorMap : gif->SColorMap;
    ASSERT_NE(map, nullptr);
    // Three flat colours per frame: quantisation keeps each within a few levels (5-bit histogram).
    const RgbaImage src = TestFrame(40, 30, k);
    for (const auto& [x, y] : {std::pair{5, 20}, std::pair{30, 20}, std::pair{30, k}}) {
      const GifColorType c = map->Colors[im.RasterBits[y * 40 + x]];
      const uint8_t* s = src.Pixel(x, y);
      EXPECT_NEAR(c.Red, s[0], 8) << k;
      EXPECT_NEAR(c.Green, s[1], 8) << k;
      EXPECT_NEAR(c.Blue, s[2], 8) << k;
    }
    GraphicsControlBlock gcb;
    ASSERT_EQ(DGifSavedExtensionToGCB(gif, k, &gcb), GIF_OK);
    EXPECT_EQ(gcb.DelayTime, 10);  // 1/10 s at 10 fps
  }
  DGifCloseFile(gif, &err);
  EXPECT_EQ(ReadAll(out), (WriteFrames(dir_ / "b.gif", VideoFormat::kGif, 40, 30, 5), ReadAll(dir_ / "b.gif")));
}

TEST_F(VideoWriterTest, PngSequenceRoundTripsExactly) {
  const fs::path out = dir_ / "frames";
  Expected<VideoResult> r = WriteFrames(out, VideoFormat::kPngSequence, 33, 17, 3);  // odd sizes are fine
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->frames, 3);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"frame_00000.png", "frame_00001.png", "frame_00002.png"}));
  for (int k = 0; k < 3; ++k) {
    Expected<RgbaImage> back = ReadPng(out / names[k]);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->rgba, TestFrame(33, 17, k).rgba);
  }
}

TEST_F(VideoWriterTest, AbandonedWriterLeavesNothing) {
  {
    VideoOptions o;
    o.format = VideoFormat::kMp4;
    auto w = VideoWriter::Open(dir_ / "a.mp4", 64, 48, o);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE((*w)->AddFrame(TestFrame(64, 48, 0)).ok());
    o.format = VideoFormat::kGif;
    auto g = VideoWriter::Open(dir_ / "a.gif", 64, 48, o);
    ASSERT_TRUE(g.ok());
    ASSERT_TRUE((*g)->AddFrame(TestFrame(64, 48, 0)).ok());
    EXPECT_EQ(Listing().size(), 2u) << "two temporaries while writing";
  }
  EXPECT_TRUE(Listing().empty());
}

TEST_F(VideoWriterTest, BadOptionsAndFramesAreErrors) {
  VideoOptions o;
  o.format = VideoFormat::kMp4;
  EXPECT_EQ(VideoWriter::Open(dir_ / "a.mp4", 63, 48, o).error().field, "size");
  o.fps = 0;
  EXPECT_EQ(VideoWriter::Open(dir_ / "a.mp4", 64, 48, o).error().field, "fps");
  o.fps = 10;
  o.crf = 60;
  EXPECT_EQ(VideoWriter::Open(dir_ / "a.mp4", 64, 48, o).error().field, "crf");
  o.crf = 18;
  Expected<std::unique_ptr<VideoWriter>> missing = VideoWriter::Open(dir_ / "no" / "a.mp4", 64, 48, o);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().file.find("a.mp4"), std::string::npos);
  auto w = VideoWriter::Open(dir_ / "a.mp4", 64, 48, o);
  ASSERT_TRUE(w.ok());
  EXPECT_EQ((*w)->AddFrame(TestFrame(32, 48, 0)).error().field, "frame");
  Expected<VideoResult> empty = (*w)->Finish();
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().field, "frames");
  EXPECT_TRUE(Listing().empty());
  EXPECT_EQ(ParseVideoFormat("avi").error().field, "format");
  EXPECT_EQ(*ParseVideoFormat("gif"), VideoFormat::kGif);
  EXPECT_FALSE(ReadPng(dir_ / "nothing.png").ok());
}

TEST_F(VideoWriterTest, WritePngIsAtomicAndReadable) {
  const RgbaImage img = TestFrame(20, 10, 2);
  ASSERT_TRUE(WritePng(dir_ / "x.png", img).ok());
  EXPECT_EQ(Listing(), std::vector<std::string>{"x.png"});
  EXPECT_EQ(ReadPng(dir_ / "x.png")->rgba, img.rgba);
  EXPECT_FALSE(WritePng(dir_ / "no" / "x.png", img).ok());
}

}  // namespace
}  // namespace jointsynth
