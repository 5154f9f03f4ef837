#include "sim/run/run_report.h"

#include <algorithm>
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

// A json number with `decimals`, or "–" when absent/null.
std::string JsonNumber(const nlohmann::json& j, const char* key, int decimals, const char* unit = "") {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return "&ndash;";
  return Number(j[key].get<double>(), decimals) + unit;
}

// The fields of run.json the page shows.
struct RunSummary {
  nlohmann::json root, totals, axis;
};

Expected<RunSummary> ReadRunJson(const fs::path& file) {
  if (std::string problem = InputFileProblem(file, kMaxStateFileBytes, "run.json file"); !problem.empty())
    return Error{file.string(), 0, "", problem};
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file.string(), 0, "", "cannot read run.json"};
  RunSummary s;
  try {
    s.root = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    return Error{file.string(), 0, "", std::string("not valid JSON: ") + e.what()};
  }
  if (!s.root.is_object() || !s.root.contains("totals") || !s.root.contains("axis"))
    return Error{file.string(), 0, "", "not a run.json: no \"totals\" or \"axis\""};
  s.totals = s.root["totals"];
  s.axis = s.root["axis"];
  return s;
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

using Present = std::function<bool(const std::string&)>;

/// A link to run_dir/rel when `present(rel)` (it was written), else "".
std::string Link(const Present& present, const std::string& rel, const std::string& text) {
  return present(rel) ? "<a href=\"" + XmlEscape(rel) + "\">" + XmlEscape(text) + "</a>" : std::string();
}

// index.html's parts, in page order.

