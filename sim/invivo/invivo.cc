// See invivo.h.
#include "sim/invivo/invivo.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "bridge/render/plot.h"
#include "sim/invivo/invivo_report.h"
#include "sim/run/run_files.h"
#include "sim/run/stability.h"
#include "voxel/support/atomic_file.h"

namespace jointsynth {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double WrapDeg(double deg) {
  double w = std::fmod(deg + 180.0, 360.0);
  if (w <= 0) w += 360.0;
  return w - 180.0;
}

double RotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  // The angle of aᵀ·b, from its quaternion (accurate for small angles, unlike acos of the trace).
  const Eigen::Quaterniond q(a.transpose() * b);
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w())) / kDeg;
}

// The stepped value of the pose of a rotation by θ about d_W through c (no translation).
double SteppedValueOfRotation(const Eigen::Vector3d& d_W, const Eigen::Vector3d& c_W,
                              const Eigen::Matrix3d& R_WN, Dof step, double theta) {
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = Eigen::AngleAxisd(theta, d_W).toRotationMatrix();
  motion.translation() = c_W - motion.linear() * c_W;
  return WorldMotionToPose(motion, c_W, R_WN)[static_cast<int>(step)];
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

constexpr const char* kDofColumn[6] = {"x_mm", "y_mm", "z_mm", "roll_deg", "pitch_deg", "yaw_deg"};

}  // namespace

Eigen::Vector3d ManterAxis_W(const AnatomicalFrame& anatomy) {
  const double inc = kManterInclinationDeg * kDeg, dev = kManterDeviationDeg * kDeg;
  const Eigen::Vector3d d = std::sin(inc) * anatomy.superior_W.normalized() +
                            std::cos(inc) * (std::cos(dev) * anatomy.anterior_W.normalized() +
                                             std::sin(dev) * anatomy.medial_W.normalized());
  return d.normalized();
}

MotionSpec InvivoPathMotion(const MotionSpec& motion, const std::vector<double>& stepped_values) {
  JOINTSYNTH_DEMAND(!stepped_values.empty() && motion.by != 0);
  const auto [lo, hi] = std::minmax_element(stepped_values.begin(), stepped_values.end());
  const double by = std::abs(motion.by);
  MotionSpec out = motion;
  out.by = by;
  out.from = std::floor(*lo / by + 1e-9) * by;
  out.to = std::ceil(*hi / by - 1e-9) * by;
  return out;
}

std::optional<double> FixedAxisAngle(const Eigen::Vector3d& d_W, const Eigen::Vector3d& origin_W_mm,
                                     const Eigen::Matrix3d& R_WN, Dof step, double s) {
  const auto g = [&](double theta) { return SteppedValueOfRotation(d_W, origin_W_mm, R_WN, step, theta) - s; };
  const double g0 = g(0.0);
  if (g0 == 0) return 0.0;
  // Scan outwards from 0 in both directions at once, so that the root nearest 0 is found first.
  constexpr double kScan = 0.25 * kDeg, kLimit = 90.0 * kDeg;
  for (int side_step = 1; side_step * kScan < kLimit; ++side_step) {
    for (const double sign : {1.0, -1.0}) {
      const double a = sign * (side_step - 1) * kScan;
      const double b = sign * std::min(side_step * kScan, kLimit - 1e-12);
      double ga = g(a), gb = g(b);
      if (gb == 0) return b;
      if ((ga < 0) == (gb < 0)) continue;
      double lo = a, hi = b;
      for (int it = 0; it < 200 && lo != hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (mid == lo || mid == hi) break;
        const double gm = g(mid);
        if (gm == 0) { lo = hi = mid; break; }
        if ((gm < 0) == (ga < 0)) { lo = mid; ga = gm; } else { hi = mid; gb = gm; }
      }
      const double root = std::abs(ga) < std::abs(gb) ? lo : hi;
      // A sign change across a wrap of the angle (atan2's ±180°) is not a root.
      if (std::abs(g(root)) < 1e-9) return root;
    }
  }
  return std::nullopt;
}

InvivoWorstCase WorstCaseFor(const Scene& scene) {
  const VoxelGrid& g = scene.moving.grid();
  InvivoWorstCase w;
  w.translation_mm = (g.dims().cast<double>() * g.voxel_mm()).norm();
  return w;
}

MeasuredOffset MeanOffsetFromScan(const Scene& scene, const std::vector<MeasuredFrame>& measured) {
  MeasuredOffset o;
  if (measured.empty()) return o;
  for (const MeasuredFrame& f : measured) {
    o.mean_distance_mm += (f.motion_W * scene.origin_W_mm - scene.origin_W_mm).norm();
    o.mean_angle_deg += Eigen::AngleAxisd(f.motion_W.linear()).angle() * 180.0 / M_PI;
  }
  o.mean_distance_mm /= measured.size();
  o.mean_angle_deg /= measured.size();
  return o;
}

