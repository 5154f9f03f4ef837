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


/// f = A/D, or f = A (both maximised, the volume constraint solved along vertical), or the congruence
/// of an elastic cartilage layer: U minimised at a given load (CongruenceSpec, LoadSpec).
enum class Criterion { kHamilton, kContactArea, kCongruence };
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

/// `[congruence]`: the congruence criterion's elastic layer (voxel/contact/winkler_layer.h). Both
/// cartilages are one Winkler layer of total thickness cartilage_mm between the fixed body's surface
/// (its signed distance field) and the moving body's surface samples.
struct CongruenceSpec {
  /// How thick the layer is at each sample of the moving surface:
  ///  - kScanGap (the default): it fills the scanned joint space. In a scan the space between the two
  ///    bones of a joint is their cartilage (uncompressed in a non-weight-bearing scan), so at a sample
  ///    whose distance to the fixed surface at the scanned pose is g ≤ joint_space_max_mm the layer is
  ///    g + thickness_offset_mm thick; farther samples (not articular) have no layer (they contact
  ///    only by entering the fixed bone). The scanned pose then touches the layer everywhere at once.
  ///  - kUniform: cartilage_mm at every sample.
  enum class Layer { kScanGap, kUniform };
  Layer layer = Layer::kScanGap;
  /// The largest scanned gap counted as cartilage (mm): hindfoot cartilage is at most about 1.5 mm per
  /// side, so a gap wider than 3 mm is not articular.
  double joint_space_max_mm = 3.0;
  /// Added to every articular sample's scanned gap (kScanGap, mm); the stability variants move it by ±0.5.
  double thickness_offset_mm = 0.0;
  /// h with kUniform: the talar and calcaneal cartilage together. Hindfoot articular cartilage is about 0.5–1 mm
  /// thick per side (ankle: 1.0–1.6 mm per side); 1.5 mm total is in that range.
  double cartilage_mm = 1.5;
  /// ε: the layer's stiffness rises from 0 to its Winkler value over its first onset_mm of compression
  /// (voxel/contact/winkler_layer.h: with discrete surface samples this makes the load a C¹ function
  /// of the pose). 0.1 mm is a fifth of the samples' spacing on 0.5 mm bodies; beyond it the layer acts
  /// as one of thickness cartilage_mm − onset_mm/2.
  double onset_mm = 0.1;
  /// Lattice spacing of the fixed body's signed distance field; nullopt: the bodies' voxel_mm.
  std::optional<double> field_spacing_mm;
  double FieldSpacing_mm(double voxel_mm) const { return field_spacing_mm ? *field_spacing_mm : voxel_mm; }
};

/// `[load]`: what the congruence criterion's layer carries (sim/search/load_solve.h).
struct LoadSpec {
  /// W/k: the load over the layer's foundation stiffness (mm³). 28 mm³ is one body weight (700 N)
  /// on k = (1 − ν)E / ((1 + ν)(1 − 2ν)h) = 25 N/mm³ for E = 10 MPa, ν = 0.45, h = 1.5 mm (the
  /// thin bonded layer's modulus used by elastic-foundation joint models, e.g. Blankevoort 1991).
  double load_mm3 = 28.0;
  /// The load's direction in world coordinates (unit), the way it pushes the moving body into the
  /// fixed one; nullopt: "facets", the area-weighted mean outward normal of the moving body's
  /// surface samples within facet_gap_mm of the fixed body at the scanned pose.
  std::optional<Eigen::Vector3d> direction_W;
  double facet_gap_mm = 2.0;
  /// The load solve's bracket past first touch (mm): a load not carried within it is infeasible.
  double maximum_mm = 5.0;
  /// κ: a lateral spring on the moving origin's displacement t⊥ perpendicular to the load, a stand-in
  /// for the ligaments and the ankle mortise that the two-bone model lacks: ½·κ·(W/k)·|t⊥|² is added
  /// to U (κ per mm, a fraction of the load per mm of displacement). 0.1/mm is 70 N/mm at 700 N, the
  /// order of the ankle complex's restraint to talar translation under load.
  double lateral_stiffness = 0.1;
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
  CongruenceSpec congruence;  // read with criterion = "congruence" only
  LoadSpec load;              // read with criterion = "congruence" only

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
