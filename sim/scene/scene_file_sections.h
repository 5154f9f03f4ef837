#pragma once
// The scene file's sections, one line per key, shared by the reader (scene_file_read.cc: TOML →
// SceneSpec, with the checks) and the writer (scene_file_write.cc: SceneSpec → an ordered JSON tree
// that prints as TOML or JSON), so that what is read and what is printed cannot drift apart.
// Private to sim/scene (scene_file.h is the public header).
//
// How it is organised, so that adding a key is one small, table-like change:
//  - Each table of the file has a key list (kFrameKeys, ...). Its Reader rejects any other key up
//    front, so a misspelt key is reported as unknown rather than as a missing neighbour.
//  - Each section is one template `XxxSection(IO&, SceneSpec&)` with one line per key, e.g.
//        io.Real("v0_mm3", s.contact_volume.v0_mm3, kPositive);
//    instantiated with IO = Reader in the reader and IO = Writer in the writer; both classes have
//    the same typed-key methods (Real, DofReal, Integer, Bool, String, Enum, Direction, ...).
//  - A key whose shape depends on other keys (step, initial, held, gradient_step, the exhaustive
//    ranges) is a pair of overloads declared here, one taking a Reader (defined in the reader) and one
//    taking a Writer (defined in the writer); a check that only reading needs is called under
//    `if constexpr (IO::kReading)`.
//  - kSections lists the sections in file order; a new section is one row there.
// Bodies have hand-written read and write functions (their shape depends on the source).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "sim/scene/pose.h"
#include "sim/scene/scene_spec.h"
#include "voxel/toml/toml_values.h"

namespace jointsynth::scene_file {

class Reader;  // scene_file_read.cc
class Writer;  // scene_file_write.cc

inline constexpr std::string_view kDataVariable = "${JOINTSYNTH_DATA}";

/// Degrees computed from radians carry a few ulps of noise (2.5° → 2.5000000000000004°). Rounding to
/// 15 significant digits removes it, and makes print → parse → print a fixed point.
inline double CleanDegrees(double deg) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", deg);
  return std::strtod(buf, nullptr);
}

/// A DOF's value in the file's unit (mm or degrees), cleaned for printing.
inline double ToFileUnit(Dof dof, double value) {
  return IsAngular(dof) ? CleanDegrees(DofToFileUnit(dof, value)) : value;
}

/// The reason a DOF is not free (docs/method.md#fletcher-reeves-search: free = the pose minus the stepped DOF and minus y), or "".
inline std::string NotFreeReason(Dof dof, Dof step) {
  std::string free;
  for (int d = 0; d < kNumDofs; ++d)
    if (Dof(d) != Dof::kY && Dof(d) != step) free += (free.empty() ? "" : ", ") + std::string(DofName(Dof(d)));
  if (dof == Dof::kY)
    return "vertical is solved by the V0 search (DESIGN §6), not optimised; expected a free DOF: " + free;
  if (dof == step)
    return std::string(DofName(dof)) + " is the stepped DOF ([motion] step); expected a free DOF: " + free;
  return "";
}

// ---------------------------------------------------------------------------------------------------
// Checks on values.

inline constexpr RealCheck kPositive{[](double v) { return v > 0; }, "a number > 0"};
inline constexpr RealCheck kNonZero{[](double v) { return v != 0; }, "a non-zero number"};
inline constexpr IntCheck kAtLeastOne{[](long long v) { return v >= 1; }, "an integer >= 1"};
inline constexpr IntCheck kSubsamples{[](long long v) { return v >= 1 && v <= 8; }, "an integer from 1 to 8"};
inline constexpr RealCheck kNonNegative{[](double v) { return v >= 0; }, "a number >= 0 (0: off)"};
inline constexpr RealCheck kFraction{[](double v) { return v >= 0 && v < 1; }, "a number in [0, 1)"};
inline constexpr RealCheck kTolerance{[](double v) { return v >= 0 && v < 0.1; }, "a number in [0, 0.1)"};
inline constexpr RealCheck kSmoothing{[](double v) { return v >= 0.5 && v <= 4; }, "a number of voxels in [0.5, 4]"};
// Bounds against hangs and overflow: the V0 search steps at most maximum_mm / |step_mm| times and
// bisects to accuracy_mm; the optimiser iterates at most max_iterations times.
inline constexpr RealCheck kMaximumMm{[](double v) { return v > 0 && v <= 1000; }, "a number of mm in (0, 1000]"};
inline constexpr RealCheck kStepMm{[](double v) { return std::abs(v) >= 1e-4 && std::abs(v) <= 1000; },
                                   "a non-zero number of mm with 1e-4 <= |step_mm| <= 1000"};
