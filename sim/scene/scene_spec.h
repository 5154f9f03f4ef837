#pragma once
// SceneSpec: the contents of a scene file (docs/scenes.md), fully resolved. Every key's default lives
// here and nowhere else; sim/scene/scene_file.h reads and prints it. Lengths are mm, angles radians (the
// parser converts from the file's degrees once), `_vox` means voxel units.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "sim/scene/pose.h"
#include "voxel/base/anatomical_frame.h"
#include "voxel/geometry/shapes.h"

namespace jointsynth {

/// `labels = { file = "...", label = 3 }` or `label = [3, 4]` (merged).
struct LabelsSource {
  std::filesystem::path file;  // resolved against the scene file's folder
  std::vector<int> labels;
};

/// `mesh = { file = "...", transform = { ... } }`. The transform maps file coordinates to world mm:
/// p_W = translate + R(rotate_deg)·(scale·p_file), R = R_z·R_y·R_x of rotate_deg (x first), or
/// `matrix` (4×4 rows, rigid or similarity) instead.
struct MeshSource {
  std::filesystem::path file;
  Eigen::Matrix4d file_to_world = Eigen::Matrix4d::Identity();
};

/// `shape = { box = [...] }` etc. plus `center_mm` and the optional `lattice`.
struct ShapeSource {
  ShapeSpec shape;
  Eigen::Vector3d center_mm = Eigen::Vector3d::Zero();
};

struct BodySpec {
  std::string name;                                            // required, unique
  bool fixed = false;                                          // exactly one body has fixed = true
  double voxel_mm = 0;                                         // required, > 0, equal for both bodies
  std::variant<ShapeSource, LabelsSource, MeshSource> source;  // exactly one of shape/labels/mesh
  std::optional<Eigen::Vector3d> origin_mm;                    // nullopt: "centre_of_mass"
  int line = 0;                                                // where [[body]] starts, for errors
};

/// The motion frame in world coordinates (docs/method.md#pose). Depth = horizontal × vertical, so that the
/// columns (horizontal, vertical, depth) are right-handed and the defaults give the world frame
/// ("vertical × horizontal" for depth, docs/method.md#pose, would make the default frame left-handed, depth = −z).
struct FrameSpec {
  Eigen::Vector3d vertical = Eigen::Vector3d::UnitY();
  Eigen::Vector3d horizontal = Eigen::Vector3d::UnitX();
};


enum class Criterion { kHamilton, kContactArea };  // f = A/D, or f = A
enum class AreaOver { kStatic, kMoving };
/// `method`: the thesis's measures and plain Fletcher–Reeves, or jointsynth's anti-aliased measures
/// with robust tracking (docs/method.md#robust-method).
enum class Method { kThesis, kRobust };
/// How a measure is computed: the thesis's (voxel/contact/overlap_volume.h, voxel/contact/contact_area.h), or
/// jointsynth's anti-aliased one on smoothed fields (voxel/contact/smooth_overlap_volume.h,
/// voxel/contact/smooth_contact_area.h).
enum class MeasureModel { kThesis, kSmooth };
using AreaModel = MeasureModel;
using VolumeModel = MeasureModel;

struct MotionSpec {
  Dof step = Dof::kRoll;                       // the stepped DOF
  double from = 0, to = 0, by = 0;             // internal units (mm or rad); by ≠ 0, sign towards `to`
  Criterion criterion = Criterion::kHamilton;
  AreaOver area_over = AreaOver::kStatic;
  PoseVector initial = PoseVector::Zero();     // internal units; initial.y is the V0 search's start
  /// A ligament-like restraint on the moving origin's displacement t = (x, y, z) from its scanned
  /// place: the criterion becomes f·exp(−|t|²/(2σ²)), σ = restraint_mm (y the
  /// V0-solved one). 0 (the default): off. The robust method only: the thesis method ignores it, so
  /// that it stays exactly the thesis's and `compare` can run both methods on one scene.
  double restraint_mm = 0;
  /// Held DOFs (a [motion] key naming which DOFs are free): free DOFs that are not
  /// optimised and stay at their initial value, e.g. ["horizontal", "depth"] for a talus held in the
  /// ankle mortise. Empty (the default): every DOF but the stepped one and vertical is free. The
  /// robust method only: a thesis scene that names it is refused.
  std::vector<Dof> held;
  /// The digits after the point that `from` and `by` carry as written in the scene (file units), set
  /// by the parser; −1 (a spec built in code): taken from the values themselves.
  int value_decimals = -1;