/// The head (title, style) and the page's title and subtitle; opens the top block.
void HtmlHead(std::ostream& h, const Scene& scene, const fs::path& run_dir, const RunSummary& run) {
  const MotionSpec& motion = scene.spec.motion;
  const std::string fixed = scene.fixed.name(), moving = scene.moving.name();
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>jointsynth: " << XmlEscape(moving) << " on " << XmlEscape(fixed) << " (" << XmlEscape(RunName(run_dir))
    << ")</title>\n<style>\n"
    << "body{font-family:system-ui,-apple-system,'Segoe UI',Helvetica,Arial,sans-serif;margin:0 auto;"
       "max-width:1180px;padding:16px 24px;color:#222;line-height:1.45}\n"
    << "h1{font-size:1.5em;margin:.2em 0}h2{font-size:1.15em;margin:1.4em 0 .4em;border-bottom:1px solid #ccc}\n"
    << ".sub{color:#555;margin:0 0 .8em}.note{color:#555;font-size:.9em}\n"
    << ".top{display:flex;flex-wrap:wrap;gap:24px;align-items:flex-start}.top>div{flex:1 1 380px}\n"
    << "figure{margin:0}figure img{max-width:100%;height:auto;border:1px solid #ddd;background:#fff}\n"
    << "figcaption{font-size:.9em;color:#444;max-width:640px}\n"
    << "table{border-collapse:collapse;font-size:.9em}td,th{padding:2px 8px;text-align:right;"
       "border-bottom:1px solid #eee;white-space:nowrap}th{background:#f3f3f3}\n"
    << "table.kv td:first-child{text-align:left;color:#444}table.kv td:last-child{font-weight:600}\n"
    << "tr.bad td{color:#a00}.plots img{width:100%;max-width:1150px}\n"
    << ".scroll{overflow-x:auto}a{color:#1558b0}\n"
    << "</style>\n</head>\n<body>\n";

  h << "<h1>Path of motion: " << XmlEscape(moving) << " on " << XmlEscape(fixed) << "</h1>\n";
  h << "<p class=\"sub\">Scene <code>" << XmlEscape(run.root.value("scene_file", std::string())) << "</code> &middot; "
    << XmlEscape(run.root.value("command", std::string())) << " (jointsynth " << XmlEscape(run.root.value("version", std::string()))
    << ", method " << XmlEscape(scene.spec.method == Method::kThesis ? "thesis" : "robust") << ") &middot; stepping "
    << XmlEscape(std::string(DofName(motion.step))) << " from " << FormatDouble(motion.StepValueInFileUnit(motion.from))
    << " to " << FormatDouble(motion.StepValueInFileUnit(motion.to)) << " by " << FormatDouble(motion.StepValueInFileUnit(motion.by))
    << " " << XmlEscape(std::string(DofUnit(motion.step)));
  if (!run.root.value("complete", true)) h << " &middot; <b>incomplete run</b> (continue with --resume)";
  h << "</p>\n<div class=\"top\">\n";
}

/// The animation (or the poster) with its caption and download links.
void HtmlAnimation(std::ostream& h, const Scene& scene, const Present& present, int frames, bool rendered) {
  const std::string fixed = scene.fixed.name(), moving = scene.moving.name();
  const bool measure_moving = scene.spec.motion.area_over == AreaOver::kMoving;
  h << "<figure>\n";
  if (present("animation.gif"))
    h << "<img src=\"animation.gif\" width=\"640\" alt=\"animation of the path of motion, " << frames << " frames\">\n";
  else if (present("poster.png"))
    h << "<img src=\"poster.png\" width=\"640\" alt=\"the middle step of the path\">\n";
  h << "<figcaption>";
  if (frames > 0) {
    h << "The " << frames << " feasible steps. " << XmlEscape(moving) << " (blue, semi-transparent) moves on " << XmlEscape(fixed)
      << " (beige); red: the contact patch on " << XmlEscape(measure_moving ? moving : fixed)
      << " (the surface whose area is A). ";
  } else if (!rendered) {
    h << "No animation (rendering skipped). ";
  } else {
    h << "No feasible step: nothing to animate. ";
  }
  std::string links;
  for (const auto& [rel, text] : {std::pair<std::string, std::string>{"animation.mp4", "MP4"},
                                  {"animation.gif", "GIF"}, {"poster.png", "middle step (PNG)"}}) {
    const std::string l = Link(present, rel, text);
    if (!l.empty()) links += (links.empty() ? "" : " &middot; ") + l;
  }
  if (!links.empty()) h << "Download: " << links << ".";
  h << "</figcaption>\n</figure>\n";
}

/// The axis of rotation and the run's totals; closes the top block.
void HtmlSummary(std::ostream& h, const MotionSpec& motion, const RunSummary& run, const Present& present,
                 double wall_seconds) {
  const nlohmann::json& a = run.axis;
  const nlohmann::json& t = run.totals;
  h << "<div>\n<h2 style=\"margin-top:0\">Axis of rotation</h2>\n<table class=\"kv\">\n";
  if (a.is_object() && a.contains("direction") && a["direction"].is_array() && a["direction"].size() == 3) {
    const auto& d = a["direction"];
    h << "<tr><td>direction (world x, y, z)</td><td>(" << Number(d[0].get<double>(), 4) << ", "
      << Number(d[1].get<double>(), 4) << ", " << Number(d[2].get<double>(), 4) << ")</td></tr>\n";
    if (a.contains("point_mm") && a["point_mm"].is_array() && a["point_mm"].size() == 3) {
      const auto& p = a["point_mm"];
      h << "<tr><td>point on the axis (mm)</td><td>(" << Number(p[0].get<double>(), 2) << ", "
        << Number(p[1].get<double>(), 2) << ", " << Number(p[2].get<double>(), 2) << ")</td></tr>\n";
    }
    h << "<tr><td>inclination</td><td>" << JsonNumber(a, "inclination_deg", 2, "&deg;") << "</td></tr>\n"
      << "<tr><td>deviation</td><td>" << JsonNumber(a, "deviation_deg", 2, "&deg;") << "</td></tr>\n"
      << "<tr><td>dispersion</td><td>" << JsonNumber(a, "dispersion_deg", 2, "&deg;") << "</td></tr>\n"
      << "<tr><td>total rotation</td><td>" << JsonNumber(a, "total_rotation_deg", 2, "&deg;") << "</td></tr>\n";
  } else {
    h << "<tr><td>axis</td><td>undefined</td></tr>\n<tr><td colspan=\"2\" class=\"note\">"
      << XmlEscape(a.is_object() ? a.value("reason", std::string()) : std::string()) << "</td></tr>\n";
  }
  h << "</table>\n";
  if (a.is_object() && a.contains("direction") && a["direction"].is_array()) {
    h << "<p class=\"note\">One axis fitted to all steps, pointing anterior. Inclination: its angle above "
         "the horizontal plane (perpendicular to superior). Deviation: the angle of its horizontal projection from "
         "anterior, positive towards medial. Dispersion: RMS angle between the step-to-step helical axes and the "
         "fitted axis.</p>\n";
    if (!IsAngular(motion.step))
      h << "<p class=\"note\"><b>Caveat:</b> this run steps a translation (" << XmlEscape(StepAxisLabel(motion))
        << "), not a rotation. The fitted axis describes only the small rotations the search found along the way; "
           "it is not the axis of a rotation the run imposed, and its direction can be poorly defined.</p>\n";
  } else {
    h << "<p class=\"note\">No axis: it needs at least two feasible steps between which the moving body "
         "rotates measurably.</p>\n";
  }
  h << "<h2>Run</h2>\n<table class=\"kv\">\n"
    << "<tr><td>steps (feasible / done / planned)</td><td>" << JsonNumber(t, "feasible_steps", 0) << " / "
    << JsonNumber(t, "steps", 0) << " / " << JsonNumber(t, "steps_planned", 0) << "</td></tr>\n"
    << "<tr><td>contact evaluations</td><td>" << JsonNumber(t, "evaluations", 0) << " ("
    << JsonNumber(t, "evaluations_per_step", 1) << " per step)</td></tr>\n"
    << "<tr><td>time in steps</td><td>" << FormatDuration(t.value("seconds_in_steps", 0.0)) << " ("
    << FormatDuration(t.value("seconds_per_step", 0.0)) << " per step)</td></tr>\n"
    << "<tr><td>wall time (search and this report)</td><td>" << FormatDuration(wall_seconds) << "</td></tr>\n"
    << "<tr><td>threads</td><td>" << JsonNumber(run.root, "threads", 0) << "</td></tr>\n"
    << "<tr><td>criterion</td><td>"
    << CriterionLabel(motion, false) << (motion.criterion == Criterion::kHamilton ? " (Hamilton)" : " (contact area)")
    << "</td></tr>\n"
    << "</table>\n<p class=\"note\">Files: " << Link(present, "path.csv", "path.csv") << " &middot; "
    << Link(present, "transforms.csv", "transforms.csv") << " &middot; " << Link(present, "run.json", "run.json") << " &middot; "
    << Link(present, "scene.toml", "scene.toml") << "</p>\n</div>\n</div>\n";
}

/// The DOF and measure plots, SVG or PNG.
void HtmlPlots(std::ostream& h, const MotionSpec& motion, const Present& present) {
  h << "<h2>Plots</h2>\n<div class=\"plots\">\n";
  for (const auto& [stem, what] : {std::pair<std::string, std::string>{"dofs", "The six degrees of freedom"},
                                   {"measures", "The measures: f, contact area A (mm&sup2;) and D (mm)"}}) {
    const std::string svg = "plots/" + stem + ".svg", png = "plots/" + stem + ".png";
    const std::string shown = present(svg) ? svg : present(png) ? png : "";
    if (shown.empty()) continue;
    h << "<figure><img src=\"" << shown << "\" alt=\"" << stem << " against the step\"><figcaption>" << what
      << " against " << XmlEscape(StepAxisLabel(motion)) << ". " << Link(present, svg, "SVG");
    if (present(svg) && present(png)) h << " &middot; ";
    h << Link(present, png, "PNG") << "</figcaption></figure>\n";
  }
  h << "</div>\n";
}

/// path.csv as a table (infeasible steps in red), with the stop reasons' legend; closes the page.
void HtmlPathTable(std::ostream& h, const MotionSpec& motion, const PathTable& path) {
  h << "<h2>Path (path.csv)</h2>\n<p class=\"note\">Pose relative to the scene's placement, in the motion frame "
       "(mm, degrees); V the overlap volume (mm&sup3;), D its depth (mm), A the contact area (mm&sup2;), f the "
       "criterion. stop: converged, max_iterations, line_search_stalled, grid (exhaustive), infeasible, or "
       "polish_failed (tracking: the polish ended infeasible and the step kept the capture cross's best). "
       "Infeasible steps in red.</p>\n<div class=\"scroll\"><table>\n<tr>";
  for (const char* c : {"step", "x (mm)", "y (mm)", "z (mm)", "roll (&deg;)", "pitch (&deg;)", "yaw (&deg;)",
                        "V (mm&sup3;)", "D (mm)", "A (mm&sup2;)", "f", "iterations", "evaluations", "stop", "time"})
    h << "<th>" << (std::string_view(c) == "f" ? CriterionLabel(motion, false) : std::string(c)) << "</th>";
  h << "</tr>\n";
  for (size_t i = 0; i < path.rows(); ++i) {
    const bool feasible = std::isfinite(path.f[i]);
    h << (feasible ? "<tr>" : "<tr class=\"bad\">") << "<td>" << Number(path.step[i], 2) << "</td>";
    for (int k = 0; k < 6; ++k) h << "<td>" << Number(path.dof[k][i], k < 3 ? 3 : 2) << "</td>";
    h << "<td>" << Number(path.volume_mm3[i], 3) << "</td><td>" << Number(path.D_mm[i], 3) << "</td><td>"
      << Number(path.area_mm2[i], 2) << "</td><td>" << Number(path.f[i], 3) << "</td><td>" << path.iterations[i]
      << "</td><td>" << path.evaluations[i] << "</td><td>" << XmlEscape(path.stop_reason[i]) << "</td><td>"
      << FormatDuration(path.seconds[i]) << "</td></tr>\n";
  }
  h << "</table></div>\n<p class=\"note\" id=\"stop-legend\"><b>stop</b> (stop_reason): "
       "<code>converged</code> the optimiser met its tolerance; "
       "<code>max_iterations</code> it used every iteration allowed ([optimizer] max_iterations) and stopped "
       "there; <code>line_search_stalled</code> no step along the search direction improved f, so the pose is "
       "the best found; <code>infeasible</code> no pose at this step reaches the contact volume V0 (empty "
       "measures); <code>grid</code> the exhaustive search's best grid point. Any other value is printed as "
       "run.json and path.csv give it.</p>\n<p class=\"note\">Made by jointsynth from this folder's files; every link is relative, so "
       "the folder can be moved or shared as a whole.</p>\n</body>\n</html>\n";
}

// index.html. `present(rel)` tells whether run_dir/rel was written.
std::string IndexHtml(const Scene& scene, const fs::path& run_dir, const RunSummary& run, const PathTable& path,
                      const Present& present, int frames, bool rendered, double wall_seconds) {
  std::ostringstream h;
  HtmlHead(h, scene, run_dir, run);
  HtmlAnimation(h, scene, present, frames, rendered);
  HtmlSummary(h, scene.spec.motion, run, present, wall_seconds);
  HtmlPlots(h, scene.spec.motion, present);
  HtmlPathTable(h, scene.spec.motion, path);
  return h.str();
}

}  // namespace