inline constexpr RealCheck kAccuracyMm{[](double v) { return v >= 1e-6 && v <= 10; }, "a number of mm in [1e-6, 10]"};
inline constexpr RealCheck kSmallPositive{[](double v) { return v >= 1e-12 && v <= 1e6; }, "a number in [1e-12, 1e6]"};
inline constexpr IntCheck kIterations{[](long long v) { return v >= 1 && v <= 100000; }, "an integer from 1 to 100000"};
// The congruence criterion's layer and load (physically: cartilage of 0.1–10 mm, a soft onset of at
// most 1 mm, a field lattice of 0.05–5 mm, loads of 1e-3–1e6 mm³, brackets and gaps of up to 100 mm).
inline constexpr RealCheck kCartilageMm{[](double v) { return v >= 0.1 && v <= 10; }, "a number of mm in [0.1, 10]"};
inline constexpr RealCheck kOnsetMm{[](double v) { return v >= 0 && v <= 1; }, "a number of mm in [0, 1] (0: the plain Winkler layer)"};
inline constexpr RealCheck kOffsetMm{[](double v) { return v >= -5 && v <= 5; }, "a number of mm in [-5, 5]"};
inline constexpr RealCheck kFieldSpacingMm{[](double v) { return v >= 0.05 && v <= 5; }, "a number of mm in [0.05, 5]"};
inline constexpr RealCheck kLoadMm3{[](double v) { return v >= 1e-3 && v <= 1e6; }, "a number of mm³ in [1e-3, 1e6]"};
inline constexpr RealCheck kLoadBracketMm{[](double v) { return v > 0 && v <= 100; }, "a number of mm in (0, 100]"};
inline constexpr RealCheck kStiffnessPerMm{[](double v) { return v >= 0 && v <= 1e3; }, "a number per mm in [0, 1000] (0: off)"};
inline constexpr IntCheck kPerimeter{[](long long v) { return v == 6 || v == 18 || v == 26; }, "6, 18 or 26"};

inline constexpr std::pair<std::string_view, Method> kMethodNames[] = {{"thesis", Method::kThesis},
                                                                       {"robust", Method::kRobust}};
inline constexpr std::pair<std::string_view, AreaModel> kAreaModelNames[] = {{"thesis", AreaModel::kThesis},
                                                                             {"smooth", AreaModel::kSmooth}};
inline constexpr std::pair<std::string_view, Criterion> kCriterionNames[] = {{"hamilton", Criterion::kHamilton},
                                                                             {"contact_area", Criterion::kContactArea},
                                                                             {"congruence", Criterion::kCongruence}};
inline constexpr std::pair<std::string_view, CongruenceSpec::Layer> kLayerNames[] = {
    {"scan_gap", CongruenceSpec::Layer::kScanGap}, {"uniform", CongruenceSpec::Layer::kUniform}};
inline constexpr std::pair<std::string_view, AreaOver> kAreaOverNames[] = {{"static", AreaOver::kStatic},
                                                                           {"moving", AreaOver::kMoving}};

// ---------------------------------------------------------------------------------------------------
// The sections, one line per key. Key lists first: a key must be in its table's list to be read.

inline constexpr std::string_view kFrameKeys[] = {"vertical", "horizontal"};
inline constexpr std::string_view kAnatomyKeys[] = {"superior", "anterior", "medial"};
inline constexpr std::string_view kMotionKeys[] = {"step", "from", "to", "by", "criterion", "area_over", "initial",
                                                   "restraint_mm", "held"};
inline constexpr std::string_view kContactVolumeKeys[] = {"v0_mm3",     "step_mm",    "maximum_mm",
                                                          "accuracy_mm", "subsamples", "noncontact_fraction",
                                                          "model", "smoothing_vox", "volume_tolerance"};
