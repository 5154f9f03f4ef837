#pragma once
// In-vivo validation: a synthesised path scored frame by frame against measured
// motion (sim/invivo/kinematics.h), beside two baselines.
//
// The path. The scene's stepped DOF is stepped over the measured range of that DOF, rounded outwards
// to multiples of |by| anchored at 0 (by from the scene's [motion]), upwards from the lower end, with
// the scene's method; the tracker starts from the scanned pose (motion.initial) as `simulate` does
// (sim/search/path_search.h: the lead-in walks from the initial value to the first step).
//
// Three predictions per measured frame, each at the frame's measured stepped value s:
//  - model: linear interpolation of the pose (all six parameters) between the two path steps that
//    bracket s (s on a step: that step). If either bracketing step is infeasible the frame has no
//    prediction: it is counted, reported and scored as the worst case (below), never dropped.
//  - no_coupling (baseline a): the stepped DOF at s, every other DOF (y included) at its scanned value 0.
//  - fixed_axis (baseline b): Manter's average subtalar axis (docs/method.md#axis-of-rotation),
//        d = sin 42°·S + cos 42°·(cos 16°·A + sin 16°·M),
//    S, A, M the scene's [anatomy] superior, anterior, medial (as written, each normalised; M is
//    superior × anterior for a right foot, anterior × superior for a left one, which mirrors d with
//    the foot). The motion is a rotation by θ about d (right-hand rule, world frame) about the moving
//    body's origin c, with no translation (so its translation error equals no_coupling's), where
//    θ ∈ (−90°, 90°) is the root nearest 0 of: stepped value of the pose of R_d(θ) = s (found by a
//    0.25° scan outwards from 0 and bisection to round-off; no root: scored like an infeasible frame).
//    Refused (fixed_axis.refusal says why, no numbers) when the stepped DOF is a translation, or when
//    |d · stepped axis| < 0.2 (the stepped rotation's axis in world; θ ill-posed).
//
// The errors of a prediction P against the measured pose Q (both in the scene's pose parameters):
//  - rotation: the angle of R_Pᵀ·R_Q (deg);
//  - translation: |t_P − t_Q|, the distance between the predicted and measured positions of the
//    moving body's origin (mm);
//  - per DOF: P − Q in mm or degrees (angles wrapped to (−180°, 180°]).
// A frame without a prediction is scored as the worst case in every figure (InvivoWorstCase): 180°
// of rotation (the largest angle between two rotations), the moving body's extent of translation (the
// diagonal of its voxel grid: farther than any part of it can be from itself), and 180° or that
// extent per DOF. So no prediction never scores better than a poor one.
// Summaries: rotation RMSE and maximum, translation RMSE and per-DOF RMSE, each over all frames.
//
// Subject mismatch (CheckSubjectMatch): kinematics of another subject (or another scan) put the
// measured moving body far from its scanned pose in every frame. When the measured motions move the
// moving body's origin by more than kFarMeanDistanceMm on average, or rotate it by more than
// kFarMeanAngleDeg on average, the comparison is refused unless allowed (`invivo --allow-far`).
//
// f: at every measured pose the V0-solved measures (y solved from the measured y, docs/method.md#volume-constraint) give
// measured_f, beside the synthesised f interpolated like the model's pose.
//
// The verdict: the model beats a baseline when its rotation RMSE is below
// the baseline's by at least min(0.5°, 25% of the baseline's). A refused fixed axis is not beaten.
//
// Deterministic regardless of the thread count (sim/search/path_search.h).

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/invivo/kinematics.h"
#include "sim/run/output_folder.h"
#include "sim/search/path_search.h"
#include "voxel/base/error.h"

