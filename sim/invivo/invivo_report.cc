#include "sim/invivo/invivo_report.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "bridge/render/plot.h"
#include "sim/run/report_html.h"
#include "sim/run/run_report.h"
#include "sim/run/stability.h"
#include "sim/scene/joint_coordinates.h"
#include "voxel/support/format.h"
#include "voxel/support/xml_escape.h"

namespace jointsynth {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The frames in ascending stepped value (lines through the per-frame predictions).
std::vector<size_t> FrameOrder(const std::vector<InvivoFrame>& frames) {
  std::vector<size_t> order(frames.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return frames[a].step_value < frames[b].step_value; });
  return order;
}

std::vector<PlotPanel> JointPanels(const Scene& scene, const InvivoResult& result) {
  const JointFrame joint = JointFrameOf(scene);
  const Dof step = scene.spec.motion.step;
  const std::string step_label = StepAxisLabel(scene.spec);
  const std::vector<size_t> order = FrameOrder(result.frames);
  std::vector<PlotPanel> panels(kNumJointCoordinates);
  for (int k = 0; k < kNumJointCoordinates; ++k) {
    const JointCoordinate c = JointCoordinate(k);
    PlotPanel& panel = panels[k];
    panel.title = std::string(JointCoordinateLabel(c));
    panel.x_label = step_label;
    panel.y_label = std::string(JointCoordinateName(c)) + " (" + std::string(JointCoordinateUnit(c)) + ")";
    PlotSeries measured{"measured", {}, {}, true}, model{"model (synthesised path)", {}, {}},
        none{"no coupling", {}, {}}, fixed{"fixed axis (Manter)", {}, {}};
    for (size_t i : order) {
      const InvivoFrame& f = result.frames[i];
      const double x = DofToFileUnit(step, f.step_value);
      measured.x.push_back(x);
      measured.y.push_back(joint.OfPose(f.measured)[k]);
      none.x.push_back(x);
      none.y.push_back(f.no_coupling.available ? joint.OfPose(f.no_coupling.pose)[k] : kNaN);
      fixed.x.push_back(x);
      fixed.y.push_back(f.fixed_axis.available ? joint.OfPose(f.fixed_axis.pose)[k] : kNaN);
    }
    for (const StepRecord& s : result.steps) {
      model.x.push_back(DofToFileUnit(step, s.step_value));
      model.y.push_back(s.measures.feasible ? joint.OfPose(s.measures.pose)[k] : kNaN);
    }
    panel.series = {measured, model, none};
    if (result.fixed_axis.available) panel.series.push_back(fixed);
    if (result.stability) {
      // The stability band: the lowest and highest prediction of any variant at each frame.
      PlotSeries lo{"stability band", {}, {}}, hi{"", {}, {}};
      for (size_t i : order) {
        double vmin = kNaN, vmax = kNaN;
        for (const InvivoStabilityVariant& v : result.stability->variants) {
          if (!v.predictions[i].available) continue;
          const double y = joint.OfPose(v.predictions[i].pose)[k];
          vmin = std::isnan(vmin) ? y : std::min(vmin, y);
          vmax = std::isnan(vmax) ? y : std::max(vmax, y);
        }
        const double x = DofToFileUnit(step, result.frames[i].step_value);
        lo.x.push_back(x);
        lo.y.push_back(vmin);
        hi.x.push_back(x);
        hi.y.push_back(vmax);
      }
      panel.series.push_back(std::move(lo));
      panel.series.push_back(std::move(hi));
    }
  }
  return panels;
}

PlotPanel CriterionPanel(const Scene& scene, const InvivoResult& result) {
  const Dof step = scene.spec.motion.step;
  PlotPanel panel;
  panel.title = scene.spec.motion.criterion == Criterion::kCongruence ? "the layer energy U, load-solved"
                                                                      : "the criterion, V0-solved";
  panel.x_label = StepAxisLabel(scene.spec);
  panel.y_label = CriterionLabel(scene.spec.motion, true);
  PlotSeries measured{"at the measured poses", {}, {}, true}, path{"along the synthesised path", {}, {}};
  for (size_t i : FrameOrder(result.frames)) {
    const InvivoFrame& f = result.frames[i];
    measured.x.push_back(DofToFileUnit(step, f.step_value));
    measured.y.push_back(f.measured_f ? *f.measured_f : kNaN);
  }
  for (const StepRecord& s : result.steps) {
    path.x.push_back(DofToFileUnit(step, s.step_value));
    path.y.push_back(s.measures.feasible ? ReportedCriterion(s.measures) : kNaN);
  }
  panel.series = {measured, path};
  return panel;
}