inline constexpr std::string_view kContactAreaKeys[] = {"iso", "field_vox", "perimeter", "model", "smoothing_vox"};
inline constexpr std::string_view kOptimizerKeys[] = {"gradient_step", "line_step", "line_accuracy", "gradient_tol",
                                                      "max_iterations", "scaled", "tracking", "capture_scale",
                                                      "capture_samples"};
inline constexpr std::string_view kCongruenceKeys[] = {"layer", "cartilage_mm", "joint_space_max_mm",
                                                       "thickness_offset_mm", "onset_mm", "field_spacing_mm"};
inline constexpr std::string_view kLoadKeys[] = {"load_mm3", "direction", "facet_gap_mm", "maximum_mm",
                                                 "lateral_stiffness"};
inline constexpr std::string_view kExhaustiveKeys[] = {"horizontal", "vertical", "depth", "roll", "pitch", "yaw",
                                                       "x", "y", "z", "ry", "rx", "rz"};

// The read-only checks (scene_file_read.cc).
void CheckOrthogonal(const Reader& r, std::string_view a_key, const Eigen::Vector3d& a, std::string_view b_key,
                     const Eigen::Vector3d& b);
/// The range's direction and step count; then the decimals of from and by as written.
void FinishMotionRange(const Reader& r, MotionSpec& m);
/// maximum_mm / |step_mm| is at most the V0 search's step cap.
void CheckVolumeSteps(const Reader& r, const ContactVolumeSpec& v, double voxel_mm);
/// What one criterion reads and the other refuses: the thesis method and restraint_mm with
/// "congruence"; [contact_volume], [contact_area] with it, [congruence] and [load] without it. A
/// refused section or key is an error naming it.
void CheckCriterionKeys(const Reader& r, const SceneSpec& s);
void RefuseSectionUnless(const Reader& r, bool allowed, std::string_view section, const std::string& why);
/// The congruence layer's onset below half its thickness.
void CheckOnset(const Reader& r, const CongruenceSpec& c);

// The keys whose shape depends on other keys: each a Reader overload (scene_file_read.cc) and a
// Writer overload (scene_file_write.cc).
/// step = a DOF name, or a joint coordinate's name (sim/scene/joint_coordinates.h) where a DOF's axis
/// lies within 5° of its anatomical axis: that DOF, and *sign = −1 when it turns (moves) the other
/// way, so that from, to and by, given in the coordinate's sense, are negated. Printed as the DOF.
void StepKey(const Reader& r, const SceneSpec& s, Dof& step, int* sign);
void StepKey(Writer& w, Dof& step);
/// initial = { dof = value, ... }: any DOF, file units; every DOF when printed.
void InitialKey(const Reader& r, MotionSpec& m);
void InitialKey(Writer& w, MotionSpec& m);
/// restraint_mm and held = ["horizontal", ...]; printed only when on, so that scenes without them
/// print as before (and run folders written before them still --resume).
void RestraintKeys(const Reader& r, Method method, MotionSpec& m);
void RestraintKeys(Writer& w, Method method, MotionSpec& m);
/// gradient_step = { dof = s_i }: free DOFs only, > 0, file units; every free DOF when printed.
void GradientStepKey(const Reader& r, OptimizerSpec& o, Dof step);
void GradientStepKey(Writer& w, OptimizerSpec& o, Dof step);
/// [load] direction = "facets" (nullopt) or [x, y, z] (world, any length > 0, normalised).
void LoadDirectionKey(const Reader& r, LoadSpec& l);
void LoadDirectionKey(Writer& w, LoadSpec& l);
/// dof = { min, max, samples }: free DOFs only; a DOF left out is held at its initial value.
void ExhaustiveRanges(const Reader& r, SceneSpec& s);
void ExhaustiveRanges(Writer& w, SceneSpec& s);

template <class IO>
void FrameSection(IO& io, SceneSpec& s) {
  io.Direction("vertical", s.frame.vertical);
  io.Direction("horizontal", s.frame.horizontal);
  if constexpr (IO::kReading) CheckOrthogonal(io, "vertical", s.frame.vertical, "horizontal", s.frame.horizontal);
}