std::optional<Error> CheckSubjectMatch(const Scene& scene, const std::vector<MeasuredFrame>& measured,
                                       const std::filesystem::path& moving_file) {
  const MeasuredOffset o = MeanOffsetFromScan(scene, measured);
  if (o.mean_distance_mm <= kFarMeanDistanceMm && o.mean_angle_deg <= kFarMeanAngleDeg) return std::nullopt;
  std::ostringstream msg;
  msg << "the measured " << scene.moving.name() << " lies on average " << Fixed(o.mean_distance_mm, 1) << " mm and "
      << Fixed(o.mean_angle_deg, 1) << " deg from its scanned pose in " << scene.spec.file.string()
      << " (more than " << kFarMeanDistanceMm << " mm or " << kFarMeanAngleDeg
      << " deg): kinematics of another subject or scan? Pass --allow-far to compare anyway";
  return Error{moving_file.string(), 0, "", msg.str()};
}

FrameErrors PredictionErrors(const FramePrediction& predicted, const PoseVector& measured,
                             const InvivoWorstCase& worst) {
  FrameErrors e;
  if (!predicted.available) {
    e.rotation_deg = worst.rotation_deg;
    e.translation_mm = worst.translation_mm;
    for (int i = 0; i < 6; ++i) e.dof[i] = IsAngular(static_cast<Dof>(i)) ? worst.rotation_deg : worst.translation_mm;
    return e;
  }
  e.available = true;
  const Eigen::Matrix3d R_P = PoseRotation(predicted.pose[3], predicted.pose[4], predicted.pose[5]);
  const Eigen::Matrix3d R_Q = PoseRotation(measured[3], measured[4], measured[5]);
  e.rotation_deg = RotationAngleDeg(R_P, R_Q);
  e.translation_mm = (predicted.pose.head<3>() - measured.head<3>()).norm();
  for (int i = 0; i < 6; ++i) {
    const Dof dof = static_cast<Dof>(i);
    const double diff = DofToFileUnit(dof, predicted.pose[i] - measured[i]);
    e.dof[i] = IsAngular(dof) ? WrapDeg(diff) : diff;
  }
  return e;
}

PredictionSummary Summarise(const std::string& name, const std::vector<InvivoFrame>& frames,
                            FrameErrors InvivoFrame::*which) {
  PredictionSummary s;
  s.name = name;
  s.frames = static_cast<int>(frames.size());
  double rot2 = 0, tr2 = 0;
  std::array<double, 6> dof2{};
  for (const InvivoFrame& frame : frames) {
    const FrameErrors& e = frame.*which;  // a frame without a prediction holds the worst case
    rot2 += e.rotation_deg * e.rotation_deg;
    s.rotation_max_deg = std::max(s.rotation_max_deg, e.rotation_deg);
    if (!e.available) ++s.frames_without_prediction;
    tr2 += e.translation_mm * e.translation_mm;
    for (int i = 0; i < 6; ++i) dof2[i] += e.dof[i] * e.dof[i];
  }
  if (!frames.empty()) {
    s.rotation_rmse_deg = std::sqrt(rot2 / frames.size());
    s.translation_rmse_mm = std::sqrt(tr2 / frames.size());
    for (int i = 0; i < 6; ++i) s.dof_rmse[i] = std::sqrt(dof2[i] / frames.size());
  }
  return s;
}