std::string Deg(double v) { return HtmlNumber(v, 2); }

void SummaryRow(std::ostream& h, const std::string& name, const std::string& what, const PredictionSummary& s,
                const std::array<double, 6>& joint) {
  h << "<tr><td style=\"text-align:left\"><b>" << XmlEscape(name) << "</b><br><span class=\"note\">" << what
    << "</span></td>";
  if (!s.available) {
    h << "<td colspan=\"10\" style=\"text-align:left\">refused: " << XmlEscape(s.refusal) << "</td></tr>\n";
    return;
  }
  h << "<td>" << Deg(s.rotation_rmse_deg) << "</td><td>" << Deg(s.rotation_max_deg) << "</td><td>"
    << HtmlNumber(s.translation_rmse_mm, 2) << "</td><td>" << s.frames_without_prediction << " / " << s.frames << "</td>";
  for (int k = 0; k < 6; ++k) h << "<td>" << HtmlNumber(joint[k], 2) << "</td>";
  h << "</tr>\n";
}

Trust VerdictLevel(const InvivoVerdict& v) {
  if (v.beats_both()) return Trust::kGood;
  return v.beats_no_coupling || v.beats_fixed_axis ? Trust::kCaution : Trust::kPoor;
}

void HtmlVerdict(std::ostream& h, const InvivoResult& result) {
  const InvivoVerdict& v = result.verdict;
  const Trust level = VerdictLevel(v);
  h << "<div class=\"verdict " << TrustName(level) << "\" id=\"verdict\"><b>Verdict: the model "
    << (v.beats_both()          ? "beats both baselines"
        : v.beats_no_coupling    ? "beats no coupling but not the fixed axis"
        : v.beats_fixed_axis     ? "beats the fixed axis but not no coupling"
                                 : "beats neither baseline")
    << "</b> (rotation RMSE: model " << Deg(result.model.rotation_rmse_deg) << "&deg;, no coupling "
    << Deg(result.no_coupling.rotation_rmse_deg) << "&deg;, fixed axis "
    << (result.fixed_axis.available ? Deg(result.fixed_axis.rotation_rmse_deg) + "&deg;" : std::string("refused"))
    << "; to beat a baseline the model must be lower by min(0.5&deg;, 25%)).<br><span class=\"note\">"
    << XmlEscape(v.text) << "</span></div>\n";
}

void HtmlErrorTable(std::ostream& h, const Scene& scene, const InvivoResult& result) {
  h << "<h2>Errors against the measured motion</h2>\n<div class=\"scroll\"><table>\n<tr><th style=\"text-align:left\">"
       "prediction</th><th>rotation RMSE (&deg;)</th><th>rotation max (&deg;)</th><th>translation RMSE (mm)</th>"
       "<th>frames without prediction</th>";
  static const char* kHeads[6] = {"DF RMSE (&deg;)", "INV RMSE (&deg;)", "IR RMSE (&deg;)", "MED RMSE (mm)",
                                  "ANT RMSE (mm)", "SUP RMSE (mm)"};
  for (const char* head : kHeads) h << "<th>" << head << "</th>";
  h << "</tr>\n";
  SummaryRow(h, "model", "the synthesised path, interpolated at each frame's stepped value", result.model,
             JointCoordinateRmse(scene, result.frames, &InvivoFrame::model));
  SummaryRow(h, "no coupling", "the stepped DOF alone, every other at its scanned value", result.no_coupling,
             JointCoordinateRmse(scene, result.frames, &InvivoFrame::no_coupling));
  SummaryRow(h, "fixed axis", "a rotation about Manter's cadaver-average axis (42&deg; / 16&deg;)", result.fixed_axis,
             JointCoordinateRmse(scene, result.frames, &InvivoFrame::fixed_axis));
  SummaryRow(h, "measured-function bound",
             "the measured poses binned by stepped value: a floor for any prediction that is a function of it",
             result.measured_function, JointCoordinateRmse(scene, result.frames, &InvivoFrame::measured_function));
  h << "</table></div>\n<p class=\"note\">Rotation error: the angle of R<sub>predicted</sub><sup>T</sup>"
       "R<sub>measured</sub>; a frame without a prediction counts 180&deg; (and the talus's extent of translation). Translation: the distance between the "
       "predicted and measured positions of the talus's origin. DF, INV, IR, MED, ANT, SUP: the joint coordinates "
       "(docs/coordinates.md), predicted minus measured.</p>\n";
}