template <class IO>
void AnatomySection(IO& io, SceneSpec& s) {
  io.Direction("superior", s.anatomy.superior_W);
  io.Direction("anterior", s.anatomy.anterior_W);
  io.Direction("medial", s.anatomy.medial_W);
  if constexpr (IO::kReading) {
    CheckOrthogonal(io, "superior", s.anatomy.superior_W, "anterior", s.anatomy.anterior_W);
    CheckOrthogonal(io, "superior", s.anatomy.superior_W, "medial", s.anatomy.medial_W);
    CheckOrthogonal(io, "anterior", s.anatomy.anterior_W, "medial", s.anatomy.medial_W);
  }
}

template <class IO>
void MotionSection(IO& io, SceneSpec& s) {
  MotionSpec& m = s.motion;
  int alias_sign = 1;
  if constexpr (IO::kReading) StepKey(io, s, m.step, &alias_sign);
  else StepKey(io, m.step);
  io.DofReal("from", m.from, m.step, kAnyReal, Need::kRequired);
  io.DofReal("to", m.to, m.step, kAnyReal, Need::kRequired);
  io.DofReal("by", m.by, m.step, kNonZero, Need::kRequired);
  if constexpr (IO::kReading) {
    if (alias_sign < 0) {  // exact: negation commutes with from + k·by's rounding
      m.from = -m.from;
      m.to = -m.to;
      m.by = -m.by;
    }
    FinishMotionRange(io, m);
  }
  io.Enum("criterion", m.criterion, kCriterionNames);
  io.Enum("area_over", m.area_over, kAreaOverNames);
  InitialKey(io, m);
  RestraintKeys(io, s.method, m);
  if constexpr (IO::kReading) CheckCriterionKeys(io, s);
}

inline bool IsCongruence(const SceneSpec& s) { return s.motion.criterion == Criterion::kCongruence; }
inline bool NotCongruence(const SceneSpec& s) { return !IsCongruence(s); }

template <class IO>
void ContactVolumeSection(IO& io, SceneSpec& s) {
  if constexpr (IO::kReading) {
    RefuseSectionUnless(io, NotCongruence(s), "contact_volume",
                        "criterion = \"congruence\" solves a load, not an overlap volume: [contact_volume] does not "
                        "apply; set the load in [load]");
    if (IsCongruence(s)) return;
  }
  io.Real("v0_mm3", s.contact_volume.v0_mm3, kPositive);
  io.OptionalReal("step_mm", s.contact_volume.step_mm, kStepMm, -0.5 * s.bodies.at(0).voxel_mm);
  io.Real("maximum_mm", s.contact_volume.maximum_mm, kMaximumMm);
  io.Real("accuracy_mm", s.contact_volume.accuracy_mm, kAccuracyMm);
  if constexpr (IO::kReading) CheckVolumeSteps(io, s.contact_volume, s.bodies.at(0).voxel_mm);
  io.Integer("subsamples", s.contact_volume.subsamples, kSubsamples);
  io.Real("noncontact_fraction", s.contact_volume.noncontact_fraction, kFraction);
  io.Enum("model", s.contact_volume.model, kAreaModelNames);
  io.Real("smoothing_vox", s.contact_volume.smoothing_vox, kSmoothing);
  io.Real("volume_tolerance", s.contact_volume.volume_tolerance, kTolerance);
}

template <class IO>
void ContactAreaSection(IO& io, SceneSpec& s) {
  if constexpr (IO::kReading) {
    RefuseSectionUnless(io, NotCongruence(s), "contact_area",
                        "criterion = \"congruence\" measures contact on its elastic layer: [contact_area] does not apply");
    if (IsCongruence(s)) return;
  }
  io.Real("iso", s.contact_area.iso, kPositive);
  io.Real("field_vox", s.contact_area.field_vox, kPositive);
  io.Integer("perimeter", s.contact_area.perimeter, kPerimeter);
  io.Enum("model", s.contact_area.model, kAreaModelNames);
  io.Real("smoothing_vox", s.contact_area.smoothing_vox, kSmoothing);
}

