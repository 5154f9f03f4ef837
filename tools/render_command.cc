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

#include "bridge/body_surfaces.h"
#include "bridge/plot.h"
#include "bridge/renderer.h"
#include "bridge/transforms_csv.h"
#include "bridge/video_writer.h"
#include "sim/contact_evaluator.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/parallel.h"

namespace jointsynth::tools {
namespace {

namespace fs = std::filesystem;

const Eigen::Vector4f kFixedColour{0.89f, 0.85f, 0.76f, 1.0f};
const Eigen::Vector4f kMovingColour{0.60f, 0.72f, 0.92f, 0.55f};

std::string Number(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

// "roll 2.50 deg  f 19.80  A 45.60 mm2  D 0.120 mm" from the path.csv row of the step.
std::string Caption(const Scene& scene, double step, const PathTable* path) {
  const Dof dof = scene.spec.motion.step;
  std::string text = std::string(DofName(dof)) + " " + Number(step, 2) + " " + std::string(DofUnit(dof));
  if (!path) return text;
  for (size_t i = 0; i < path->rows(); ++i) {
    if (std::abs(path->step[i] - step) > 1e-9 * std::max(1.0, std::abs(step))) continue;
    if (!std::isfinite(path->f[i])) return text + "  infeasible";
    text += "  f " + Number(path->f[i], 2) + "  A " + Number(path->area_mm2[i], 2) + " mm2  D " +
            Number(path->D_mm[i], 3) + " mm";
    break;
  }
  return text;
}

struct Frame {
  double step = 0;
  Eigen::Isometry3d motion_W = Eigen::Isometry3d::Identity();
  std::string caption;
};

}  // namespace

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
  app.add_option("--threads", threads, "render threads (frames do not depend on it)")->default_val(threads)->check(CLI::Range(1, 64));
  app.add_option("--fps", fps, "frames per second of the animation")->default_val(fps)->check(CLI::Range(1, 120));
  app.add_option("--msaa", msaa, "anti-aliasing samples per pixel (0: off)")->default_val(msaa)->check(CLI::Range(0, 16));
  app.add_flag("--force", force, "overwrite an existing --out");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  int width = 0, height = 0;
  char tail = 0;
  if (std::sscanf(size_text.c_str(), "%dx%d%c", &width, &height, &tail) != 2 || width < 1 || height < 1) {
    std::fprintf(stderr, "jointsynth render: --size: expected WxH, e.g. 640x480, got '%s'\n", size_text.c_str());
    return kExitUsage;
  }
  Expected<CameraView> view = ParseCameraView(view_name);
  if (!view.ok()) return ReportError(view.error());
  Expected<VideoFormat> format = ParseVideoFormat(format_name);
  if (!format.ok()) return ReportError(format.error());

  const bool scene_mode = !pose_text.empty();
  const fs::path in(input);
  if (scene_mode == fs::is_directory(in)) {
    std::fprintf(stderr, "jointsynth render: give a run folder, or a scene file with --pose\n");
    return kExitUsage;
  }
  Expected<Scene> scene = LoadScene(scene_mode ? in : in / "scene.toml");
  if (!scene.ok()) return ReportError(scene.error());

  std::vector<Frame> frames;
  std::optional<PathTable> path;
  if (scene_mode) {
    const std::optional<PoseVector> pose = ParsePoseArgument(pose_text);
    if (!pose) {
      std::fprintf(stderr, "jointsynth render: --pose: expected x,y,z,roll,pitch,yaw (mm, degrees), got '%s'\n",
                   pose_text.c_str());
      return kExitUsage;
    }
    Frame f;
    f.motion_W = PoseToWorldMotion(*pose, scene->origin_W_mm, scene->R_WN);
    f.caption = "pose " + pose_text;
    frames.push_back(f);
    if (out.empty()) {
      std::fprintf(stderr, "jointsynth render: --out f.png is required with --pose\n");
      return kExitUsage;
    }
  } else {
    Expected<std::vector<StepTransform>> transforms = ReadTransformsCsv(in / "transforms.csv");
    if (!transforms.ok()) return ReportError(transforms.error());
    if (transforms->empty()) return ReportError(Error{(in / "transforms.csv").string(), 0, "", "no feasible step to render"});
    Expected<PathTable> table = ReadPathCsv(in / "path.csv");
    if (table.ok()) path = std::move(table).value();
    else std::fprintf(stderr, "jointsynth render: warning: captions without measures: %s\n", table.error().ToString().c_str());
    for (const StepTransform& t : *transforms) frames.push_back({t.step, t.motion_W, ""});
    for (Frame& f : frames) f.caption = Caption(*scene, f.step, path ? &*path : nullptr);
    if (out.empty()) out = (in / (*format == VideoFormat::kPngSequence ? "frames" : "animation." + format_name)).string();
    else if (fs::exists(out) && !force)
      return ReportError(Error{out, 0, "", "exists; pass --force to overwrite it"});
  }
  if (scene_mode && fs::exists(out) && !force) return ReportError(Error{out, 0, "", "exists; pass --force to overwrite it"});