void ComputeBaselines(const Scene& scene, std::vector<InvivoFrame>& frames, PredictionSummary& no_coupling,
                      PredictionSummary& fixed_axis, Eigen::Vector3d& fixed_axis_W,
                      const InvivoWorstCase& worst) {
  const Dof step = scene.spec.motion.step;
  const int si = static_cast<int>(step);
  fixed_axis_W = ManterAxis_W(scene.spec.anatomy);
  std::string refusal;
  if (!IsAngular(step)) {
    refusal = "the stepped DOF (" + std::string(DofName(step)) +
              ") is a translation; the fixed-axis baseline needs a stepped rotation";
  } else {
    const double alignment = std::abs(fixed_axis_W.dot(DofAxis_W(scene.R_WN, step)));
    if (alignment < kFixedAxisMinAlignment) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "|d . stepped axis| = %.3f is below %.1f: the %s value barely changes with a rotation "
                    "about Manter's axis, so its angle is ill-posed",
                    alignment, kFixedAxisMinAlignment, std::string(DofName(step)).c_str());
      refusal = buf;
    }
  }
  for (InvivoFrame& frame : frames) {
    frame.no_coupling = FramePrediction{true, PoseVector::Zero()};
    frame.no_coupling.pose[si] = frame.step_value;
    frame.no_coupling_error = PredictionErrors(frame.no_coupling, frame.measured, worst);
    frame.fixed_axis = FramePrediction{};
    frame.fixed_axis_theta_rad.reset();
    if (refusal.empty()) {
      frame.fixed_axis_theta_rad =
          FixedAxisAngle(fixed_axis_W, scene.origin_W_mm, scene.R_WN, step, frame.step_value);
      if (frame.fixed_axis_theta_rad) {
        Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
        motion.linear() = Eigen::AngleAxisd(*frame.fixed_axis_theta_rad, fixed_axis_W).toRotationMatrix();
        motion.translation() = scene.origin_W_mm - motion.linear() * scene.origin_W_mm;
        frame.fixed_axis.available = true;
        frame.fixed_axis.pose = WorldMotionToPose(motion, scene.origin_W_mm, scene.R_WN);
      }
    }
    frame.fixed_axis_error = PredictionErrors(frame.fixed_axis, frame.measured, worst);
  }
  no_coupling = Summarise("no_coupling", frames, &InvivoFrame::no_coupling_error);
  fixed_axis = Summarise("fixed_axis", frames, &InvivoFrame::fixed_axis_error);
  if (!refusal.empty()) {
    fixed_axis.available = false;
    fixed_axis.refusal = refusal;
  }
}

PredictionSummary MeasuredFunctionBound(std::vector<InvivoFrame>& frames, Dof step, double by,
                                        const InvivoWorstCase& worst) {
  const int si = static_cast<int>(step);
  const double half = 0.5 * std::abs(by);
  for (InvivoFrame& frame : frames) {
    PoseVector sum = PoseVector::Zero();
    int n = 0;
    for (const InvivoFrame& other : frames)
      if (std::abs(other.step_value - frame.step_value) <= half) {
        sum += other.measured;
        ++n;
      }
    frame.measured_function = FramePrediction{true, sum / n};  // n >= 1: the frame itself
    frame.measured_function.pose[si] = frame.step_value;
    frame.measured_function_error = PredictionErrors(frame.measured_function, frame.measured, worst);
  }
  return Summarise("measured_function", frames, &InvivoFrame::measured_function_error);
}

InvivoVerdict JudgeVerdict(const PredictionSummary& model, const PredictionSummary& no_coupling,
                           const PredictionSummary& fixed_axis) {
  InvivoVerdict v;
  v.margin_no_coupling_deg = std::min(0.5, 0.25 * no_coupling.rotation_rmse_deg);
  v.beats_no_coupling = model.rotation_rmse_deg <= no_coupling.rotation_rmse_deg - v.margin_no_coupling_deg;
  if (fixed_axis.available) {
    v.margin_fixed_axis_deg = std::min(0.5, 0.25 * fixed_axis.rotation_rmse_deg);
    v.beats_fixed_axis = model.rotation_rmse_deg <= fixed_axis.rotation_rmse_deg - v.margin_fixed_axis_deg;
  }
  std::ostringstream t;
  t << "verdict: the model " << (v.beats_both() ? "beats" : "does not beat")
    << " both baselines by the margin (min(0.5 deg, 25%)): model " << Fixed(model.rotation_rmse_deg, 2)
    << " deg RMS against no coupling " << Fixed(no_coupling.rotation_rmse_deg, 2) << " deg (needs <= "
    << Fixed(no_coupling.rotation_rmse_deg - v.margin_no_coupling_deg, 2) << ", "
    << (v.beats_no_coupling ? "beaten" : "not beaten") << ") and fixed axis ";
  if (fixed_axis.available)
    t << Fixed(fixed_axis.rotation_rmse_deg, 2) << " deg (needs <= "
      << Fixed(fixed_axis.rotation_rmse_deg - v.margin_fixed_axis_deg, 2) << ", "
      << (v.beats_fixed_axis ? "beaten" : "not beaten") << ")";
  else
    t << "refused (" << fixed_axis.refusal << ")";
  v.text = t.str();
  return v;
}

