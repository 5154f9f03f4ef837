#include "sim/run/run_page.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <map>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "sim/run/run_report.h"
#include "sim/scene/joint_coordinates.h"
#include "sim/search/axis_fit.h"
#include "voxel/base/warnings.h"
#include "voxel/support/format.h"
#include "voxel/support/xml_escape.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

// The fields of run.json the page shows.
struct RunSummary {
  nlohmann::json root, totals, axis, warnings;
};

Expected<RunSummary> ParseRunJson(const std::string& text, const fs::path& file) {
  RunSummary s;
  try {
    s.root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return Error{file.string(), 0, "", std::string("not valid JSON: ") + e.what()};
  }
  if (!s.root.is_object() || !s.root.contains("totals") || !s.root.contains("axis"))
    return Error{file.string(), 0, "", "not a run.json: no \"totals\" or \"axis\""};
  s.totals = s.root["totals"];
  s.axis = s.root["axis"];
  s.warnings = s.root.value("warnings", nlohmann::json::object());
  return s;
}

double Get(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

bool AxisValid(const RunSummary& run) {
  return run.axis.is_object() && run.axis.contains("direction") && run.axis["direction"].is_array() &&
         run.axis["direction"].size() == 3;
}

std::string Deg(double v, int decimals = 1) { return HtmlNumber(v, decimals) + "&deg;"; }

// The run folder's name, also for "runs/track/".
std::string RunName(const fs::path& dir) {
  const fs::path p = dir.lexically_normal();
  return (p.has_filename() ? p.filename() : p.parent_path().filename()).string();
}

TrustItem AxisItem(const Scene& scene, const RunSummary& run) {
  TrustItem item{Trust::kGood, "Axis of rotation", ""};
  if (!AxisValid(run)) {
    item.level = Trust::kPoor;
    item.detail = "no axis: it needs two feasible steps between which the talus rotates measurably.";
    return item;
  }
  const double dispersion = Get(run.axis, "dispersion_deg");
  item.level = dispersion <= kWellDefinedDispersionDeg    ? Trust::kGood
               : dispersion <= kPoorlyDefinedDispersionDeg ? Trust::kCaution
                                                           : Trust::kPoor;
  item.detail = "the step-to-step axes spread " + Deg(dispersion) + " (RMS) about the fitted one, so the axis is " +
                (item.level == Trust::kGood      ? "well defined"
                 : item.level == Trust::kCaution ? "only roughly defined"
                                                 : "poorly defined: the per-step axes disagree") +
                " (well defined up to " + Deg(kWellDefinedDispersionDeg, 0) + "; the screw phantoms, whose axes are " +
                "known and found within 2&deg;, give 3&ndash;7&deg;).";
  if (!IsAngular(scene.spec.motion.step)) {
    item.level = std::max(item.level, Trust::kCaution);
    item.detail += " This run steps a translation: the axis describes only the small rotations the search found "
                   "along the way, not a rotation the run imposed.";
  }
  return item;
}

TrustItem SearchItem(const PathTable& path) {
  std::map<std::string, int> ends;
  int feasible = 0;
  for (size_t i = 0; i < path.rows(); ++i) {
    if (path.stop_reason[i] == "infeasible") continue;
    ++feasible;
    ++ends[path.stop_reason[i]];
  }
  TrustItem item{Trust::kGood, "How the steps' searches ended", ""};
  const int converged = ends["converged"] + ends["grid"];
  if (feasible == 0) {
    item.level = Trust::kPoor;
    item.detail = "no feasible step.";
    return item;
  }
  if (converged == feasible) {
    item.detail = ends["grid"] ? "every feasible step is the best point of the exhaustive grid."
                               : "every feasible step's optimiser met its tolerance (converged).";
    return item;
  }
  item.level = Trust::kCaution;
  static const std::map<std::string, std::string, std::less<>> kMeaning = {
      {"line_search_stalled", "no step along the search direction improved f: the pose is the best found, not a "
                              "verified optimum"},
      {"max_iterations", "the optimiser used every iteration allowed ([optimizer] max_iterations)"},
      {"polish_failed", "the tracking polish ended infeasible; the step kept the capture cross's best"}};
  std::string parts;
  for (const auto& [reason, count] : ends) {
    if (reason == "converged" || reason == "grid" || count == 0) continue;
    const auto it = kMeaning.find(reason);
    parts += (parts.empty() ? "" : "; ") + std::to_string(count) + " of " + std::to_string(feasible) + " ended <code>" +
             XmlEscape(reason) + "</code>" + (it != kMeaning.end() ? " (" + it->second + ")" : "");
  }
  item.detail = std::to_string(converged) + " of " + std::to_string(feasible) + " feasible steps converged; " + parts + ".";
  return item;
}

TrustItem FeasibleItem(const PathTable& path, const RunSummary& run) {
  int infeasible = 0;
  for (const std::string& reason : path.stop_reason) infeasible += reason == "infeasible";
  const int steps = static_cast<int>(path.rows());
  TrustItem item{Trust::kGood, "Feasible steps", ""};
  item.detail = std::to_string(steps - infeasible) + " of " + std::to_string(steps) + " steps reached the contact volume";
  const double planned = Get(run.totals, "steps_planned");
  if (std::isfinite(planned) && planned > steps)
    item.detail += " (" + std::to_string(steps) + " of " + FormatDouble(planned) + " planned steps done: continue with --resume)";
  if (infeasible > 0) {
    item.level = 2 * infeasible > steps ? Trust::kPoor : Trust::kCaution;
    item.detail += "; infeasible steps have no pose and are left out of the axis and the plots";
  }
  item.detail += ".";
  return item;
}

TrustItem WarningsItem(const RunSummary& run) {
  TrustItem item{Trust::kGood, "Warnings", "none (run.json &ldquo;warnings&rdquo;)."};
  std::string parts;
  for (int w = 0; w < kNumWarnings; ++w) {
    const double n = Get(run.warnings, std::string(WarningName(Warning(w))).c_str());
    if (!(n > 0)) continue;
    parts += (parts.empty() ? "" : "; ") + FormatDouble(n) + " &times; " + XmlEscape(std::string(WarningDescription(Warning(w)))) +
             " (<code>" + std::string(WarningName(Warning(w))) + "</code>)";
  }
  if (parts.empty()) return item;
  const size_t warned = run.warnings.contains("per_step") && run.warnings["per_step"].is_array()
                            ? run.warnings["per_step"].size() : 0;
  item.level = Trust::kCaution;
  item.detail = parts + ", in " + std::to_string(warned) + " steps (per step in run.json).";
  return item;
}

TrustItem CadaverItem(const RunSummary& run) {
  TrustItem item{Trust::kCaution, "The axis beside cadaver series", ""};
  if (!AxisValid(run)) {
    item.detail = "no axis to compare.";
    return item;
  }
  const double inc = Get(run.axis, "inclination_deg"), dev = Get(run.axis, "deviation_deg");
  item.detail = "this run " + Deg(inc) + " inclination / " + Deg(dev) + " deviation";
  int inside = 0;
  for (const CadaverAxisSeries& s : kCadaverAxisSeries) {
    const bool in = inc >= s.inclination_min_deg && inc <= s.inclination_max_deg && dev >= s.deviation_min_deg &&
                    dev <= s.deviation_max_deg;
    inside += in;
    item.detail += "; " + std::string(s.source) + " (" + std::to_string(s.specimens) + " specimens) " +
                   Deg(s.inclination_deg, 0) + " (" + Deg(s.inclination_min_deg, 0) + "&ndash;" +
                   Deg(s.inclination_max_deg, 0) + ") / " + Deg(s.deviation_deg, 0) + " (" +
                   Deg(s.deviation_min_deg, 0) + "&ndash;" + Deg(s.deviation_max_deg, 0) + "): " +
                   (in ? "inside its ranges" : "outside");
  }
  item.detail += ". Inclination above the plane perpendicular to superior, deviation from anterior towards medial, "
                 "in the scene's [anatomy] frame.";
  if (inside > 0) item.level = Trust::kGood;
  return item;
}

void HtmlTitle(std::ostream& h, const Scene& scene, const RunSummary& run) {
  const MotionSpec& motion = scene.spec.motion;
  h << "<h1>Path of motion: " << XmlEscape(scene.moving.name()) << " on " << XmlEscape(scene.fixed.name()) << "</h1>\n";
  h << "<p class=\"sub\">Scene <code>" << XmlEscape(run.root.value("scene_file", std::string())) << "</code> &middot; "
    << XmlEscape(run.root.value("command", std::string())) << " (jointsynth " << XmlEscape(run.root.value("version", std::string()))
    << ", method " << (scene.spec.method == Method::kThesis ? "thesis" : "robust") << ") &middot; stepping "
    << XmlEscape(StepAxisLabel(scene.spec)) << " from " << FormatDouble(motion.StepValueInFileUnit(motion.from))
    << " to " << FormatDouble(motion.StepValueInFileUnit(motion.to)) << " by " << FormatDouble(motion.StepValueInFileUnit(motion.by))
    << " &middot; " << FootSideName(SideOf(scene.spec.anatomy)) << " side ([anatomy])";
  if (!run.root.value("complete", true)) h << " &middot; <b>incomplete run</b> (continue with --resume)";
  h << "</p>\n";
}

/// The animation (or the poster) with its caption and download links.
void HtmlAnimation(std::ostream& h, const Scene& scene, const Present& present, const RunPageMedia& media) {
  const std::string fixed = scene.fixed.name(), moving = scene.moving.name();
  const bool measure_moving = scene.spec.motion.area_over == AreaOver::kMoving;
  h << "<figure>\n";
  if (present("animation.gif"))
    h << "<img src=\"animation.gif\" width=\"640\" alt=\"animation of the path of motion, " << media.frames << " frames\">\n";
  else if (present("poster.png"))
    h << "<img src=\"poster.png\" width=\"640\" alt=\"the middle step of the path\">\n";
  h << "<figcaption>";
  if (media.frames > 0) {
    h << "The " << media.frames << " feasible steps. " << XmlEscape(moving) << " (blue, semi-transparent) moves on "
      << XmlEscape(fixed) << " (beige); red: the contact patch on " << XmlEscape(measure_moving ? moving : fixed)
      << " (the surface whose area is A). ";
  } else if (!media.rendered) {
    h << "No animation (rendering skipped). ";
  } else {
    h << "No feasible step: nothing to animate. ";
  }
  std::string links;
  for (const auto& [rel, text] : {std::pair<std::string, std::string>{"animation.mp4", "MP4"},
                                  {"animation.gif", "GIF"}, {"poster.png", "middle step (PNG)"}}) {
    const std::string l = HtmlLink(present, rel, text);
    if (!l.empty()) links += (links.empty() ? "" : " &middot; ") + l;
  }
  if (!links.empty()) h << "Download: " << links << ".";
  h << "</figcaption>\n</figure>\n";
}

void HtmlAxis(std::ostream& h, const RunSummary& run) {
  const nlohmann::json& a = run.axis;
  h << "<h2 style=\"margin-top:0\">Axis of rotation</h2>\n<table class=\"kv\">\n";
  if (!AxisValid(run)) {
    h << "<tr><td>axis</td><td>undefined</td></tr>\n<tr><td colspan=\"2\" class=\"note\">"
      << XmlEscape(a.is_object() ? a.value("reason", std::string()) : std::string()) << "</td></tr>\n</table>\n";
    return;
  }
  const double dispersion = Get(a, "dispersion_deg");
  const bool defined = dispersion <= kPoorlyDefinedDispersionDeg;
  const std::string cls = defined ? "" : " class=\"weak\"";
  const auto& d = a["direction"];
  h << "<tr><td>direction (world x, y, z)</td><td" << cls << ">(" << HtmlNumber(d[0].get<double>(), 4) << ", "
    << HtmlNumber(d[1].get<double>(), 4) << ", " << HtmlNumber(d[2].get<double>(), 4) << ")</td></tr>\n";
  if (a.contains("point_mm") && a["point_mm"].is_array() && a["point_mm"].size() == 3) {
    const auto& p = a["point_mm"];
    h << "<tr><td>point on the axis (mm)</td><td" << cls << ">(" << HtmlNumber(p[0].get<double>(), 1) << ", "
      << HtmlNumber(p[1].get<double>(), 1) << ", " << HtmlNumber(p[2].get<double>(), 1) << ")</td></tr>\n";
  }
  h << "<tr><td>inclination</td><td" << cls << ">" << Deg(Get(a, "inclination_deg")) << "</td></tr>\n"
    << "<tr><td>deviation</td><td" << cls << ">" << Deg(Get(a, "deviation_deg")) << "</td></tr>\n"
    << "<tr><td>dispersion</td><td>" << Deg(dispersion) << (defined ? "" : " (poorly defined)") << "</td></tr>\n"
    << "<tr><td>total rotation</td><td>" << Deg(Get(a, "total_rotation_deg")) << "</td></tr>\n</table>\n";
  h << "<p class=\"note\">One axis fitted to all steps, pointing anterior. Inclination: its angle above the "
       "horizontal plane (perpendicular to superior). Deviation: the angle of its horizontal projection from "
       "anterior, positive towards medial. Dispersion: RMS angle between the step-to-step helical axes and the "
       "fitted axis.</p>\n";
}

void HtmlTotals(std::ostream& h, const MotionSpec& motion, const RunSummary& run, const Present& present,
                double wall_seconds) {
  const nlohmann::json& t = run.totals;
  const auto count = [&](const char* key) { return HtmlNumber(Get(t, key), 0); };
  h << "<h2>Run</h2>\n<table class=\"kv\">\n"
    << "<tr><td>steps (feasible / done / planned)</td><td>" << count("feasible_steps") << " / " << count("steps")
    << " / " << count("steps_planned") << "</td></tr>\n"
    << "<tr><td>contact evaluations</td><td>" << count("evaluations") << " ("
    << HtmlNumber(Get(t, "evaluations_per_step"), 1) << " per step)</td></tr>\n"
    << "<tr><td>time in steps</td><td>" << FormatDuration(Get(t, "seconds_in_steps")) << " ("
    << FormatDuration(Get(t, "seconds_per_step")) << " per step)</td></tr>\n"
    << "<tr><td>wall time (search and this report)</td><td>" << FormatDuration(wall_seconds) << "</td></tr>\n"
    << "<tr><td>threads</td><td>" << HtmlNumber(Get(run.root, "threads"), 0) << "</td></tr>\n"
    << "<tr><td>criterion</td><td>" << CriterionLabel(motion, false)
    << " (" << CriterionName(motion) << ")</td></tr>\n"
    << "</table>\n<p class=\"note\">Files: " << HtmlLink(present, "path.csv", "path.csv") << " &middot; "
    << HtmlLink(present, "transforms.csv", "transforms.csv") << " &middot; " << HtmlLink(present, "run.json", "run.json")
    << " &middot; " << HtmlLink(present, "scene.toml", "scene.toml") << "</p>\n";
}

void HtmlViewsAndPlots(std::ostream& h, const SceneSpec& spec, const Present& present, const RunPageMedia& media) {
  if (!media.views.empty()) {
    h << "<h2>Views of the middle step</h2>\n<div class=\"top\">\n";
    for (const auto& [rel, caption] : media.views) HtmlFigure(h, present, "", rel, caption, caption);
    h << "</div>\n";
  }
  h << "<h2>Plots</h2>\n<div class=\"plots\">\n";
  const std::string against = " against " + XmlEscape(StepAxisLabel(spec)) + ".";
  HtmlFigure(h, present, "plots/dofs.svg", "plots/dofs.png", "the joint coordinates against the step",
             "The six joint coordinates (docs/coordinates.md: the talus relative to the calcaneus)" + against);
  HtmlFigure(h, present, "plots/measures.svg", "plots/measures.png", "the measures against the step",
             "The measures: " + CriterionLabel(spec.motion, false) + ", contact area A (mm&sup2;) and D (mm)" + against);
  h << "</div>\n";
}

/// path.csv as a table in the joint coordinates (infeasible steps in red), with the stop reasons'
/// legend.
void HtmlPathTable(std::ostream& h, const SceneSpec& spec, const PathTable& path) {
  std::vector<const std::vector<double>*> joint;
  for (const char* column : kJointCoordinateColumns) joint.push_back(path.Column(column));
  const bool anatomical = std::all_of(joint.begin(), joint.end(), [](const auto* c) { return c != nullptr; });
  h << "<h2>Path (path.csv)</h2>\n<p class=\"note\">"
    << (anatomical ? "The talus relative to the calcaneus in the joint coordinates (degrees, mm; positive: "
                     "dorsiflexion, inversion, internal rotation, medial, anterior, superior)"
                   : "Pose relative to the scene's placement, in the motion frame (mm, degrees)")
    << "; V the overlap volume (mm&sup3;), D its depth (mm), A the contact area (mm&sup2;), f the criterion. "
       "Infeasible steps in red; every column of path.csv (the motion-frame pose too) is in the file.</p>\n"
       "<div class=\"scroll\"><table>\n<tr><th>step: " << XmlEscape(StepAxisLabel(spec)) << "</th>";
  static const char* kJointHeads[6] = {"DF (&deg;)", "INV (&deg;)", "IR (&deg;)", "MED (mm)", "ANT (mm)", "SUP (mm)"};
  static const char* kDofHeads[6] = {"x (mm)", "y (mm)", "z (mm)", "roll (&deg;)", "pitch (&deg;)", "yaw (&deg;)"};
  for (int k = 0; k < 6; ++k) h << "<th>" << (anatomical ? kJointHeads[k] : kDofHeads[k]) << "</th>";
  for (const std::string& c : std::initializer_list<std::string>{"V (mm&sup3;)", "D (mm)", "A (mm&sup2;)",
                                                                CriterionLabel(spec.motion, false), "iterations",
                                                                "evaluations", "stop", "time (s)"})
    h << "<th>" << c << "</th>";
  h << "</tr>\n";
  for (size_t i = 0; i < path.rows(); ++i) {
    const bool feasible = std::isfinite(path.f[i]);
    h << (feasible ? "<tr>" : "<tr class=\"bad\">") << "<td>" << FormatDouble(path.step[i]) << "</td>";
    for (int k = 0; k < 6; ++k) {
      const double v = anatomical ? (*joint[k])[i] : path.dof[k][i];
      h << "<td>" << (feasible ? HtmlNumber(v, anatomical ? (k < 3 ? 2 : 3) : (k < 3 ? 3 : 2)) : "") << "</td>";
    }
    h << "<td>" << (feasible ? HtmlNumber(path.volume_mm3[i], 3) : "") << "</td><td>"
      << (feasible ? HtmlNumber(path.D_mm[i], 3) : "") << "</td><td>" << (feasible ? HtmlNumber(path.area_mm2[i], 2) : "")
      << "</td><td>" << (feasible ? HtmlNumber(path.f[i], 3) : "") << "</td><td>" << path.iterations[i] << "</td><td>"
      << path.evaluations[i] << "</td><td>" << XmlEscape(path.stop_reason[i]) << "</td><td>"
      << HtmlNumber(path.seconds[i], 3) << "</td></tr>\n";
  }
  h << "</table></div>\n<p class=\"note\" id=\"stop-legend\"><b>stop</b> (stop_reason): "
       "<code>converged</code> the optimiser met its tolerance; "
       "<code>max_iterations</code> it used every iteration allowed ([optimizer] max_iterations) and stopped "
       "there; <code>line_search_stalled</code> no step along the search direction improved f, so the pose is "
       "the best found; <code>polish_failed</code> the tracking polish ended infeasible and the step kept the "
       "capture cross's best; <code>infeasible</code> no pose at this step reaches the contact volume V0 (empty "
       "measures); <code>grid</code> the exhaustive search's best grid point.</p>\n";
}

}  // namespace