std::vector<TrustItem> InvivoTrustItems(const Scene& scene, const InvivoResult& result) {
  std::vector<TrustItem> items;
  int feasible = 0;
  for (const StepRecord& s : result.steps) feasible += s.measures.feasible;
  const int steps = static_cast<int>(result.steps.size());
  items.push_back({feasible == steps ? Trust::kGood : feasible * 2 > steps ? Trust::kCaution : Trust::kPoor,
                   "The synthesised path", std::to_string(feasible) + " of " + std::to_string(steps) +
                                               " steps feasible (run/ holds the path and its own page)."});
  const int without = result.model.frames_without_prediction, frames = result.model.frames;
  items.push_back({without == 0 ? Trust::kGood : Trust::kCaution, "Frames the model predicts",
                   std::to_string(frames - without) + " of " + std::to_string(frames) +
                       (without ? " (a frame without a prediction lies between infeasible steps and counts as the worst case, 180&deg;)."
                                : ".")});
  int measured_infeasible = 0;
  for (const InvivoFrame& f : result.frames) measured_infeasible += !f.measured_f.has_value();
  items.push_back({measured_infeasible == 0 ? Trust::kGood : Trust::kCaution, "The measured poses in this scene",
                   std::to_string(frames - measured_infeasible) + " of " + std::to_string(frames) +
                       (scene.spec.motion.criterion == Criterion::kCongruence
                            ? " carry the load on the layer (the others: the load solve found no balance there)."
                            : " reach the contact volume V0 when pressed (the others lie where the scene's bones "
                              "cannot be in contact at V0).")});
  const bool floor_above = result.measured_function.rotation_rmse_deg >
                           result.no_coupling.rotation_rmse_deg - result.verdict.margin_no_coupling_deg;
  items.push_back({floor_above ? Trust::kPoor : Trust::kGood, "Reachability of the target",
                   "the measured-function bound is " + Deg(result.measured_function.rotation_rmse_deg) +
                       "&deg; of rotation RMSE" +
                       (floor_above ? ": above what beating no coupling needs, so no prediction that is a function "
                                      "of the stepped value can win here."
                                    : ", below what beating no coupling needs.")});
  if (result.stability) {
    const bool stable = result.stability->band_deg <= kStableBandDeg;
    items.push_back({stable ? Trust::kGood : Trust::kPoor, "Stability",
                     "the prediction moves by at most " + Deg(result.stability->band_deg) + "&deg; over " +
                         std::to_string(result.stability->variants.size()) +
                         " variants of its uncertain inputs (threshold 1&deg;; invivo.json lists them)."});
  }
  return items;
}

}  // namespace

std::array<double, 6> JointCoordinateRmse(const Scene& scene, const std::vector<InvivoFrame>& frames,
                                          FramePrediction InvivoFrame::*which) {
  const JointFrame joint = JointFrameOf(scene);
  std::array<double, 6> sum{};
  int n = 0;
  for (const InvivoFrame& f : frames) {
    const FramePrediction& p = f.*which;
    if (!p.available) continue;
    const JointCoordinates predicted = joint.OfPose(p.pose), measured = joint.OfPose(f.measured);
    for (int k = 0; k < 6; ++k) sum[k] += (predicted[k] - measured[k]) * (predicted[k] - measured[k]);
    ++n;
  }
  std::array<double, 6> rmse;
  for (int k = 0; k < 6; ++k) rmse[k] = n ? std::sqrt(sum[k] / n) : kNaN;
  return rmse;
}