FramePrediction PredictFromPath(const std::vector<StepRecord>& steps, Dof step, double s,
                                std::optional<double>* criterion) {
  const int si = static_cast<int>(step);
  FramePrediction p;
  if (criterion) criterion->reset();
  if (steps.empty()) return p;
  size_t k = 0;
  while (k + 1 < steps.size() && steps[k + 1].step_value <= s) ++k;
  const StepRecord& a = steps[k];
  const StepRecord& b = steps[std::min(k + 1, steps.size() - 1)];
  const double span = b.step_value - a.step_value;
  const double t = span > 0 ? std::clamp((s - a.step_value) / span, 0.0, 1.0) : 0.0;
  const bool need_a = t < 1.0, need_b = t > 0.0;
  if ((need_a && !a.measures.feasible) || (need_b && !b.measures.feasible)) return p;
  const PoseMeasures& ma = need_a ? a.measures : b.measures;
  const PoseMeasures& mb = need_b ? b.measures : a.measures;
  p.available = true;
  p.pose = (1.0 - t) * ma.pose + t * mb.pose;
  p.pose[si] = s;
  if (criterion) *criterion = (1.0 - t) * ReportedCriterion(ma) + t * ReportedCriterion(mb);
  return p;
}

namespace {

// The largest difference of a rotational DOF between two predictions of the same frames (deg); a frame
// only one of them predicts counts kUnpredictedBandDeg, a frame neither predicts nothing.
double PredictionBand_deg(const std::vector<InvivoFrame>& frames, const std::vector<FramePrediction>& other) {
  double band = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const FramePrediction& a = frames[k].model;
    const FramePrediction& b = other[k];
    if (a.available != b.available) band = std::max(band, kUnpredictedBandDeg);
    if (!a.available || !b.available) continue;
    for (int d = 3; d < kNumDofs; ++d) band = std::max(band, std::abs(WrapDeg((b.pose[d] - a.pose[d]) / kDeg)));
  }
  return band;
}

Expected<InvivoStability> RunInvivoStability(const Scene& scene, InvivoResult& result, const InvivoOptions& options) {
  StabilityOptions stability;
  stability.search.threads = options.threads;
  stability.search.evaluator = options.evaluator;
  stability.on_variant = options.on_variant;
  stability.search.stop_requested = options.stop_requested;
  Expected<StabilityResult> paths = RunStability(scene, result.steps, stability);
  if (!paths.ok()) return paths.error();
  if (paths->stopped) result.stopped = true;
  InvivoStability out;
  for (StabilityVariantResult& path : paths->variants) {
    InvivoStabilityVariant v;
    v.name = path.name;
    v.steps = std::move(path.steps);
    std::vector<InvivoFrame> scored = result.frames;  // the measured poses, with this variant's model
    for (InvivoFrame& frame : scored) {
      frame.model = PredictFromPath(v.steps, scene.spec.motion.step, frame.step_value);
      frame.model_error = PredictionErrors(frame.model, frame.measured, result.worst);
      v.predictions.push_back(frame.model);
    }
    v.summary = Summarise(v.name, scored, &InvivoFrame::model_error);
    v.band_deg = PredictionBand_deg(result.frames, v.predictions);
    out.band_deg = std::max(out.band_deg, v.band_deg);
    out.variants.push_back(std::move(v));
  }
  return out;
}

}  // namespace