Expected<std::vector<TrustItem>> RunTrustItems(const Scene& scene, const std::string& run_json,
                                               const fs::path& run_json_file, const PathTable& path) {
  Expected<RunSummary> run = ParseRunJson(run_json, run_json_file);
  if (!run.ok()) return run.error();
  return std::vector<TrustItem>{AxisItem(scene, *run), SearchItem(path), FeasibleItem(path, *run), WarningsItem(*run),
                                CadaverItem(*run)};
}

Expected<std::string> RunIndexHtml(const Scene& scene, const fs::path& run_dir, const std::string& run_json,
                                   const PathTable& path, const Present& present, const RunPageMedia& media,
                                   double wall_seconds) {
  const fs::path json_file = run_dir / "run.json";
  Expected<RunSummary> run = ParseRunJson(run_json, json_file);
  if (!run.ok()) return run.error();
  Expected<std::vector<TrustItem>> trust = RunTrustItems(scene, run_json, json_file, path);
  if (!trust.ok()) return trust.error();
  std::ostringstream h;
  HtmlPageHead(h, "jointsynth: " + scene.moving.name() + " on " + scene.fixed.name() + " (" + RunName(run_dir) + ")");
  HtmlTitle(h, scene, *run);
  HtmlTrustPanel(h, "How much to trust this", *trust);
  h << "<div class=\"top\">\n";
  HtmlAnimation(h, scene, present, media);
  h << "<div>\n";
  HtmlAxis(h, *run);
  HtmlTotals(h, scene.spec.motion, *run, present, wall_seconds);
  h << "</div>\n</div>\n";
  HtmlViewsAndPlots(h, scene.spec, present, media);
  HtmlPathTable(h, scene.spec, path);
  HtmlPageEnd(h);
  return h.str();
}

}  // namespace jointsynth