std::string StepCaption(const Scene& scene, double step, const PathTable* path) {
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

std::string CriterionLabel(const MotionSpec& motion, bool plplot) {
  if (motion.criterion == Criterion::kHamilton) return "f = A/D (mm)";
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

std::string StepAxisLabel(const MotionSpec& motion) {
  return std::string(DofName(motion.step)) + " (" + std::string(DofUnit(motion.step)) + ")";
}

Expected<std::vector<PathFrame>> ReadRunFrames(const Scene& scene, const fs::path& run_dir, const PathTable* path) {
  Expected<std::vector<StepTransform>> transforms = ReadTransformsCsv(run_dir / "transforms.csv");
  if (!transforms.ok()) return transforms.error();
  std::vector<PathFrame> frames;
  for (const StepTransform& t : *transforms) frames.push_back({t.step, t.motion_W, StepCaption(scene, t.step, path)});
  return frames;
}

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
  RenderOptions render_options;
  render_options.camera.view = *view;
  render_options.camera.anatomy = scene.spec.anatomy;
  render_options.focus_W = surfaces.WorldBounds(motions);  // one camera for every frame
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
  std::vector<ContactAreaScratch> scratch(threads);
  const auto render = [&](int worker, const PathFrame& frame) -> Expected<RenderResult> {
    const std::vector<float> patch = surfaces.PatchScalar(frame.motion_W, scratch[worker]);
    RenderBody bodies[2];
    bodies[0].mesh_B = &surfaces.fixed_G();
    bodies[0].X_WB = surfaces.X_WFixed();
    bodies[0].rgba = kFixedColour;
    bodies[1].mesh_B = &surfaces.moving_G();
    bodies[1].X_WB = surfaces.X_WMoving(frame.motion_W);
    bodies[1].rgba = kMovingColour;
    bodies[surfaces.measure_moving() ? 1 : 0].highlight = patch;
    RenderOptions o = render_options;
    o.caption = frame.caption;
    return renderers[worker]->Render(bodies, o);
  };
  // Render a chunk in parallel (each worker its own OSMesa context), then hand it over in order.
  const size_t chunk = static_cast<size_t>(2 * threads);
  for (size_t first = 0; first < frames.size(); first += chunk) {
    const size_t n = std::min(chunk, frames.size() - first);
    std::vector<std::optional<Expected<RenderResult>>> results(n);
    ParallelFor(static_cast<int64_t>(n), threads,
                [&](int worker, int64_t i) { results[i] = render(worker, frames[first + i]); });
    for (size_t i = 0; i < n; ++i) {
      if (!results[i]->ok()) return results[i]->error();
      Expected<bool> taken = sink(first + i, (*results[i])->image);
      if (!taken.ok()) return taken.error();
    }
  }
  return FrameRenderStats{static_cast<int>(frames.size()), threads, Seconds(t0)};
}

Expected<std::vector<fs::path>> WritePathPlots(std::span<const PathTable> runs, const std::string& step_label,
                                               const fs::path& out_dir, PlotFormat format, int width_px,
                                               int height_px, const std::string& title, const std::string& f_label) {
  JOINTSYNTH_DEMAND(!runs.empty());
  if (Expected<bool> made = MakeOutputFolder(out_dir); !made.ok()) return made.error();
  const PlotOptions options{format, width_px, height_px, 0, title};
  const std::string ext = format == PlotFormat::kSvg ? "svg" : "png";
  std::vector<fs::path> written;
  for (const auto& [file, panels] : {std::pair{"dofs." + ext, PathDofPanels(runs, step_label)},
                                     std::pair{"measures." + ext, PathMeasurePanels(runs, step_label, f_label)}}) {
    Expected<fs::path> w = WritePlot(out_dir / file, panels, options);
    if (!w.ok()) return w.error();
    written.push_back(*w);
  }
  return written;
}

Expected<RunReport> WriteRunReport(const Scene& scene, const fs::path& run_dir, const RunReportOptions& options) {
  const auto report_start = std::chrono::steady_clock::now();
  Expected<PathTable> path = ReadPathCsv(run_dir / "path.csv", RunName(run_dir));
  if (!path.ok()) return path.error();
  Expected<RunSummary> summary = ReadRunJson(run_dir / "run.json");
  if (!summary.ok()) return summary.error();
  RunReport report;

  if (options.render && (options.mp4 || options.gif)) {
    Expected<std::vector<PathFrame>> frames = ReadRunFrames(scene, run_dir, &*path);
    if (!frames.ok()) return frames.error();
    if (!frames->empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<std::unique_ptr<VideoWriter>> writers;
      for (const auto& [wanted, format, name] :
           {std::tuple{options.mp4, VideoFormat::kMp4, "animation.mp4"}, std::tuple{options.gif, VideoFormat::kGif, "animation.gif"}}) {
        if (!wanted) continue;
        VideoOptions vo;
        vo.format = format;
        vo.fps = options.fps;
        int w = options.frames.width, h = options.frames.height;
        Expected<std::unique_ptr<VideoWriter>> writer = VideoWriter::Open(run_dir / name, w, h, vo);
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
            return true;
          });
      if (!stats.ok()) return stats.error();  // the writers are destroyed unfinished: no file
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
      report.frames = stats->frames;
      report.render_seconds = Seconds(t0);
    }
  }

  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<PathTable> runs{*path};
  const std::string title = scene.moving.name() + " on " + scene.fixed.name() + " (" + RunName(run_dir) + ")";
  for (PlotFormat format : {PlotFormat::kSvg, PlotFormat::kPng}) {
    Expected<std::vector<fs::path>> plots = WritePathPlots(runs, StepAxisLabel(scene.spec.motion), run_dir / "plots",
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
  const double wall_seconds = options.invocation_start
                                  ? Seconds(*options.invocation_start)
                                  : summary->totals.value("seconds_this_invocation", 0.0) + Seconds(report_start);
  Expected<bool> ok = WriteFileAtomic(report.index_html, IndexHtml(scene, run_dir, *summary, *path, present,
                                                                   report.frames, options.render, wall_seconds));
  if (!ok.ok()) return ok.error();
  report.files.push_back(report.index_html);
  return report;
}

}  // namespace jointsynth