Expected<InvivoResult> RunInvivo(Scene& scene, const std::vector<MeasuredFrame>& measured, const InvivoOptions& options) {
  JOINTSYNTH_DEMAND(!measured.empty());
  InvivoResult result;
  const Dof step = scene.spec.motion.step;
  const int si = static_cast<int>(step);
  result.frames.resize(measured.size());
  std::vector<double> stepped;
  for (size_t k = 0; k < measured.size(); ++k) {
    InvivoFrame& frame = result.frames[k];
    frame.label = measured[k].label;
    frame.measured = measured[k].pose;
    frame.step_value = measured[k].pose[si];
    stepped.push_back(frame.step_value);
  }
  result.measured_lo = *std::min_element(stepped.begin(), stepped.end());
  result.measured_hi = *std::max_element(stepped.begin(), stepped.end());
  result.path_motion = InvivoPathMotion(scene.spec.motion, stepped);
  result.worst = WorstCaseFor(scene);
  result.offset = MeanOffsetFromScan(scene, measured);
  scene.spec.motion = result.path_motion;

  const ContactModel model(scene, options.threads);
  PathSearchOptions search;
  search.threads = options.threads;
  search.evaluator = options.evaluator;
  search.on_step = options.on_step;
  search.on_sweep_step = options.on_sweep_step;
  search.stop_requested = options.stop_requested;
  result.steps = RunPathSearch(model, search);
  if (options.stop_requested && (result.steps.size() < StepValues(result.path_motion).size() ||
                                 options.stop_requested())) {
    result.stopped = true;
    return result;
  }

  // The model: interpolation between the bracketing steps (ascending stepped values).
  for (InvivoFrame& frame : result.frames) {
    frame.model = PredictFromPath(result.steps, step, frame.step_value, &frame.synthesised_f);
    frame.model_error = PredictionErrors(frame.model, frame.measured, result.worst);
  }
  result.model = Summarise("model", result.frames, &InvivoFrame::model_error);
  ComputeBaselines(scene, result.frames, result.no_coupling, result.fixed_axis, result.fixed_axis_W, result.worst);
  result.verdict = JudgeVerdict(result.model, result.no_coupling, result.fixed_axis);
  result.measured_function = MeasuredFunctionBound(result.frames, scene.spec.motion.step, result.path_motion.by,
                                                   result.worst);
  if (result.measured_function.rotation_rmse_deg >
      result.no_coupling.rotation_rmse_deg - result.verdict.margin_no_coupling_deg)
    result.verdict.text += "; the no-coupling target lies below the measured-function bound (" +
                           Fixed(result.measured_function.rotation_rmse_deg, 2) +
                           " deg): no prediction that is a function of the stepped value can reach it";

  // The criterion at every measured pose (y solved for V0 or the load).
  EvaluatorPool pool(model, options.threads, options.evaluator);
  std::vector<PoseVector> poses;
  for (const InvivoFrame& frame : result.frames) poses.push_back(frame.measured);
  const std::vector<PoseMeasures> at_measured = pool.Evaluate(poses);
  for (size_t k = 0; k < result.frames.size(); ++k) {
    if (!at_measured[k].feasible) continue;
    result.frames[k].measured_f = ReportedCriterion(at_measured[k]);
    result.frames[k].measured_y_v0_mm = at_measured[k].pose[1];
  }

  if (options.stability) {
    Expected<InvivoStability> stability = RunInvivoStability(scene, result, options);
    if (!stability.ok()) return stability.error();
    if (result.stopped) return result;  // stop_requested during the variants: nothing to score or write
    result.stability = std::move(stability).value();
    char band[64];
    std::snprintf(band, sizeof band, "%.2f", result.stability->band_deg);
    result.verdict.text += result.stability->band_deg > kStableBandDeg
                               ? std::string("; UNSTABLE: the stability band is ") + band + " deg (above " +
                                     Fixed(kStableBandDeg, 0) + " deg): the prediction moves with the model's inputs (" +
                                     UnstableVariantsText(result.stability->variants) + ")"
                               : std::string("; stable: the stability band is ") + band + " deg";
  }
  return result;
}

// ------------------------------------------------------------------------------------------------
// Output files.

namespace {

nlohmann::ordered_json SummaryJson(const PredictionSummary& s) {
  nlohmann::ordered_json j;
  j["available"] = s.available;
  if (!s.available) {
    j["refusal"] = s.refusal;
    j["rotation_rmse_deg"] = nullptr;
    j["rotation_max_deg"] = nullptr;
    j["translation_rmse_mm"] = nullptr;
    return j;
  }
  j["rotation_rmse_deg"] = s.rotation_rmse_deg;
  j["rotation_max_deg"] = s.rotation_max_deg;
  j["translation_rmse_mm"] = s.translation_rmse_mm;
  j["frames"] = s.frames;
  j["frames_without_prediction"] = s.frames_without_prediction;
  nlohmann::ordered_json dof;
  for (int i = 0; i < 6; ++i) dof[kDofColumn[i]] = s.dof_rmse[i];
  j["dof_rmse"] = dof;
  return j;
}

std::string CsvNumber(double v) { return FormatDouble(v); }
std::string CsvOptional(const std::optional<double>& v) { return v ? FormatDouble(*v) : ""; }

void AppendPose(std::string& row, const PoseVector& pose, bool available) {
  for (int i = 0; i < 6; ++i) {
    row += ',';
    if (available) row += CsvNumber(DofToFileUnit(static_cast<Dof>(i), pose[i]));
  }
}

void AppendErrors(std::string& row, const FrameErrors& e) {
  row += ',' + CsvNumber(e.rotation_deg);
  row += ',';
  if (e.available) row += CsvNumber(e.translation_mm);
}

}  // namespace