Expected<std::vector<std::filesystem::path>> WriteInvivoPlots(const std::filesystem::path& dir, const Scene& scene,
                                                              const InvivoResult& result) {
  std::vector<std::filesystem::path> written;
  const std::vector<PlotPanel> dofs = JointPanels(scene, result);
  const PlotPanel f = CriterionPanel(scene, result);
  for (PlotFormat format : {PlotFormat::kSvg, PlotFormat::kPng}) {
    const std::string ext = format == PlotFormat::kSvg ? ".svg" : ".png";
    PlotOptions o;
    o.format = format;
    o.title = "In vivo: measured against predicted (the talus relative to the calcaneus)";
    Expected<std::filesystem::path> d = WritePlot(dir / ("dofs" + ext), dofs, o);
    if (!d.ok()) return d.error();
    written.push_back(*d);
    o.width_px = 900;
    o.height_px = 600;
    o.title = "In vivo: the criterion at the measured poses and along the path";
    Expected<std::filesystem::path> c = WritePlot(dir / ("f" + ext), std::span<const PlotPanel>(&f, 1), o);
    if (!c.ok()) return c.error();
    written.push_back(*c);
  }
  return written;
}

std::string InvivoIndexHtml(const Scene& scene, const InvivoResult& result, const InvivoRunInfo& info,
                            const std::function<bool(const std::string&)>& present) {
  const Dof step = scene.spec.motion.step;
  const std::string unit(DofUnit(step));
  std::ostringstream h;
  HtmlPageHead(h, "jointsynth in vivo: " + scene.moving.name() + " on " + scene.fixed.name());
  h << "<h1>In vivo: " << XmlEscape(scene.moving.name()) << " on " << XmlEscape(scene.fixed.name())
    << ", synthesised against measured</h1>\n";
  HtmlVerdict(h, result);
  h << "<p class=\"sub\">Scene <code>" << XmlEscape(info.scene_file) << "</code> &middot; kinematics <code>"
    << XmlEscape(info.fixed_kinematics) << "</code> (fixed) and <code>" << XmlEscape(info.moving_kinematics)
    << "</code> (moving) &middot; " << result.frames.size() << " frames, " << XmlEscape(StepAxisLabel(scene.spec))
    << " measured " << HtmlNumber(DofToFileUnit(step, result.measured_lo), 2) << " &hellip; "
    << HtmlNumber(DofToFileUnit(step, result.measured_hi), 2) << " " << unit << "; path "
    << FormatDouble(result.path_motion.StepValueInFileUnit(result.path_motion.from)) << " &hellip; "
    << FormatDouble(result.path_motion.StepValueInFileUnit(result.path_motion.to)) << " by "
    << FormatDouble(result.path_motion.StepValueInFileUnit(result.path_motion.by)) << " " << unit << " ("
    << (scene.spec.method == Method::kThesis ? "thesis" : "robust") << " method) &middot; "
    << FootSideName(SideOf(scene.spec.anatomy)) << " side</p>\n";
  HtmlErrorTable(h, scene, result);
  HtmlTrustPanel(h, "How much to trust this comparison", InvivoTrustItems(scene, result));
  h << "<h2>Plots</h2>\n<div class=\"plots\">\n";
  HtmlFigure(h, present, "dofs.svg", "dofs.png", "the joint coordinates, measured and predicted",
             "The six joint coordinates of every measured frame (markers) and of each prediction (lines), against "
             "the measured " + XmlEscape(std::string(DofName(step))) + ".");
  HtmlFigure(h, present, "f.svg", "f.png", "the criterion at the measured poses and along the path",
             "The criterion " + CriterionLabel(scene.spec.motion, false) +
                 ", V0-solved at each measured pose (markers) and along the synthesised path (line).");
  h << "</div>\n<p class=\"note\">Files: " << HtmlLink(present, "invivo.json", "invivo.json") << " &middot; "
    << HtmlLink(present, "invivo.csv", "invivo.csv") << " &middot; " << HtmlLink(present, "invivo.md", "invivo.md")
    << " &middot; " << HtmlLink(present, "run/index.html", "the synthesised path (run/)") << "</p>\n";
  HtmlPageEnd(h);
  return h.str();
}

}  // namespace jointsynth
