// jointsynth render RUN_DIR [--view NAME] [--size WxH] [--format mp4|gif|png] [--out FILE_OR_DIR]
// jointsynth render SCENE --pose x,y,z,roll,pitch,yaw --out f.png
// Renders the path of motion of a run folder as an animation (OSMesa, bridge/renderer.h), or one
// pose of a scene as a PNG. The measured body's contact patch is drawn in red; the moving body is
// semi-transparent so that the patch under it stays visible.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "bridge/render/plot.h"
#include "bridge/render/renderer.h"
#include "bridge/render/video_writer.h"
#include "sim/run/run_report.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/base/parallel.h"

namespace jointsynth::tools {

int RenderMain(int argc, char** argv) {
  CLI::App app{"Render a run folder's path of motion as an animation (MP4, GIF or numbered PNGs), or one pose\n"
               "of a scene as a PNG. Off-screen (OSMesa): no display needed.",
               "jointsynth render"};
  std::string input, view_name = "oblique", size_text = "640x480", format_name = "mp4", out, pose_text;
  int threads = DefaultThreadCount(), fps = 8, msaa = 4;
  bool force = false;
  app.add_option("RUN_DIR_OR_SCENE", input, "a run folder (from simulate), or a scene file with --pose")->required();
  app.add_option("--view", view_name, "lateral, medial, anterior, posterior, superior or oblique")->default_val(view_name);
  app.add_option("--size", size_text, "image size WxH in pixels (MP4 needs even numbers)")->default_val(size_text);
  app.add_option("--format", format_name, "mp4, gif or png (numbered PNGs in a folder)")->default_val(format_name);
  app.add_option("--out", out, "output file (mp4, gif, single png) or folder (png); default in the run folder");
  app.add_option("--pose", pose_text, "scene mode: x,y,z,roll,pitch,yaw (mm, degrees) relative to the placement");
  app.add_option("--threads", threads, "render threads (frames do not depend on it)")->default_val(threads);
  app.add_option("--fps", fps, "frames per second of the animation")->default_val(fps)->check(CLI::Range(1, 120));
  app.add_option("--msaa", msaa, "anti-aliasing samples per pixel (0: off)")->default_val(msaa)->check(CLI::Range(0, 16));
  app.add_flag("--force", force, "overwrite an existing --out");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  if (auto bad = CheckThreads(threads)) return ReportError(*bad);
  int width = 0, height = 0;
  char tail = 0;
  if (std::sscanf(size_text.c_str(), "%dx%d%c", &width, &height, &tail) != 2 || width < 1 || height < 1) {
    std::fprintf(stderr, "jointsynth render: --size: expected WxH, e.g. 640x480, got '%s'\n", size_text.c_str());
    return kExitUsage;
  }
  // The renderer's limit (Renderer::Create), checked before any output folder is made.
  if (width > 8192 || height > 8192)
    return ReportError(Error{"", 0, "--size", "expected an image size within 1..8192 x 1..8192, got " + size_text});
  if (Expected<CameraView> view = ParseCameraView(view_name); !view.ok()) return ReportError(view.error());
  Expected<VideoFormat> format = ParseVideoFormat(format_name);
  if (!format.ok()) return ReportError(format.error());

  const bool scene_mode = !pose_text.empty();
  namespace fs = std::filesystem;
  const fs::path in(input);
  if (scene_mode == fs::is_directory(in)) {
    std::fprintf(stderr, "jointsynth render: give a run folder, or a scene file with --pose\n");
    return kExitUsage;
  }
  Expected<Scene> scene = LoadScene(scene_mode ? in : in / "scene.toml");
  if (!scene.ok()) return ReportError(scene.error());

  std::vector<PathFrame> frames;
  std::optional<PathTable> path;
  if (scene_mode) {
    const std::optional<PoseVector> pose = ParsePoseArgument(pose_text);
    if (!pose) {
      std::fprintf(stderr, "jointsynth render: --pose: expected x,y,z,roll,pitch,yaw (mm, degrees), got '%s'\n",
                   pose_text.c_str());
      return kExitUsage;
    }
    PathFrame f;
    f.motion_W = PoseToWorldMotion(*pose, scene->origin_W_mm, scene->R_WN);
    f.caption = "pose " + pose_text;
    frames.push_back(f);
    if (out.empty()) {
      std::fprintf(stderr, "jointsynth render: --out f.png is required with --pose\n");
      return kExitUsage;
    }
  } else {
    Expected<PathTable> table = ReadPathCsv(in / "path.csv");
    if (table.ok()) path = std::move(table).value();
    else std::fprintf(stderr, "jointsynth render: warning: captions without measures: %s\n", table.error().ToString().c_str());
    Expected<std::vector<PathFrame>> read = ReadRunFrames(*scene, in, path ? &*path : nullptr);
    if (!read.ok()) return ReportError(read.error());
    if (read->empty()) return ReportError(Error{(in / "transforms.csv").string(), 0, "", "no feasible step to render"});
    frames = std::move(read).value();
    if (out.empty()) out = (in / (*format == VideoFormat::kPngSequence ? "frames" : "animation." + format_name)).string();
    else if (fs::exists(out) && !force)
      return ReportError(Error{out, 0, "", "exists; pass --force to overwrite it"});
  }
  if (scene_mode && fs::exists(out) && !force) return ReportError(Error{out, 0, "", "exists; pass --force to overwrite it"});

  FrameRenderOptions render_options;
  render_options.width = width;
  render_options.height = height;
  render_options.view = view_name;
  render_options.threads = threads;
  render_options.msaa = msaa;

  if (scene_mode) {
    Expected<FrameRenderStats> r = RenderPathFrames(*scene, frames, render_options,
                                                    [&](size_t, const RgbaImage& image) -> Expected<bool> {
                                                      Expected<fs::path> written = WritePng(out, image);
                                                      if (!written.ok()) return written.error();
                                                      return true;
                                                    });
    if (!r.ok()) return ReportError(r.error());
    std::printf("%s\n", out.c_str());
    return kExitOk;
  }

  VideoOptions vo;
  vo.format = *format;
  vo.fps = fps;
  Expected<std::unique_ptr<VideoWriter>> writer = VideoWriter::Open(out, width, height, vo);
  if (!writer.ok()) return ReportError(writer.error());
  ProgressBar progress("render");
  Expected<FrameRenderStats> stats =
      RenderPathFrames(*scene, frames, render_options, [&](size_t index, const RgbaImage& image) -> Expected<bool> {
        Expected<int> added = (*writer)->AddFrame(image);
        if (!added.ok()) return added.error();
        progress.Update(index + 1, frames.size(), frames[index].caption);
        return true;
      });
  if (!stats.ok()) return ReportError(stats.error());
  Expected<VideoResult> done = (*writer)->Finish();
  progress.Finish();
  if (!done.ok()) return ReportError(done.error());
  std::fprintf(stderr, "jointsynth render: %d frames %dx%d in %.2f s (%.0f ms per frame, %d threads)\n", done->frames,
               width, height, stats->seconds, 1000 * stats->seconds / done->frames, stats->threads);
  std::printf("%s\n", done->path.c_str());
  return kExitOk;
}

}  // namespace jointsynth::tools