std::string InvivoJson(const Scene& scene, const InvivoResult& result, const InvivoRunInfo& info) {
  const Dof step = scene.spec.motion.step;
  nlohmann::ordered_json j;
  j["command"] = "invivo";
  j["version"] = info.version;
  j["scene_file"] = info.scene_file;
  j["fixed_kinematics"] = info.fixed_kinematics;
  j["moving_kinematics"] = info.moving_kinematics;
  j["method"] = scene.spec.method == Method::kThesis ? "thesis" : "robust";
  j["threads"] = info.threads;
  j["frames"] = result.frames.size();
  j["stepped_dof"] = std::string(DofName(step));
  j["unit"] = std::string(DofUnit(step));
  j["measured_range"] = {DofToFileUnit(step, result.measured_lo), DofToFileUnit(step, result.measured_hi)};
  j["worst_case"] = {{"rule", "a frame without a prediction scores this in every figure"},
                     {"rotation_deg", result.worst.rotation_deg},
                     {"translation_mm", result.worst.translation_mm}};
  j["offset_from_scan"] = {{"mean_distance_mm", result.offset.mean_distance_mm},
                           {"mean_angle_deg", result.offset.mean_angle_deg},
                           {"limit_mm", kFarMeanDistanceMm},
                           {"limit_deg", kFarMeanAngleDeg}};
  int feasible = 0, evaluations = 0;
  for (const StepRecord& s : result.steps) {
    feasible += s.measures.feasible;
    evaluations += s.evaluations;
  }
  j["path"] = {{"from", DofToFileUnit(step, result.path_motion.from)},
               {"to", DofToFileUnit(step, result.path_motion.to)},
               {"by", DofToFileUnit(step, result.path_motion.by)},
               {"steps", result.steps.size()},
               {"feasible_steps", feasible},
               {"evaluations", evaluations},
               {"run_folder", "run"}};
  j["model"] = SummaryJson(result.model);
  j["no_coupling"] = SummaryJson(result.no_coupling);
  j["fixed_axis"] = SummaryJson(result.fixed_axis);
  // Each prediction's error in the joint coordinates (sim/scene/joint_coordinates.h), RMSE per coordinate.
  for (const auto& [key, which] : {std::pair{"model", &InvivoFrame::model}, std::pair{"no_coupling", &InvivoFrame::no_coupling},
                                   std::pair{"fixed_axis", &InvivoFrame::fixed_axis}}) {
    if (!j[key]["available"].get<bool>()) continue;
    const std::array<double, 6> rmse = JointCoordinateRmse(scene, result.frames, which);
    nlohmann::ordered_json joint;
    for (int k = 0; k < kNumJointCoordinates; ++k)
      joint[kJointCoordinateColumns[k]] = std::isfinite(rmse[k]) ? nlohmann::ordered_json(rmse[k]) : nullptr;
    j[key]["joint_rmse"] = joint;
  }
  j["fixed_axis"]["axis_W"] = {result.fixed_axis_W.x(), result.fixed_axis_W.y(), result.fixed_axis_W.z()};
  j["fixed_axis"]["inclination_deg"] = kManterInclinationDeg;
  j["fixed_axis"]["deviation_deg"] = kManterDeviationDeg;
  j["measured_function_bound"] = SummaryJson(result.measured_function);
  nlohmann::ordered_json verdict;
  verdict["beats_no_coupling"] = result.verdict.beats_no_coupling;
  verdict["beats_fixed_axis"] = result.verdict.beats_fixed_axis;
  verdict["beats_both"] = result.verdict.beats_both();
  verdict["margin_no_coupling_deg"] = result.verdict.margin_no_coupling_deg;
  verdict["margin_fixed_axis_deg"] =
      result.fixed_axis.available ? nlohmann::ordered_json(result.verdict.margin_fixed_axis_deg) : nullptr;
  verdict["text"] = result.verdict.text;
  j["verdict"] = verdict;
  // f at the measured poses against the synthesised f at the same stepped value.
  double sum_synth = 0, sum_meas = 0;
  int both = 0, below = 0, measured_infeasible = 0;
  for (const InvivoFrame& f : result.frames) {
    if (!f.measured_f) ++measured_infeasible;
    if (!f.measured_f || !f.synthesised_f) continue;
    ++both;
    sum_synth += *f.synthesised_f;
    sum_meas += *f.measured_f;
    below += *f.measured_f < *f.synthesised_f;
  }
  // "f" keeps its name for every criterion: the congruence criterion's values are its energy U (mm⁴).
  const bool congruence = scene.spec.motion.criterion == Criterion::kCongruence;
  j["f"] = {{"criterion", congruence ? "U (congruence energy, mm^4, lower is better)" : "f (higher is better)"},
            {"frames_compared", both},
            {"synthesised_mean", both ? nlohmann::ordered_json(sum_synth / both) : nullptr},
            {"measured_mean", both ? nlohmann::ordered_json(sum_meas / both) : nullptr},
            {"frames_measured_below_synthesised", below},
            {"measured_infeasible_frames", measured_infeasible}};
  if (result.stability) {
    nlohmann::ordered_json st;
    st["band_deg"] = result.stability->band_deg;
    st["stable"] = result.stability->band_deg <= kStableBandDeg;
    st["threshold_deg"] = kStableBandDeg;
    st["rule"] = "each variant reruns the path; band = max |delta| of roll, pitch, yaw of its prediction from the "
                 "model's over the frames (a frame predicted by one only: 180)";
    nlohmann::ordered_json variants = nlohmann::ordered_json::array();
    for (const InvivoStabilityVariant& v : result.stability->variants) {
      nlohmann::ordered_json e = SummaryJson(v.summary);
      e["name"] = v.name;
      e["band_deg"] = v.band_deg;
      variants.push_back(std::move(e));
    }
    st["variants"] = std::move(variants);
    j["stability"] = std::move(st);
  }
  j["total_seconds"] = info.total_seconds;
  return j.dump(2) + "\n";
}