  const auto t0 = std::chrono::steady_clock::now();
  const ContactModel model(*scene);
  const BodySurfaces surfaces(scene->fixed, scene->moving, model.surface,
                              scene->spec.motion.area_over == AreaOver::kMoving);
  std::vector<Eigen::Isometry3d> motions;
  for (const Frame& f : frames) motions.push_back(f.motion_W);
  const Eigen::AlignedBox3d focus = surfaces.WorldBounds(motions);  // one camera for every frame

  RenderOptions options;
  options.camera.view = *view;
  options.camera.anatomy = {scene->spec.anatomy.superior, scene->spec.anatomy.anterior, scene->spec.anatomy.medial};
  options.focus_W = focus;
  threads = std::min<int>(threads, static_cast<int>(frames.size()));
  std::vector<std::unique_ptr<Renderer>> renderers;
  for (int t = 0; t < threads; ++t) {
    Expected<std::unique_ptr<Renderer>> r = Renderer::Create(width, height, msaa);
    if (!r.ok()) return ReportError(r.error());
    renderers.push_back(std::move(r).value());
  }
  std::vector<ContactAreaScratch> scratch(threads);
  const auto render = [&](int worker, const Frame& frame) -> Expected<RenderResult> {
    const std::vector<float> patch = surfaces.PatchScalar(frame.motion_W, scratch[worker]);
    RenderBody bodies[2];
    bodies[0].mesh_B = &surfaces.fixed_G();
    bodies[0].X_WB = surfaces.X_WFixed();
    bodies[0].rgba = kFixedColour;
    bodies[1].mesh_B = &surfaces.moving_G();
    bodies[1].X_WB = surfaces.X_WMoving(frame.motion_W);
    bodies[1].rgba = kMovingColour;
    bodies[surfaces.measure_moving() ? 1 : 0].highlight = patch;
    RenderOptions o = options;
    o.caption = frame.caption;
    return renderers[worker]->Render(bodies, o);
  };

  if (scene_mode) {
    Expected<RenderResult> r = render(0, frames[0]);
    if (!r.ok()) return ReportError(r.error());
    Expected<fs::path> written = WritePng(out, r->image);
    if (!written.ok()) return ReportError(written.error());
    std::printf("%s\n", out.c_str());
    return kExitOk;
  }

  VideoOptions vo;
  vo.format = *format;
  vo.fps = fps;
  Expected<std::unique_ptr<VideoWriter>> writer = VideoWriter::Open(out, width, height, vo);
  if (!writer.ok()) return ReportError(writer.error());
  ProgressBar progress("render");
  // Render a chunk in parallel (each worker its own OSMesa context), then write it in order.
  const size_t chunk = static_cast<size_t>(2 * threads);
  for (size_t first = 0; first < frames.size(); first += chunk) {
    const size_t n = std::min(chunk, frames.size() - first);
    std::vector<std::optional<Expected<RenderResult>>> results(n);
    ParallelFor(static_cast<int64_t>(n), threads, [&](int worker, int64_t i) { results[i] = render(worker, frames[first + i]); });
    for (size_t i = 0; i < n; ++i) {
      if (!results[i]->ok()) return ReportError(results[i]->error());
      Expected<int> added = (*writer)->AddFrame((*results[i])->image);
      if (!added.ok()) return ReportError(added.error());
      progress.Update(first + i + 1, frames.size(), frames[first + i].caption);
    }
  }
  Expected<VideoResult> done = (*writer)->Finish();
  progress.Finish();
  if (!done.ok()) return ReportError(done.error());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "jointsynth render: %d frames %dx%d in %.2f s (%.0f ms per frame, %d threads)\n", done->frames,
               width, height, seconds, 1000 * seconds / done->frames, threads);
  std::printf("%s\n", done->path.c_str());
  return kExitOk;
}

}  // namespace jointsynth::tools