  /// value_decimals, or the larger count of decimals of `from` and `by` in file units.
  int StepDecimals() const;
  /// A stepped value (internal units) in the file's unit, rounded to StepDecimals(): how path.csv,
  /// transforms.csv, compare.csv and .pvd print the step (−7.5, not −7.499999999999999). Printing
  /// only: the search uses the exact from + k·by.
  double StepValueInFileUnit(double value) const;
};

struct ContactVolumeSpec {
  double v0_mm3 = 1.0;                     // V0, > 0
  std::optional<double> step_mm;           // signed; nullopt means −0.5 voxel (resolved when printed)
  double maximum_mm = 20.0;                // > 0
  double accuracy_mm = 0.005;              // > 0
  int subsamples = 1;                      // kernel samples per moving voxel and axis (1 = thesis)
  double noncontact_fraction = 0;          // D's far end: 0 = first touch (thesis), else V = ε·V0
  double volume_tolerance = 0;             // > 0: refine y to |V − level| ≤ τ·level (else accuracy_mm)
  VolumeModel model = VolumeModel::kThesis; // thesis kernel on the 0/1 lattice, or the smoothed field
  double smoothing_vox = 0.8;              // Gaussian σ of the fixed body's field (model = smooth), voxels
};

struct ContactAreaSpec {
  double iso = 1.0;        // marching-cubes threshold on the 0/1 field; inside when value ≥ iso
  double field_vox = 1.0;  // intersection-set distance, voxels (inclusive)
  int perimeter = 26;      // 6, 18 or 26
  AreaModel model = AreaModel::kThesis;
  double smoothing_vox = 0.8;  // Gaussian σ of the smoothed fields (model = smooth), voxels
};

struct OptimizerSpec {
  /// Central-difference interval s_i per free DOF (internal units). Missing DOFs use
  /// DefaultGradientStep; read it through GradientStep, the one place that applies the default.
  std::map<Dof, double> gradient_step;
  static constexpr double kDefaultGradientStepMm = 0.5;
  static constexpr double kDefaultGradientStepDeg = 1.0;
  /// kDefaultGradientStepMm, or kDefaultGradientStepDeg in radians for an angular DOF.
  static double DefaultGradientStep(Dof dof);
  /// s_i for `dof` (internal units): its gradient_step entry, else DefaultGradientStep(dof).
  double GradientStep(Dof dof) const;
  double line_step = 1.0;        // scaled units
  double line_accuracy = 0.01;   // scaled units
  double gradient_tol = 1.0e-3;  // |∇f| in scaled units
  int max_iterations = 50;
  bool scaled = true;
  /// Robust tracking (docs/method.md#tracking): predict each step from the previous ones, search a capture
  /// cross of capture_samples points along each free DOF spanning ±capture_scale·gradient_step
  /// around the prediction, polish the best with Fletcher–Reeves, and never return worse than the prediction.
  bool tracking = false;
  double capture_scale = 2.0;
  int capture_samples = 3;
};

struct SampleRange {
  double min = 0, max = 0;  // internal units
  int samples = 1;          // ≥ 1; both ends included
};
struct ExhaustiveSpec {
  std::map<Dof, SampleRange> ranges;  // one entry per free DOF; a missing DOF is held at its initial value
};

/// What `method = "robust"` (the default) changes, applied before a file's own [contact_volume],
/// [contact_area] and [optimizer] keys, which still override it. `method = "thesis"` keeps the
/// section structs' defaults above: the measures and plain warm-started Fletcher–Reeves of
/// docs/method.md#thesis-method. This is the one place the robust defaults live.
struct RobustMethodDefaults {
  int subsamples = 2;                    // 2³ kernel samples per moving voxel
  double noncontact_fraction = 0.1;      // D measured from V = 0.1·V0
  AreaModel area_model = AreaModel::kSmooth;
  VolumeModel volume_model = VolumeModel::kSmooth;
  double volume_tolerance = 1e-5;        // y solved to |V − V0| ≤ 1e-5·V0: D and f smooth in the pose
  bool tracking = true;
};

struct SceneSpec {
  std::filesystem::path file;  // the scene file itself (for error messages and relative paths)
  int version = 1;
  Method method = Method::kRobust;
  std::vector<BodySpec> bodies;  // exactly two; use FixedBody()/MovingBody()
  FrameSpec frame;
  AnatomicalFrame anatomy;  // voxel/base/anatomical_frame.h
  MotionSpec motion;
  ContactVolumeSpec contact_volume;
  ContactAreaSpec contact_area;
  OptimizerSpec optimizer;
  ExhaustiveSpec exhaustive;

  const BodySpec& FixedBody() const;
  const BodySpec& MovingBody() const;
  /// contact_volume.step_mm, or −0.5·voxel_mm.
  double ResolvedStep_mm() const;
  /// The motion frame as a rotation (columns horizontal, vertical, depth).
  Eigen::Matrix3d R_WN() const;
  /// Sets the fields RobustMethodDefaults lists to `method`'s defaults.
  void ApplyMethodDefaults();
};

}  // namespace jointsynth