std::string InvivoCsv(const Scene& scene, const InvivoResult& result) {
  const Dof step = scene.spec.motion.step;
  std::string out = "frame,step";
  for (const char* prefix : {"measured_", "model_"})
    for (const char* c : kDofColumn) out += std::string(",") + prefix + c;
  out += ",model_rotation_deg,model_translation_mm,no_coupling_rotation_deg,no_coupling_translation_mm,"
         "fixed_axis_theta_deg,fixed_axis_rotation_deg,fixed_axis_translation_mm,synthesised_f,measured_f,"
         "measured_y_v0_mm";
  // The joint coordinates (sim/scene/joint_coordinates.h) of the measured and the model's pose, appended.
  for (const char* prefix : {"measured_", "model_"})
    for (const char* c : kJointCoordinateColumns) out += std::string(",") + prefix + c;
  out += "\n";
  const JointFrame joint = JointFrameOf(scene);
  for (const InvivoFrame& f : result.frames) {
    std::string row = f.label + "," + CsvNumber(DofToFileUnit(step, f.step_value));
    AppendPose(row, f.measured, true);
    AppendPose(row, f.model.pose, f.model.available);
    AppendErrors(row, f.model_error);
    AppendErrors(row, f.no_coupling_error);
    row += ',';
    if (f.fixed_axis_theta_rad) row += CsvNumber(*f.fixed_axis_theta_rad / kDeg);
    if (result.fixed_axis.available) {
      AppendErrors(row, f.fixed_axis_error);
    } else {
      row += ",,";
    }
    row += ',' + CsvOptional(f.synthesised_f) + ',' + CsvOptional(f.measured_f) + ',' +
           CsvOptional(f.measured_y_v0_mm);
    row += JointCoordinateFields(joint, f.measured);
    row += f.model.available ? JointCoordinateFields(joint, f.model.pose) : std::string(",,,,,,");
    out += row + "\n";
  }
  return out;
}