template <class IO>
void CongruenceSection(IO& io, SceneSpec& s) {
  CongruenceSpec& c = s.congruence;
  if constexpr (IO::kReading) {
    RefuseSectionUnless(io, IsCongruence(s), "congruence",
                        "[congruence] is read with criterion = \"congruence\" only; remove it or set [motion] criterion = "
                        "\"congruence\"");
    if (!IsCongruence(s)) return;
  }
  io.Enum("layer", c.layer, kLayerNames);
  io.Real("cartilage_mm", c.cartilage_mm, kCartilageMm);
  io.Real("joint_space_max_mm", c.joint_space_max_mm, kCartilageMm);
  io.Real("thickness_offset_mm", c.thickness_offset_mm, kOffsetMm);
  io.Real("onset_mm", c.onset_mm, kOnsetMm);
  if constexpr (IO::kReading) CheckOnset(io, c);
  io.OptionalReal("field_spacing_mm", c.field_spacing_mm, kFieldSpacingMm, c.FieldSpacing_mm(s.bodies.at(0).voxel_mm));
}

template <class IO>
void LoadSection(IO& io, SceneSpec& s) {
  LoadSpec& l = s.load;
  if constexpr (IO::kReading) {
    RefuseSectionUnless(io, IsCongruence(s), "load",
                        "[load] is read with criterion = \"congruence\" only; remove it or set [motion] criterion = "
                        "\"congruence\"");
    if (!IsCongruence(s)) return;
  }
  io.Real("load_mm3", l.load_mm3, kLoadMm3);
  LoadDirectionKey(io, l);
  io.Real("facet_gap_mm", l.facet_gap_mm, kLoadBracketMm);
  io.Real("maximum_mm", l.maximum_mm, kLoadBracketMm);
  io.Real("lateral_stiffness", l.lateral_stiffness, kStiffnessPerMm);
}

template <class IO>
void OptimizerSection(IO& io, SceneSpec& s) {
  OptimizerSpec& o = s.optimizer;
  GradientStepKey(io, o, s.motion.step);
  io.Real("line_step", o.line_step, kPositive);
  io.Real("line_accuracy", o.line_accuracy, kSmallPositive);
  io.Real("gradient_tol", o.gradient_tol, kSmallPositive);
  io.Integer("max_iterations", o.max_iterations, kIterations);
  io.Bool("scaled", o.scaled);
  io.Bool("tracking", o.tracking);
  io.Real("capture_scale", o.capture_scale, kPositive);
  io.Integer("capture_samples", o.capture_samples, kAtLeastOne);
}

template <class IO>
void ExhaustiveSection(IO& io, SceneSpec& s) {
  ExhaustiveRanges(io, s);
}

/// Top-level keys other than the sections and the bodies.
template <class IO>
void TopSection(IO& io, SceneSpec& s) {
  io.Enum("method", s.method, kMethodNames);
}

// ---------------------------------------------------------------------------------------------------
// The sections in file order. A new section is one row (and its struct, key list and template).

template <class IO>
struct SectionRow {
  std::string_view name;
  std::span<const std::string_view> keys;
  void (*run)(IO&, SceneSpec&);
  /// Whether the section is printed for this scene (nullptr: always). The congruence criterion's
  /// sections print only with it and the volume and area sections only without it, so that the other
  /// criteria's scenes print as they always have (and their run folders still --resume).
  bool (*printed)(const SceneSpec&) = nullptr;
};
template <class IO>
inline const SectionRow<IO> kSections[] = {
    {"frame", kFrameKeys, &FrameSection<IO>},
    {"anatomy", kAnatomyKeys, &AnatomySection<IO>},
    {"motion", kMotionKeys, &MotionSection<IO>},
    {"contact_volume", kContactVolumeKeys, &ContactVolumeSection<IO>, &NotCongruence},
    {"contact_area", kContactAreaKeys, &ContactAreaSection<IO>, &NotCongruence},
    {"optimizer", kOptimizerKeys, &OptimizerSection<IO>},
    {"exhaustive", kExhaustiveKeys, &ExhaustiveSection<IO>},
    {"congruence", kCongruenceKeys, &CongruenceSection<IO>, &IsCongruence},
    {"load", kLoadKeys, &LoadSection<IO>, &IsCongruence},
};

}  // namespace jointsynth::scene_file
