#include "sim/run/run_report.h"

#include <algorithm>
#include <array>
#include <variant>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "sim/run/body_surfaces.h"
#include "sim/run/contact_depth.h"
#include "sim/run/run_page.h"
#include "bridge/render/caption.h"
#include "bridge/render/renderer.h"
#include "sim/run/transforms_csv.h"
#include "bridge/render/video_writer.h"
#include "voxel/support/xml_escape.h"
#include "sim/search/contact_evaluator.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/input_file.h"
#include "voxel/support/format.h"
#include "voxel/support/parallel.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

const Eigen::Vector4f kFixedColour{0.89f, 0.85f, 0.76f, 1.0f};
const Eigen::Vector4f kMovingColour{0.60f, 0.72f, 0.92f, 0.55f};

std::string Number(double v, int decimals) {
  if (!std::isfinite(v)) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// run.json's text, checked to be a regular file of at most kMaxStateFileBytes.
Expected<std::string> ReadRunJsonText(const fs::path& file) {
  if (std::string problem = InputFileProblem(file, kMaxStateFileBytes, "run.json file"); !problem.empty())
    return Error{file.string(), 0, "", problem};
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file.string(), 0, "", "cannot read run.json"};
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The run folder's name, also for "runs/track/".
std::string RunName(const fs::path& dir) {
  const fs::path p = dir.lexically_normal();
  return (p.has_filename() ? p.filename() : p.parent_path().filename()).string();
}

bool Exists(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

}  // namespace

std::string StepCaption(const Scene& scene, double step, const PathTable* path) {
  const MotionSpec& motion = scene.spec.motion;
  std::string text = std::string(DofName(motion.step)) + " " + FormatDouble(RoundToDecimals(step, motion.StepDecimals())) +
                     " " + std::string(DofUnit(motion.step));
  if (!path) return text;
  for (size_t i = 0; i < path->rows(); ++i) {
    if (std::abs(path->step[i] - step) > 1e-9 * std::max(1.0, std::abs(step))) continue;
    // A congruence row has no f, A or D: its measures are the layer's energy, area and approach.
    const bool layer = i < path->energy_mm4.size() && std::isfinite(path->energy_mm4[i]);
    if (layer) {
      text += "  U " + FormatShort(path->energy_mm4[i], 4) + " mm4  A " + Number(path->layer_area_mm2[i], 1) +
              " mm2  approach " + Number(path->approach_mm[i], 2) + " mm";
    } else {
      if (!std::isfinite(path->f[i])) return text + "  infeasible";
      text += "  f " + FormatShort(path->f[i], 4) + (motion.criterion == Criterion::kHamilton ? " mm" : " mm2") + "  A " +
              Number(path->area_mm2[i], 1) + " mm2  D " + Number(path->D_mm[i], 2) + " mm";
    }
    // The joint coordinates on a second line, when path.csv has them.
    std::string joint;
    for (int k = 0; k < kNumJointCoordinates; ++k) {
      const std::vector<double>* column = path->Column(kJointCoordinateColumns[k]);
      if (!column || !std::isfinite((*column)[i])) return text;
      joint += std::string(k ? (k == 3 ? " deg  " : "  ") : "") + std::string(JointCoordinateAbbreviation(JointCoordinate(k))) +
               " " + FormatFixed((*column)[i], k < 3 ? 1 : 2);
    }
    return text + "\n" + joint + " mm";
  }
  return text;
}

std::string_view CriterionName(const MotionSpec& motion) {
  switch (motion.criterion) {
    case Criterion::kHamilton: return "Hamilton";
    case Criterion::kContactArea: return "contact area";
    case Criterion::kCongruence: return "congruence";
  }
  return "?";
}

std::string CriterionLabel(const MotionSpec& motion, bool plplot) {
  if (motion.criterion == Criterion::kHamilton) return "f = A/D (mm)";
  if (motion.criterion == Criterion::kCongruence) return plplot ? "U (mm#u4#d)" : "U (mm&#8308;)";
  return plplot ? "f = A (mm#u2#d)" : "f = A (mm&sup2;)";
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "";
  char buffer[64];
  if (seconds < 1) std::snprintf(buffer, sizeof buffer, "%.3g ms", 1000 * seconds);
  else if (seconds < 100) std::snprintf(buffer, sizeof buffer, "%.3g s", seconds);
  else std::snprintf(buffer, sizeof buffer, "%.0f s", seconds);
  return buffer;
}

std::string StepAxisLabel(const SceneSpec& spec) {
  return SteppedDofLabel(spec.motion.step, spec.R_WN(), spec.anatomy);
}

Expected<std::vector<PathFrame>> ReadRunFrames(const Scene& scene, const fs::path& run_dir, const PathTable* path) {
  Expected<std::vector<StepTransform>> transforms = ReadTransformsCsv(run_dir / "transforms.csv");
  if (!transforms.ok()) return transforms.error();
  std::vector<PathFrame> frames;
  for (const StepTransform& t : *transforms) frames.push_back({t.step, t.motion_W, StepCaption(scene, t.step, path)});
  return frames;
}

namespace {

// What a frame draws of one body: its mesh, its placement at the zero motion (the step's motion_W is
// applied on the left), and for a mesh body the nearest display-surface vertex of each mesh vertex.
struct DrawnBody {
  const TriangleMesh* mesh = nullptr;
  Eigen::Isometry3d X_WB0 = Eigen::Isometry3d::Identity();
  std::vector<int32_t> nearest;  // empty: the display surface itself is drawn
  bool from_file = false;
};

DrawnBody DrawnBodyOf(const BodySpec& spec, const TriangleMesh& surface_W, const TriangleMesh& display_G,
                      const Eigen::Isometry3d& X_WG, const FrameRenderOptions& options) {
  DrawnBody body;
  if (!options.source_meshes || !std::holds_alternative<MeshSource>(spec.source) || surface_W.vertices.empty()) {
    body.mesh = &display_G;
    body.X_WB0 = X_WG;
    return body;
  }
  body.mesh = &surface_W;  // world mm at the placed pose
  body.from_file = true;
  TriangleMesh in_G;
  in_G.vertices.reserve(surface_W.vertices.size());
  const Eigen::Isometry3d X_GW = X_WG.inverse();
  for (const Eigen::Vector3d& p : surface_W.vertices) in_G.vertices.push_back(X_GW * p);
  body.nearest = NearestVertexIndices(in_G, display_G, 2 * spec.voxel_mm);
  return body;
}

// What a frame colours: the measured body's patch and the contact map's heat. They are computed for a
// chunk of frames before the chunk is drawn. (With the depth computed inside the drawing workers,
// `render RUN --contact-map --format png` of a 25-step Norm_01 congruence run crashed in llvmpipe's
// glDrawElements in most two-thread runs, in the other worker's draw, and never with one thread or
// under valgrind; computed apart, in none of 15. The cause inside OSMesa was not found.)
struct FrameColours {
  std::vector<float> patch, heat;
};

class FrameColourer {
 public:
  FrameColourer(const Scene& scene, const BodySurfaces& surfaces, const std::array<DrawnBody, 2>& drawn,
                bool contact_map, int threads)
      : surfaces_(surfaces), drawn_(drawn), contact_map_(contact_map), threads_(threads), scratch_(threads),
        // The depth of the bodies' pressing: the contact map's colour, and the congruence criterion's
        // patch (the voxel rule sees no overlap where the bones only compress the layer between them).
        depth_(scene, surfaces), layer_patch_(depth_.measure() == DepthMeasure::kCompression),
        measured_(surfaces.measure_moving() ? 1 : 0) {
    for (int b = 0; b < 2; ++b)
      for (const Eigen::Vector3d& p : drawn[b].mesh->vertices) drawn_W0_[b].push_back(drawn[b].X_WB0 * p);
  }

  const char* quantity() const { return depth_.quantity(); }

  /// The contact map's scale, one for all frames (an animation's colours mean the same throughout): the
  /// largest depth over them (only the largest is kept, so that memory does not grow with the frames).
  float FindScale(std::span<const PathFrame> frames) {
    if (!contact_map_) return 0;
    std::vector<float> frame_most(frames.size(), 0.0f);
    ParallelFor(static_cast<int64_t>(frames.size()), threads_, [&](int, int64_t i) {
      const std::vector<float> d = depth_.Depth_mm(SurfaceBody::kFixed, drawn_W0_[0], frames[i].motion_W);
      if (!d.empty()) frame_most[i] = *std::max_element(d.begin(), d.end());
    });
    most_ = *std::max_element(frame_most.begin(), frame_most.end());
    return most_;
  }

  /// The colours at motion_W, on `worker`'s scratch (worker < threads).
  FrameColours Colours(int worker, const Eigen::Isometry3d& motion_W) {
    FrameColours c;
    const int m = measured_;
    if (layer_patch_) {
      c.patch = depth_.Depth_mm(m == 0 ? SurfaceBody::kFixed : SurfaceBody::kMoving, drawn_W0_[m], motion_W);
      for (float& v : c.patch) v = v > 0 ? 1.0f : 0.0f;
    } else {
      c.patch = surfaces_.PatchScalar(motion_W, scratch_[worker]);
      if (!drawn_[m].nearest.empty()) {  // a mesh body: its vertices take their display vertex's value
        std::vector<float> on_mesh(drawn_[m].nearest.size(), 0.0f);
        for (size_t v = 0; v < on_mesh.size(); ++v)
          if (const int32_t d = drawn_[m].nearest[v]; d >= 0) on_mesh[v] = c.patch[d];
        c.patch = std::move(on_mesh);
      }
    }
    if (contact_map_) {
      c.heat = depth_.Depth_mm(SurfaceBody::kFixed, drawn_W0_[0], motion_W);
      for (size_t v = 0; v < c.heat.size(); ++v) {
        const bool in_patch = c.heat[v] > 0 || (m == 0 && c.patch[v] >= 0.5f);
        c.heat[v] = !in_patch ? 0.0f : std::max(1e-3f, most_ > 0 ? c.heat[v] / most_ : 0.0f);
      }
    }
    return c;
  }

 private:
  const BodySurfaces& surfaces_;
  const std::array<DrawnBody, 2>& drawn_;
  bool contact_map_;
  int threads_;
  std::vector<ContactAreaScratch> scratch_;
  ContactDepth depth_;
  bool layer_patch_;
  int measured_;
  std::array<std::vector<Eigen::Vector3d>, 2> drawn_W0_;
  float most_ = 0;
};

}  // namespace

Expected<FrameRenderStats> RenderPathFrames(const Scene& scene, std::span<const PathFrame> frames,
                                            const FrameRenderOptions& options, const FrameSink& sink) {
  JOINTSYNTH_DEMAND(!frames.empty());
  const auto t0 = std::chrono::steady_clock::now();
  Expected<CameraView> view = ParseCameraView(options.view);
  if (!view.ok()) return view.error();
  const BodySurfaces surfaces(scene.fixed, scene.moving, ThesisAreaOptions(scene.spec),
                              scene.spec.motion.area_over == AreaOver::kMoving);
  std::vector<Eigen::Isometry3d> motions;
  for (const PathFrame& f : frames) motions.push_back(f.motion_W);
  const std::array<DrawnBody, 2> drawn = {
      DrawnBodyOf(scene.spec.FixedBody(), scene.fixed_surface_W, surfaces.fixed_G(), surfaces.X_WFixed(), options),
      DrawnBodyOf(scene.spec.MovingBody(), scene.moving_surface_W, surfaces.moving_G(),
                  surfaces.X_WMoving(Eigen::Isometry3d::Identity()), options)};
  RenderOptions render_options;
  render_options.camera.view = *view;
  render_options.camera.anatomy = scene.spec.anatomy;
  render_options.triad = options.triad;
  // One camera for every frame: the bounds of what is drawn, the moving body at every motion.
  Eigen::AlignedBox3d focus_W;
  for (const Eigen::Vector3d& p : drawn[0].mesh->vertices) focus_W.extend(drawn[0].X_WB0 * p);
  for (const Eigen::Isometry3d& motion : motions)
    for (const Eigen::Vector3d& p : drawn[1].mesh->vertices) focus_W.extend(motion * drawn[1].X_WB0 * p);
  render_options.focus_W = focus_W;
  // One caption size for every frame: the largest that fits the widest caption.
  std::vector<std::string> captions;
  for (const PathFrame& f : frames) captions.push_back(f.caption);
  Expected<int> caption_px = CaptionPixelSize(captions, options.width, DefaultCaptionPixels(options.height));
  if (!caption_px.ok()) return caption_px.error();
  render_options.caption_px = *caption_px;

  const int threads = std::clamp<int>(options.threads, 1, static_cast<int>(frames.size()));
  std::vector<std::unique_ptr<Renderer>> renderers;
  for (int t = 0; t < threads; ++t) {
    Expected<std::unique_ptr<Renderer>> r = Renderer::Create(options.width, options.height, options.msaa);
    if (!r.ok()) return r.error();
    renderers.push_back(std::move(r).value());
  }
  FrameColourer colourer(scene, surfaces, drawn, options.contact_map, threads);
  const float most = colourer.FindScale(frames);
  std::optional<ColourBar> bar;
  if (options.contact_map) bar = ColourBar{std::string(colourer.quantity()) + " (mm)", "0", FormatFixed(most, 2)};
  const int measured = surfaces.measure_moving() ? 1 : 0;
  const auto render = [&](int worker, size_t index, const FrameColours& c) -> Expected<RenderResult> {
    const PathFrame& frame = frames[index];
    RenderBody bodies[2];
    for (int b = 0; b < 2; ++b) {
      bodies[b].mesh_B = drawn[b].mesh;
      bodies[b].X_WB = b == 0 ? drawn[0].X_WB0 : frame.motion_W * drawn[1].X_WB0;
      bodies[b].rgba = b == 0 ? kFixedColour : kMovingColour;
    }
    bodies[measured].highlight = c.patch;
    bodies[0].heat = c.heat;
    RenderOptions o = render_options;
    o.caption = frame.caption;
    o.colour_bar = bar;
    return renderers[worker]->Render(std::span<const RenderBody>(bodies, options.contact_map ? 1 : 2), o);
  };
  // Colour and then render a chunk in parallel (each worker its own OSMesa context), then hand it over
  // in order.
  const size_t chunk = static_cast<size_t>(2 * threads);
  int64_t first_triangles = 0;
  for (size_t first = 0; first < frames.size(); first += chunk) {
    const size_t n = std::min(chunk, frames.size() - first);
    std::vector<FrameColours> coloured(n);
    ParallelFor(static_cast<int64_t>(n), threads,
                [&](int worker, int64_t i) { coloured[i] = colourer.Colours(worker, frames[first + i].motion_W); });
    std::vector<std::optional<Expected<RenderResult>>> results(n);
    ParallelFor(static_cast<int64_t>(n), threads,
                [&](int worker, int64_t i) { results[i] = render(worker, first + i, coloured[i]); });
    for (size_t i = 0; i < n; ++i) {
      if (!results[i]->ok()) return results[i]->error();
      if (first + i == 0) first_triangles = (*results[i])->triangles;
      Expected<bool> taken = sink(first + i, (*results[i])->image);
      if (!taken.ok()) return taken.error();
      if (!*taken) {
        FrameRenderStats stopped;
        stopped.frames = static_cast<int>(first + i + 1);
        stopped.threads = threads;
        stopped.stopped = true;
        stopped.seconds = Seconds(t0);
        return stopped;
      }
    }
  }
  FrameRenderStats stats;
  stats.frames = static_cast<int>(frames.size());
  stats.threads = threads;
  stats.triangles = first_triangles;
  stats.fixed_mesh = drawn[0].from_file;
  stats.moving_mesh = drawn[1].from_file;
  stats.seconds = Seconds(t0);
  if (options.contact_map) {
    stats.max_depth_mm = most;
    stats.depth_quantity = colourer.quantity();
  }
  return stats;
}

std::vector<PlotPanel> JointCoordinatePanels(std::span<const PathTable> runs, const std::string& step_label) {
  for (const PathTable& run : runs)
    for (const char* column : kJointCoordinateColumns)
      if (!run.Column(column)) return PathDofPanels(runs, step_label);  // an older path.csv
  std::vector<PlotPanel> panels(kNumJointCoordinates);
  for (int k = 0; k < kNumJointCoordinates; ++k) {
    const JointCoordinate c = JointCoordinate(k);
    panels[k].title = std::string(JointCoordinateLabel(c));
    panels[k].x_label = step_label;
    panels[k].y_label = std::string(JointCoordinateName(c)) + " (" + std::string(JointCoordinateUnit(c)) + ")";
    for (const PathTable& run : runs) panels[k].series.push_back({EscapePlotText(run.name), run.step, *run.Column(kJointCoordinateColumns[k])});
  }
  return panels;
}

Expected<std::vector<fs::path>> WritePathPlots(std::span<const PathTable> runs, const std::string& step_label,
                                               const fs::path& out_dir, PlotFormat format, int width_px,
                                               int height_px, const std::string& title, const std::string& f_label) {
  JOINTSYNTH_DEMAND(!runs.empty());
  if (Expected<bool> made = MakeOutputFolder(out_dir); !made.ok()) return made.error();
  const PlotOptions options{format, width_px, height_px, 0, title};
  const std::string ext = format == PlotFormat::kSvg ? "svg" : "png";
  std::vector<fs::path> written;
  for (const auto& [file, panels] : {std::pair{"dofs." + ext, JointCoordinatePanels(runs, step_label)},
                                     std::pair{"measures." + ext, PathMeasurePanels(runs, step_label, f_label)}}) {
    Expected<fs::path> w = WritePlot(out_dir / file, panels, options);
    if (!w.ok()) return w.error();
    written.push_back(*w);
  }
  return written;
}

namespace {

// The still views of the middle frame into run_dir/views/ (report.files, report.views): from the
// medial side, from above, and the contact map (the fixed body alone from above, coloured by depth).
Expected<bool> WriteStillViews(const Scene& scene, const fs::path& run_dir, const PathFrame& middle,
                               const RunReportOptions& options, RunReport& report) {
  const std::string fixed = scene.fixed.name(), moving = scene.moving.name();
  struct View {
    const char* file;
    const char* camera;
    bool contact_map;
    std::string caption;
  };
  const bool layer = scene.spec.motion.criterion == Criterion::kCongruence;
  const std::string patch = layer ? "red: the contact patch, where the cartilage layer is compressed."
                                  : "red: the contact patch.";
  std::vector<View> views = {
      {"medial", "medial", false, "The middle step from the medial side (superior up); " + patch},
      {"superior", "superior", false, "The middle step from above (anterior up); " + patch}};
  // The map needs no patch on the fixed body: the depth is the fixed surface's own (a scene that measures
  // A on the moving body is coloured by the depth alone).
  views.push_back(
        {"contact", "superior", true,
         "The contact map: " + fixed + " from above (anterior up) with " + moving + " hidden, coloured by " +
             (layer ? "the cartilage layer's compression (the pressure is the layer's stiffness times it), "
                      "carried from " + moving + "'s surface samples to their feet on " + fixed
                    : "how deep " + fixed + " lies inside " + moving + " (the bones' overlap)") +
             ", from pale yellow (0, in the contact patch) to dark red ("});
  std::error_code ec;
  fs::create_directories(run_dir / "views", ec);
  if (ec) return Error{(run_dir / "views").string(), 0, "", "cannot create the folder: " + ec.message()};
  for (const View& v : views) {
    FrameRenderOptions o = options.frames;
    o.view = v.camera;
    o.contact_map = v.contact_map;
    o.threads = 1;
    const fs::path file = run_dir / "views" / (std::string(v.file) + ".png");
    Expected<FrameRenderStats> stats =
        RenderPathFrames(scene, std::span<const PathFrame>(&middle, 1), o, [&](size_t, const RgbaImage& image) -> Expected<bool> {
          Expected<fs::path> written = WritePng(file, image);
          if (!written.ok()) return written.error();
          return true;
        });
    if (!stats.ok()) return stats.error();
    report.files.push_back(file);
    const std::string caption =
        v.contact_map ? v.caption + FormatFixed(stats->max_depth_mm, 2) + " mm, the largest at this step)." : v.caption;
    report.views.push_back({"views/" + std::string(v.file) + ".png", caption});
  }
  return true;
}

// The animations and the poster of the path's frames (report.files, .frames, .render_seconds), then
// the still views.
Expected<bool> WriteAnimation(const Scene& scene, const fs::path& run_dir, const PathTable& path,
                              const RunReportOptions& options, RunReport& report) {
  Expected<std::vector<PathFrame>> frames = ReadRunFrames(scene, run_dir, &path);
  if (!frames.ok()) return frames.error();
  if (frames->empty()) return true;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<VideoWriter>> writers;
  for (const auto& [wanted, format, name] :
       {std::tuple{options.mp4, VideoFormat::kMp4, "animation.mp4"}, std::tuple{options.gif, VideoFormat::kGif, "animation.gif"}}) {
    if (!wanted) continue;
    VideoOptions vo;
    vo.format = format;
    vo.fps = options.fps;
    Expected<std::unique_ptr<VideoWriter>> writer =
        VideoWriter::Open(run_dir / name, options.frames.width, options.frames.height, vo);
    if (!writer.ok()) return writer.error();
    writers.push_back(std::move(writer).value());
  }
  const size_t middle = frames->size() / 2;
  RgbaImage poster;
  Expected<FrameRenderStats> stats =
      RenderPathFrames(scene, *frames, options.frames, [&](size_t index, const RgbaImage& image) -> Expected<bool> {
        for (const std::unique_ptr<VideoWriter>& writer : writers) {
          Expected<int> added = writer->AddFrame(image);
          if (!added.ok()) return added.error();
        }
        if (index == middle) poster = image;
        if (options.on_frame) options.on_frame(index + 1, frames->size());
        return !(options.stop_requested && options.stop_requested());
      });
  if (!stats.ok()) return stats.error();  // the writers are destroyed unfinished: no file
  if (stats->stopped) {  // likewise: the writers remove their temporary files, nothing is renamed
    report.stopped = true;
    return true;
  }
  for (const std::unique_ptr<VideoWriter>& writer : writers) {
    Expected<VideoResult> done = writer->Finish();
    if (!done.ok()) return done.error();
    // The GIF encoder's temporary file is owner-only; a report is for sharing.
    std::error_code ec;
    fs::permissions(done->path, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read,
                    fs::perm_options::add, ec);
    report.files.push_back(done->path);
  }
  Expected<fs::path> written = WritePng(run_dir / "poster.png", poster);
  if (!written.ok()) return written.error();
  report.files.push_back(*written);
  if (Expected<bool> ok = WriteStillViews(scene, run_dir, (*frames)[middle], options, report); !ok.ok())
    return ok.error();
  report.frames = stats->frames;
  report.render_seconds = Seconds(t0);
  return true;
}

}  // namespace

Expected<RunReport> WriteRunReport(const Scene& scene, const fs::path& run_dir, const RunReportOptions& options) {
  const auto report_start = std::chrono::steady_clock::now();
  Expected<PathTable> path = ReadPathCsv(run_dir / "path.csv", RunName(run_dir));
  if (!path.ok()) return path.error();
  Expected<std::string> run_json = ReadRunJsonText(run_dir / "run.json");
  if (!run_json.ok()) return run_json.error();
  RunReport report;
  if (options.render && (options.mp4 || options.gif)) {
    if (Expected<bool> ok = WriteAnimation(scene, run_dir, *path, options, report); !ok.ok()) return ok.error();
    if (report.stopped) return report;
  }

  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<PathTable> runs{*path};
  const std::string title = scene.moving.name() + " on " + scene.fixed.name() + " (" + RunName(run_dir) + ")";
  for (PlotFormat format : {PlotFormat::kSvg, PlotFormat::kPng}) {
    Expected<std::vector<fs::path>> plots = WritePathPlots(runs, StepAxisLabel(scene.spec), run_dir / "plots",
                                                           format, options.plot_width, options.plot_height, title,
                                                           CriterionLabel(scene.spec.motion, true));
    if (!plots.ok()) return plots.error();
    report.files.insert(report.files.end(), plots->begin(), plots->end());
  }
  report.plot_seconds = Seconds(t1);

  // Link only what this report wrote (not an earlier report's animation) and the run's own files.
  const auto present = [&](const std::string& rel) {
    const fs::path p = run_dir / rel;
    if (std::find(report.files.begin(), report.files.end(), p) != report.files.end()) return true;
    return rel.find('/') == std::string::npos && rel.rfind("animation", 0) != 0 && rel != "poster.png" && Exists(p);
  };
  report.index_html = run_dir / "index.html";
  // The wall time includes making this report (measured now: only index.html remains to be written).
  double earlier_seconds = 0;
  try {
    earlier_seconds = nlohmann::json::parse(*run_json)["totals"].value("seconds_this_invocation", 0.0);
  } catch (const nlohmann::json::exception&) {
    // RunIndexHtml reports a malformed run.json below.
  }
  const double wall_seconds =
      options.invocation_start ? Seconds(*options.invocation_start) : earlier_seconds + Seconds(report_start);
  RunPageMedia media;
  media.frames = report.frames;
  media.rendered = options.render;
  for (const auto& [rel, caption] : report.views) media.views.push_back({rel, XmlEscape(caption)});
  Expected<std::string> html = RunIndexHtml(scene, run_dir, *run_json, *path, present, media, wall_seconds);
  if (!html.ok()) return html.error();
  Expected<bool> ok = WriteFileAtomic(report.index_html, *html);
  if (!ok.ok()) return ok.error();
  report.files.push_back(report.index_html);
  return report;
}

}  // namespace jointsynth