std::string InvivoMarkdown(const Scene& scene, const InvivoResult& result, const InvivoRunInfo& info) {
  const Dof step = scene.spec.motion.step;
  const std::string unit(DofUnit(step));
  std::ostringstream md;
  md << "# In-vivo validation\n\n";
  md << "Scene `" << info.scene_file << "`, kinematics `" << info.fixed_kinematics << "` (fixed) and `"
     << info.moving_kinematics << "` (moving): " << result.frames.size() << " frames, "
     << DofName(step) << " measured " << Fixed(DofToFileUnit(step, result.measured_lo), 2) << " … "
     << Fixed(DofToFileUnit(step, result.measured_hi), 2) << " " << unit << "; path "
     << FormatDouble(result.path_motion.StepValueInFileUnit(result.path_motion.from)) << " … "
     << FormatDouble(result.path_motion.StepValueInFileUnit(result.path_motion.to)) << " by "
     << FormatDouble(result.path_motion.StepValueInFileUnit(result.path_motion.by)) << " " << unit << " ("
     << (scene.spec.method == Method::kThesis ? "thesis" : "robust") << " method).\n\n";
  // The per-coordinate errors in the joint coordinates (docs/coordinates.md), as every output names them.
  md << "| prediction | rotation RMSE (deg) | rotation max (deg) | translation RMSE (mm) | frames without "
        "prediction | DF | INV | IR (deg RMSE) | MED | ANT | SUP (mm RMSE) |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [s, which] : {std::pair{&result.model, &InvivoFrame::model},
                                 std::pair{&result.no_coupling, &InvivoFrame::no_coupling},
                                 std::pair{&result.fixed_axis, &InvivoFrame::fixed_axis}}) {
    md << "| " << s->name << " | ";
    if (!s->available) {
      md << "refused: " << s->refusal << " | | | | | | | | | |\n";
      continue;
    }
    md << Fixed(s->rotation_rmse_deg, 2) << " | " << Fixed(s->rotation_max_deg, 2) << " | "
       << Fixed(s->translation_rmse_mm, 2) << " | " << s->frames_without_prediction << " / " << s->frames;
    for (double v : JointCoordinateRmse(scene, result.frames, which)) md << " | " << (std::isfinite(v) ? Fixed(v, 2) : "");
    md << " |\n";
  }
  md << "\nA frame without a prediction scores the worst case in every column: "
     << Fixed(result.worst.rotation_deg, 0) << " deg, and " << Fixed(result.worst.translation_mm, 1)
     << " mm (the moving body's extent) per translation.\n";
  md << "\nThe measured-function bound (the binned mean of the measured poses themselves, ±by/2 of each "
        "frame's stepped value: a floor for any prediction that is a function of the stepped value): rotation "
        "RMSE "
     << Fixed(result.measured_function.rotation_rmse_deg, 2) << " deg, translation RMSE "
     << Fixed(result.measured_function.translation_rmse_mm, 2) << " mm.\n";
  if (result.stability) {
    md << "\nStability: each variant reruns the path with one input changed; its band is the largest "
          "difference of roll, pitch or yaw of its prediction from the model's over the frames. Band "
       << Fixed(result.stability->band_deg, 2) << " deg ("
       << (result.stability->band_deg <= kStableBandDeg ? "stable" : "UNSTABLE") << ", threshold "
       << Fixed(kStableBandDeg, 0) << " deg).\n\n";
    md << "| variant | band (deg) | rotation RMSE (deg) | translation RMSE (mm) | frames without prediction |\n";
    md << "|---|---|---|---|---|\n";
    for (const InvivoStabilityVariant& v : result.stability->variants)
      md << "| " << v.name << " | " << Fixed(v.band_deg, 2) << " | " << Fixed(v.summary.rotation_rmse_deg, 2) << " | "
         << Fixed(v.summary.translation_rmse_mm, 2) << " | " << v.summary.frames_without_prediction << " / "
         << v.summary.frames << " |\n";
  }
  md << "\n" << result.verdict.text << "\n";
  return md.str();
}

OutputFolderRules InvivoFolderRules() {
  return OutputFolderRules{"invivo.json", "result", false,
                           {"invivo.json", "invivo.csv", "invivo.md", "index.html", "dofs.svg", "dofs.png", "f.svg",
                            "f.png", "run"}};
}

Expected<std::vector<std::filesystem::path>> WriteInvivoFolder(const std::filesystem::path& dir, const Scene& scene,
                                                               const InvivoResult& result,
                                                               const InvivoRunInfo& info) {
  if (Expected<bool> made = MakeOutputFolder(dir); !made.ok()) return made.error();
  std::vector<std::filesystem::path> written;
  // invivo.json, the folder's marker (InvivoFolderRules), is written last: a folder that has it holds
  // a whole result, whatever stopped a write before it.
  const std::pair<const char*, std::string> texts[] = {
      {"invivo.csv", InvivoCsv(scene, result)},
      {"invivo.md", InvivoMarkdown(scene, result, info)},
  };
  for (const auto& [name, text] : texts) {
    Expected<bool> ok = WriteFileAtomic(dir / name, text);
    if (!ok.ok()) return ok.error();
    written.push_back(dir / name);
  }

  // The run folder of the synthesised path.
  RunInfo run_info;
  run_info.command = "invivo";
  run_info.version = info.version;
  run_info.threads = info.threads;
  run_info.complete = true;
  for (const StepRecord& s : result.steps) run_info.total_seconds += s.seconds;
  if (Expected<bool> ok = WriteRunFolder(dir / "run", scene, result.steps, run_info); !ok.ok()) return ok.error();
  written.push_back(dir / "run");

  // The plots and the page (sim/invivo/invivo_report.h), the page last: it links what was written.
  Expected<std::vector<std::filesystem::path>> plots = WriteInvivoPlots(dir, scene, result);
  if (!plots.ok()) return plots.error();
  written.insert(written.end(), plots->begin(), plots->end());
  const auto present = [&](const std::string& rel) {
    return rel == "invivo.json" || std::find(written.begin(), written.end(), dir / rel) != written.end() ||
           std::filesystem::is_regular_file(dir / rel);
  };
  if (Expected<bool> ok = WriteFileAtomic(dir / "index.html", InvivoIndexHtml(scene, result, info, present)); !ok.ok())
    return ok.error();
  written.push_back(dir / "index.html");
  if (Expected<bool> ok = WriteFileAtomic(dir / "invivo.json", InvivoJson(scene, result, info)); !ok.ok())
    return ok.error();
  written.push_back(dir / "invivo.json");
  return written;
}

}  // namespace jointsynth