namespace jointsynth {

/// Manter (1941): 42° inclination from the horizontal plane, 16° medial deviation (docs/method.md#axis-of-rotation).
inline constexpr double kManterInclinationDeg = 42.0;
inline constexpr double kManterDeviationDeg = 16.0;
/// |d · stepped axis| below which baseline (b) is refused.
inline constexpr double kFixedAxisMinAlignment = 0.2;
/// The rotation error charged to a frame without a prediction: the worst case.
inline constexpr double kNoPredictionRotationDeg = 180.0;
/// The subject-mismatch thresholds (header): the mean distance of the measured moving body's origin
/// from its scanned position, and the mean angle of the measured motions.
inline constexpr double kFarMeanDistanceMm = 20.0;
inline constexpr double kFarMeanAngleDeg = 30.0;

/// The worst case charged to a frame without a prediction (header).
struct InvivoWorstCase {
  double rotation_deg = kNoPredictionRotationDeg;
  double translation_mm = 0;  // the moving body's extent
};
/// The worst case for a scene: translation_mm is the diagonal of the moving body's voxel grid.
InvivoWorstCase WorstCaseFor(const Scene& scene);

/// How far the measured frames are from the scanned pose, on average.
struct MeasuredOffset {
  double mean_distance_mm = 0;  // of the moving body's origin from its scanned position
  double mean_angle_deg = 0;    // of the measured motions' rotations
};
MeasuredOffset MeanOffsetFromScan(const Scene& scene, const std::vector<MeasuredFrame>& measured);
/// nullopt when the offset is within the thresholds (header); else the refusal, naming `moving_file`
/// and saying how to go on (--allow-far).
std::optional<Error> CheckSubjectMatch(const Scene& scene, const std::vector<MeasuredFrame>& measured,
                                       const std::filesystem::path& moving_file);

/// d (unit, world) from the scene's anatomy (header).
Eigen::Vector3d ManterAxis_W(const AnatomicalFrame& anatomy);

/// The path's stepped range for measured stepped values (internal units): [floor(lo/b)·b, ceil(hi/b)·b]
/// by b = |motion.by| (to within 1e-9 of a multiple). Every other field of `motion` is kept.
/// Pre: values non-empty.
MotionSpec InvivoPathMotion(const MotionSpec& motion, const std::vector<double>& stepped_values);

/// One prediction of one frame.
struct FramePrediction {
  bool available = false;             // false: no prediction (scored 90° of rotation)
  PoseVector pose = PoseVector::Zero();
};

struct FrameErrors {
  bool available = false;
  double rotation_deg = kNoPredictionRotationDeg;
  double translation_mm = 0;          // the worst case's when not available
  std::array<double, 6> dof{};        // predicted − measured, file units (mm, deg)
};

struct InvivoFrame {
  std::string label;
  PoseVector measured = PoseVector::Zero();
  double step_value = 0;                // measured[step], internal units
  FramePrediction model, no_coupling, fixed_axis;
  FrameErrors model_error, no_coupling_error, fixed_axis_error;
  /// The measured-function bound (MeasuredFunctionBound): not a prediction, a floor for any.
  FramePrediction measured_function;
  FrameErrors measured_function_error;
  std::optional<double> fixed_axis_theta_rad;  // baseline (b)'s θ (nullopt: refused or no root)
  // The criterion (ReportedCriterion: f, or the congruence energy U) of the path, interpolated like the
  // model's pose (nullopt: no prediction), and at the measured pose with y solved (V0 or the load).
  std::optional<double> synthesised_f;
  std::optional<double> measured_f;            // nullopt: infeasible at the measured pose
  std::optional<double> measured_y_v0_mm;      // the solved y at the measured pose
};

struct PredictionSummary {
  std::string name;               // model | no_coupling | fixed_axis
  bool available = true;          // false: refused (fixed_axis only)
  std::string refusal;            // why, when refused
  int frames = 0;
  int frames_without_prediction = 0;
  double rotation_rmse_deg = 0, rotation_max_deg = 0, translation_rmse_mm = 0;
  std::array<double, 6> dof_rmse{};  // file units
};

struct InvivoVerdict {
  bool beats_no_coupling = false, beats_fixed_axis = false;
  bool beats_both() const { return beats_no_coupling && beats_fixed_axis; }
  double margin_no_coupling_deg = 0, margin_fixed_axis_deg = 0;  // min(0.5°, 25%) of each baseline
  std::string text;               // one line, printed by the command
};

/// One stability variant's prediction (sim/run/stability.h): its path, and its model prediction of
/// every frame with the band against the base model's.
struct InvivoStabilityVariant {
  std::string name;
  std::vector<StepRecord> steps;
  std::vector<FramePrediction> predictions;  // per frame, like InvivoFrame::model
  PredictionSummary summary;                 // its rotation RMSE etc. against the measured frames
  double band_deg = 0;                       // max |Δ rotational DOF| from the base model over the frames
};
struct InvivoStability {
  std::vector<InvivoStabilityVariant> variants;
  double band_deg = 0;  // the largest variant band
};

struct InvivoResult {
  MotionSpec path_motion;               // the stepped range actually run
  InvivoWorstCase worst;                // charged to frames without a prediction
  MeasuredOffset offset;                // of the measured frames from the scanned pose
  std::vector<StepRecord> steps;        // the synthesised path (sim/search/path_search.h)
  std::vector<InvivoFrame> frames;
  Eigen::Vector3d fixed_axis_W = Eigen::Vector3d::Zero();
  PredictionSummary model, no_coupling, fixed_axis;
  PredictionSummary measured_function;  // the bound (MeasuredFunctionBound)
  InvivoVerdict verdict;
  double measured_lo = 0, measured_hi = 0;  // the measured stepped range, internal units
  std::optional<InvivoStability> stability;  // with InvivoOptions::stability
  bool stopped = false;  // InvivoOptions::stop_requested stopped it: the result is incomplete
};

struct InvivoOptions {
  int threads = 1;
  EvaluatorOptions evaluator;
  /// After each path step (for the progress bar).
  std::function<void(const std::vector<StepRecord>& done, size_t total)> on_step;
  /// Within a congruence path's first sweep, before its steps reach on_step
  /// (PathSearchOptions::on_sweep_step).
  std::function<void(const std::vector<StepRecord>& sweep, size_t total)> on_sweep_step;
  /// Also run the stability variants (sim/run/stability.h) and report each one's band: the largest
  /// difference of a rotational DOF of its prediction from the base model's over the frames (a frame
  /// that only one of them predicts: kUnpredictedBandDeg). A band above kStableBandDeg is said in the
  /// verdict.
  bool stability = false;
  /// After each stability variant (index, count, name).
  std::function<void(size_t done, size_t total, const std::string& name)> on_variant;
  /// Asked before each path step, before the evaluations at the measured poses, and before each
  /// stability variant and its steps: true stops the comparison (InvivoResult::stopped; nothing in it
  /// is to be written or scored). Empty: never stop.
  std::function<bool()> stop_requested;
};

/// The model's prediction at stepped value s (internal units) from a path with ascending stepped
/// values: the pose interpolated linearly between the two bracketing steps (s on a step: that step),
/// unavailable when a bracketing step that it needs is infeasible. *criterion (when given) gets the
/// interpolated ReportedCriterion.
FramePrediction PredictFromPath(const std::vector<StepRecord>& steps, Dof step, double s,
                                std::optional<double>* criterion = nullptr);

/// Baseline (b)'s θ for stepped value s (header): nullopt when no root lies in (−90°, 90°).
std::optional<double> FixedAxisAngle(const Eigen::Vector3d& d_W, const Eigen::Vector3d& origin_W_mm,
                                     const Eigen::Matrix3d& R_WN, Dof step, double s);

/// The errors of `predicted` against `measured` (header). `available` false: `worst` in every figure.
FrameErrors PredictionErrors(const FramePrediction& predicted, const PoseVector& measured,
                             const InvivoWorstCase& worst);

/// The baselines of every frame (no path needed): fills no_coupling, fixed_axis, their errors and θ,
/// and the two summaries. `scene` gives the origin, motion frame, anatomy and stepped DOF.
void ComputeBaselines(const Scene& scene, std::vector<InvivoFrame>& frames, PredictionSummary& no_coupling,
                      PredictionSummary& fixed_axis, Eigen::Vector3d& fixed_axis_W,
                      const InvivoWorstCase& worst);

/// Summary of one prediction over the frames (`which` selects its errors).
PredictionSummary Summarise(const std::string& name, const std::vector<InvivoFrame>& frames,
                            FrameErrors InvivoFrame::*which);

/// The measured-function bound: how well ANY prediction that is a single-valued function of the
/// stepped value could do at the path's resolution. Each frame is "predicted" by the mean measured
/// pose of the frames whose stepped value lies within ±|by|/2 of its own (itself included), stepped
/// DOF at its own value; the RMSE of that is a floor for a model (fluoroscopy noise, and motion that
/// differs between gait phases at the same stepped value, are not functions of the stepped value).
/// When the verdict's target lies below it, no model of this kind can reach the target.
/// Fills frames[i].measured_function(_error); returns the summary "measured_function".
PredictionSummary MeasuredFunctionBound(std::vector<InvivoFrame>& frames, Dof step, double by,
                                        const InvivoWorstCase& worst);

/// The verdict for three summaries (header).
InvivoVerdict JudgeVerdict(const PredictionSummary& model, const PredictionSummary& no_coupling,
                           const PredictionSummary& fixed_axis);

/// The whole comparison: sets scene.spec.motion to InvivoPathMotion, runs the path, predicts and scores
/// every frame, evaluates the criterion at the measured poses, and with options.stability runs the
/// variants. Pre: `measured` non-empty, from MeasuredMotions on this scene. An Error only when a
/// stability variant's scene cannot be built.
Expected<InvivoResult> RunInvivo(Scene& scene, const std::vector<MeasuredFrame>& measured, const InvivoOptions& options);

/// What the output files record besides the result.
struct InvivoRunInfo {
  std::string scene_file, fixed_kinematics, moving_kinematics, version;
  int threads = 1;
  double total_seconds = 0;
};

/// The file texts (header of WriteInvivoFolder).
std::string InvivoJson(const Scene& scene, const InvivoResult& result, const InvivoRunInfo& info);
std::string InvivoCsv(const Scene& scene, const InvivoResult& result);
std::string InvivoMarkdown(const Scene& scene, const InvivoResult& result, const InvivoRunInfo& info);

/// The lifecycle rules of an invivo folder (sim/run/output_folder.h): marker invivo.json, not
/// resumable; --force removes the whole earlier result (every file WriteInvivoFolder writes). The
/// command opens the folder with these rules only once the new result is ready to be written, so an
/// interrupted or failed rerun leaves the earlier result as it was.
OutputFolderRules InvivoFolderRules();

/// Writes into `dir` (created if needed), each file atomically, invivo.json (the marker) last:
/// invivo.json ("model", "no_coupling",
/// "fixed_axis" objects with rotation_rmse_deg, rotation_max_deg, translation_rmse_mm, ...),
/// invivo.csv (one row per frame), invivo.md (the table and the verdict), dofs.svg (every DOF,
/// measured against predicted, against the stepped value), f.svg (synthesised against measured f),
/// and the run folder of the synthesised path in dir/run (sim/run/run_files.h). Returns the files.
Expected<std::vector<std::filesystem::path>> WriteInvivoFolder(const std::filesystem::path& dir, const Scene& scene,
                                                               const InvivoResult& result,
                                                               const InvivoRunInfo& info);

}  // namespace jointsynth
