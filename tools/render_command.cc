// jointsynth render RUN_DIR [--view NAME] [--size WxH] [--format mp4|gif|png] [--out FILE_OR_DIR]
// jointsynth render SCENE --pose x,y,z,roll,pitch,yaw --out f.png
// Renders the path of motion of a run folder as an animation (OSMesa, bridge/render/renderer.h), or one
// pose of a scene as a PNG. The measured body's contact patch is drawn in red; the moving body is
// semi-transparent so that the patch under it stays visible.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "bridge/render/plot.h"
#include "bridge/render/renderer.h"
#include "bridge/render/video_writer.h"
#include "sim/run/run_files.h"
#include "sim/run/run_report.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/parallel.h"

namespace jointsynth::tools {
namespace {

namespace fs = std::filesystem;

struct RenderArgs {
  std::string input, view_name = "oblique", size_text = "640x480", format_name = "mp4", out, pose_text;
  int threads = DefaultThreadCount(), fps = 8, msaa = 4;
  bool force = false, contact_map = false;
  int width = 0, height = 0;
  VideoFormat format = VideoFormat::kMp4;
  bool scene_mode() const { return !pose_text.empty(); }
};

void AddOptions(CLI::App& app, RenderArgs& a) {
  app.add_option("RUN_DIR_OR_SCENE", a.input, "a run folder (from simulate), or a scene file with --pose")->required();
  app.add_option("--view", a.view_name, "lateral, medial, anterior, posterior, superior or oblique")->default_val(a.view_name);
  app.add_option("--size", a.size_text, "image size WxH in pixels (MP4 needs even numbers)")->default_val(a.size_text);
  app.add_option("--format", a.format_name, "mp4, gif or png (numbered PNGs in a folder)")->default_val(a.format_name);
  app.add_option("--out", a.out, "output file (mp4, gif, single png) or folder (png); default in the run folder");
  app.add_option("--pose", a.pose_text, "scene mode: x,y,z,roll,pitch,yaw (mm, degrees) relative to the placement");
  app.add_option("--threads", a.threads, "render threads (frames do not depend on it)")->default_val(a.threads)->check(Checked(ThreadsRule()));
  app.add_option("--fps", a.fps, "frames per second of the animation")->default_val(a.fps)->check(Checked(NumberRule{1, 120, true, false, false, "frames per second"}));
  app.add_option("--msaa", a.msaa, "anti-aliasing samples per pixel (0: off)")->default_val(a.msaa)->check(Checked(CountRule(16, false, "samples per pixel")));
  app.add_flag("--contact-map", a.contact_map,
               "draw the contact map: the fixed body alone (seen from superior unless --view says otherwise), its "
               "contact patch coloured by the depth of the pressing (penetration, or the congruence layer's "
               "compression) on one colour scale over all the frames; default output contact_map.EXT / contact_frames/");
  app.add_flag("--force", a.force, "overwrite an existing --out");
}

// The checks that need no file: size, view, format, and run folder vs scene file. An exit code, or
// nullopt to go on.
std::optional<int> CheckArgs(RenderArgs& a) {
  char tail = 0;
  if (std::sscanf(a.size_text.c_str(), "%dx%d%c", &a.width, &a.height, &tail) != 2 || a.width < 1 || a.height < 1) {
    Note("--size: expected WxH, e.g. 640x480, got '%s'", a.size_text.c_str());
    return kExitUsage;
  }
  // The renderer's limit (Renderer::Create), checked before any output folder is made.
  if (a.width > 8192 || a.height > 8192)
    return ReportError(Error{"", 0, "--size", "expected an image size within 1..8192 x 1..8192, got " + a.size_text});
  if (Expected<CameraView> view = ParseCameraView(a.view_name); !view.ok()) return ReportError(view.error());
  Expected<VideoFormat> format = ParseVideoFormat(a.format_name);
  if (!format.ok()) return ReportError(format.error());
  a.format = *format;
  if (a.scene_mode() == fs::is_directory(a.input)) {
    Note("give a run folder, or a scene file with --pose");
    return kExitUsage;
  }
  return std::nullopt;
}

// Scene mode: one frame at --pose, into --out (required).
std::optional<int> PoseFrame(const Scene& scene, RenderArgs& a, std::vector<PathFrame>& frames) {
  const std::optional<PoseVector> pose = ParsePoseArgument(a.pose_text);
  if (!pose) {
    Note("--pose: expected x,y,z,roll,pitch,yaw (mm, degrees), got '%s'", a.pose_text.c_str());
    return kExitUsage;
  }
  PathFrame f;
  f.motion_W = PoseToWorldMotion(*pose, scene.origin_W_mm, scene.R_WN);
  f.caption = "pose " + a.pose_text;
  frames.push_back(f);
  if (a.out.empty()) {
    Note("--out f.png is required with --pose");
    return kExitUsage;
  }
  return std::nullopt;
}

// Run mode: a frame per feasible step, captioned from path.csv; --out defaults into the run folder.
std::optional<int> RunFrames(const Scene& scene, RenderArgs& a, std::vector<PathFrame>& frames) {
  const fs::path in(a.input);
  std::optional<PathTable> path;
  Expected<PathTable> table = ReadPathCsv(in / "path.csv");
  if (table.ok()) path = std::move(table).value();
  else Note("warning: captions without measures: %s", table.error().ToString().c_str());
  Expected<std::vector<PathFrame>> read = ReadRunFrames(scene, in, path ? &*path : nullptr);
  if (!read.ok()) return ReportError(read.error());
  if (read->empty()) return ReportError(Error{(in / "transforms.csv").string(), 0, "", "no feasible step to render"});
  frames = std::move(read).value();
  // The default (the report's animation.mp4 or .gif, or frames/) is refused like any other --out.
  if (a.out.empty()) {
    const std::string stem = a.contact_map ? "contact_map." : "animation.";
    const std::string folder = a.contact_map ? "contact_frames" : "frames";
    a.out = (in / (a.format == VideoFormat::kPngSequence ? folder : stem + a.format_name)).string();
  }
  if (std::optional<Error> there = RefuseExistingOutput(a.out, a.force)) return ReportError(*there);
  return std::nullopt;
}

int RenderPng(const Scene& scene, const std::vector<PathFrame>& frames, const RenderArgs& a,
              const FrameRenderOptions& options) {
  Expected<FrameRenderStats> r = RenderPathFrames(scene, frames, options, [&](size_t, const RgbaImage& image) -> Expected<bool> {
    Expected<fs::path> written = WritePng(a.out, image);
    if (!written.ok()) return written.error();
    return true;
  });
  if (!r.ok()) return ReportError(r.error());
  if (StopSignal()) return ExitForStopSaying(a.out + " is written in full");
  std::printf("%s\n", a.out.c_str());
  return kExitOk;
}

int RenderAnimation(const Scene& scene, const std::vector<PathFrame>& frames, const RenderArgs& a,
                    const FrameRenderOptions& options, int argc, char** argv) {
  VideoOptions vo;
  vo.format = a.format;
  vo.fps = a.fps;
  Expected<std::unique_ptr<VideoWriter>> writer = VideoWriter::Open(a.out, a.width, a.height, vo);
  if (!writer.ok()) return ReportError(writer.error());
  ProgressBar progress("render");
  // A stop signal ends the rendering after the frame in progress (the sink's false).
  Expected<FrameRenderStats> stats =
      RenderPathFrames(scene, frames, options, [&](size_t index, const RgbaImage& image) -> Expected<bool> {
        Expected<int> added = (*writer)->AddFrame(image);
        if (!added.ok()) return added.error();
        progress.Update(index + 1, frames.size(), frames[index].caption);
        return StopSignal() == 0 || index + 1 == frames.size();
      });
  if (!stats.ok() || stats->stopped) {
    progress.Finish();
    (*writer).reset();  // unfinished: its temporary file (or the PNGs written so far) removed, no partial animation
    if (!stats.ok()) return ReportError(stats.error());
    return ExitForStopSaying("no animation is written; run it again: " + CommandLine(argc, argv));
  }
  Expected<VideoResult> done = (*writer)->Finish();
  progress.Finish();
  if (!done.ok()) return ReportError(done.error());
  // A signal while the last frames were encoded: Finish wrote the animation whole.
  if (StopSignal()) return ExitForStopSaying(done->path.string() + " is written in full");
  Note("%d frames %dx%d in %.2f s (%.0f ms per frame, %d threads)", done->frames, a.width, a.height, stats->seconds,
       1000 * stats->seconds / done->frames, stats->threads);
  std::printf("%s\n", done->path.c_str());
  return kExitOk;
}

}  // namespace

int RenderMain(int argc, char** argv) {
  CLI::App app{"Render a run folder's path of motion as an animation (MP4, GIF or numbered PNGs), or one pose\n"
               "of a scene as a PNG. Off-screen (OSMesa): no display needed.",
               "jointsynth render"};
  RenderArgs a;
  AddOptions(app, a);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  if (std::optional<int> exit = CheckArgs(a)) return *exit;
  if (a.contact_map && app.count("--view") == 0) a.view_name = "superior";
  InstallStopSignals();  // Ctrl-C / SIGTERM: stop before the next frame; an unfinished animation leaves no file
  const fs::path in(a.input);
  if (!a.scene_mode())
    if (std::optional<Error> bad = CheckRunFolder(in)) return ReportError(*bad);  // the files as the run wrote them
  Expected<Scene> scene = LoadScene(a.scene_mode() ? in : in / "scene.toml");
  if (!scene.ok()) return ReportError(scene.error());
  std::vector<PathFrame> frames;
  if (std::optional<int> exit = a.scene_mode() ? PoseFrame(*scene, a, frames) : RunFrames(*scene, a, frames)) return *exit;
  if (a.scene_mode())
    if (std::optional<Error> there = RefuseExistingOutput(a.out, a.force)) return ReportError(*there);

  FrameRenderOptions options;
  options.width = a.width;
  options.height = a.height;
  options.view = a.view_name;
  options.threads = a.threads;
  options.msaa = a.msaa;
  options.contact_map = a.contact_map;
  return a.scene_mode() ? RenderPng(*scene, frames, a, options)
                        : RenderAnimation(*scene, frames, a, options, argc, argv);
}

}  // namespace jointsynth::tools
