// Scene files, reading: TOML in (voxel/toml/strict_toml.h), SceneSpec out, with every check
// (scene_file.h says what is checked; scene_file_sections.h holds the keys, shared with the writer).

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "sim/scene/joint_coordinates.h"
#include "sim/scene/scene_file.h"
#include "sim/scene/scene_file_sections.h"
#include "voxel/support/format.h"
#include "voxel/support/input_file.h"
#include "voxel/support/size_limits.h"
#include "voxel/toml/strict_toml.h"

namespace jointsynth::scene_file {

namespace fs = std::filesystem;

constexpr double kOrthogonalTol = 1e-6;  // |â·b̂| for frame and anatomy directions
// A vector whose norm is this close to 1 is stored as given, so that printing a normalised vector
// and reading it back is a fixed point (dividing by a norm of 1 ± 1 ulp would change the last bits).
constexpr double kUnitNormTol = 1e-14;
constexpr double kMatrixTol = 1e-6;      // relative, for a mesh transform's rotation·scale part
constexpr double kLastRowTol = 1e-9;     // absolute, for a mesh transform's last row
constexpr long long kMaxSteps = 1000000;  // a larger [motion] range is surely a typo in `by`
constexpr long long kMaxVolumeSteps = 1000000;  // maximum_mm / |step_mm|

struct Context : TomlFile {
  fs::path base_dir;   // where relative paths resolve (absolute)
  SceneLoadOptions options;
};

namespace {

/// A derived quantity in a message (a cosine, a residual): 3 significant digits.
std::string FormatShort(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

/// A non-zero vector, normalised (left as given when already unit within kUnitNormTol).
Eigen::Vector3d ToDirection(const Context& ctx, const toml::node& node, const std::string& field) {
  Eigen::Vector3d v = ToVec3(ctx, node, field);
  const double norm = v.norm();
  if (!(norm > 0)) FailAt(ctx, LineOf(node), field, "expected a non-zero direction, got [0, 0, 0]");
  if (std::abs(norm - 1.0) > kUnitNormTol) v /= norm;
  return v;
}

/// `file = "..."`: `${JOINTSYNTH_DATA}` expanded, relative paths against the scene's folder.
fs::path ToPath(const Context& ctx, const toml::node& node, const std::string& field) {
  const std::string& text = ToString(ctx, node, field, "a file path (a string)");
  if (text.empty()) FailAt(ctx, LineOf(node), field, "expected a file path, got an empty string");
  // Any `${` but a leading ${JOINTSYNTH_DATA} is refused (fuzz_scene found a second variable after
  // the leading one kept as text: the printed scene, its path expanded, no longer parsed).
  const bool leading = text.starts_with(kDataVariable);
  if (text.find("${", leading ? kDataVariable.size() : 0) != std::string::npos)
    FailAt(ctx, LineOf(node), field,
           "unknown variable in " + TomlQuote(text) + "; only a leading ${JOINTSYNTH_DATA} is expanded");
  fs::path path;
  if (leading) {
    fs::path data;
    if (ctx.options.data_dir) {
      data = *ctx.options.data_dir;
    } else if (const char* env = std::getenv("JOINTSYNTH_DATA"); env && *env) {
      data = env;
    } else {
      FailAt(ctx, LineOf(node), field,
             TomlQuote(text) + " uses ${JOINTSYNTH_DATA}, which is not set; pass --data DIR or set the "
             "environment variable JOINTSYNTH_DATA to the data folder");
    }
    std::string rest = text.substr(kDataVariable.size());
    if (!rest.empty() && rest.front() != '/')
      FailAt(ctx, LineOf(node), field,
             "expected ${JOINTSYNTH_DATA} to be followed by '/' or nothing, got " + TomlQuote(text));
    while (!rest.empty() && rest.front() == '/') rest.erase(0, 1);
    path = fs::absolute(data) / rest;
  } else {
    path = text;
    if (path.is_relative()) path = ctx.base_dir / path;
  }
  path = path.lexically_normal();
  if (!path.has_filename() && path.has_parent_path()) path = path.parent_path();  // drop a trailing '/'
  return path;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Reader: a StrictTable with the scene's own typed keys, and the Writer's method names.

class Reader : public StrictTable {
 public:
  static constexpr bool kReading = true;

  Reader(const Context& ctx, const toml::table* table, std::string path, std::span<const std::string_view> keys, int line)
      : StrictTable(ctx, table, std::move(path), keys, line), ctx_(ctx) {}

  const Context& ctx() const { return ctx_; }

  void OptionalReal(std::string_view key, std::optional<double>& out, RealCheck check, double /*resolved*/) const {
    if (const toml::node* node = Take(key)) out = ToReal(ctx_, *node, Field(key), check);
  }
  /// A DOF's value: the file's mm or degrees in, mm or radians out.
  void DofReal(std::string_view key, double& out, Dof dof, RealCheck check = kAnyReal, Need need = Need::kOptional) const {
    if (const toml::node* node = Take(key)) out = DofFromFileUnit(dof, ToReal(ctx_, *node, Field(key), check));
    else if (need == Need::kRequired) FailMissing(key, std::string(check.expected) + (IsAngular(dof) ? " in degrees" : " in mm"));
  }
  void Direction(std::string_view key, Eigen::Vector3d& out) const {
    if (const toml::node* node = Take(key)) out = ToDirection(ctx_, *node, Field(key));
  }

 private:
  const Context& ctx_;
};

namespace {

/// Calls `entry(dof, node, field)` for each key of the DOF-keyed table at `key` (initial,
/// gradient_step, exhaustive), in file order. Keys are DOF names or aliases; naming one DOF twice is
/// an error, and so is a DOF for which `refuse(dof)` returns a reason.
template <class Refuse, class Entry>
void ReadDofTable(const Reader& r, const toml::table& table, const std::string& field, Refuse refuse, Entry entry) {
  std::vector<std::pair<const toml::key*, const toml::node*>> items;
  for (auto&& [key, node] : table) items.emplace_back(&key, &node);
  std::sort(items.begin(), items.end(), [](const auto& a, const auto& b) {
    return std::pair(LineOf(*a.first), a.first->source().begin.column) <
           std::pair(LineOf(*b.first), b.first->source().begin.column);
  });
  std::map<Dof, const toml::key*> seen;
  for (const auto& [key, node] : items) {
    const std::string key_field = field + "." + std::string(key->str());
    const std::optional<Dof> dof = ParseDofName(key->str());
    if (!dof)
      FailAt(r.ctx(), LineOf(*key), key_field,
             "unknown DOF; expected horizontal, vertical, depth, roll, pitch or yaw (or x, y, z, ry, rx, rz)");
    if (const auto it = seen.find(*dof); it != seen.end())
      FailAt(r.ctx(), LineOf(*key), key_field,
             "names the same DOF as '" + std::string(it->second->str()) + "' (line " + std::to_string(LineOf(*it->second)) +
                 "); expected each DOF once");
    seen.emplace(*dof, key);
    if (const std::string reason = refuse(*dof); !reason.empty()) FailAt(r.ctx(), LineOf(*key), key_field, reason);
    entry(*dof, *node, key_field);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// The sections' read-only checks and hand-written keys (scene_file_sections.h).

void CheckOrthogonal(const Reader& r, std::string_view a_key, const Eigen::Vector3d& a, std::string_view b_key,
                     const Eigen::Vector3d& b) {
  const double dot = a.normalized().dot(b.normalized());
  if (std::abs(dot) > kOrthogonalTol)
    r.FailKey(b_key, "not orthogonal to " + r.Field(a_key) + " (cosine " + FormatShort(dot) +
                         "); expected directions at 90 degrees (|cosine| <= 1e-6)");
}

void StepKey(const Reader& r, const SceneSpec& s, Dof& step, int* sign) {
  *sign = 1;
  const toml::node* node = r.Take("step");
  if (!node) return;
  const std::string& name = ToString(r.ctx(), *node, r.Field("step"), "a DOF name");
  if (const std::optional<JointCoordinate> coordinate = ParseJointCoordinateName(name)) {
    // An anatomical name: the DOF whose axis is that coordinate's ([frame] and [anatomy] are read).
    const Eigen::Matrix3d R_WN = s.R_WN();
    const auto found = DofForCoordinate(*coordinate, R_WN, s.anatomy);
    if (!found) {
      std::string angles;
      for (int d = 0; d < kNumDofs; ++d) {
        if (IsAngular(Dof(d)) != IsAngular(*coordinate) || Dof(d) == Dof::kY) continue;
        const std::optional<AnatomicalAlias> nearest = AnatomicalAliasOf(Dof(d), R_WN, s.anatomy, 90);
        angles += (angles.empty() ? "" : ", ") + std::string(DofName(Dof(d))) + " is " +
                  jointsynth::FormatShort(nearest ? nearest->off_axis_deg : 90, 3) + " deg from " +
                  std::string(nearest ? JointCoordinateName(nearest->coordinate) : "any");
      }
      r.FailKey("step", TomlQuote(name) + " names no DOF of this scene: no DOF's axis lies within " +
                            FormatShort(kAnatomicalAliasToleranceDeg) + " deg of its anatomical axis (" + angles +
                            "); step a DOF by its own name");
    }
    if (found->first == Dof::kY)
      r.FailKey("step", TomlQuote(name) + " is the vertical DOF here, which is solved by the V0 search, not stepped");
    step = found->first;
    *sign = found->second.sign;
    return;
  }
  const std::optional<Dof> dof = ParseDofName(name);
  if (!dof)
    r.FailKey("step", "expected a DOF name (horizontal, depth, roll, pitch, yaw, or x, z, ry, rx, rz) or a joint "
                      "coordinate (dorsi_plantar, inversion_eversion, internal_external, medial_lateral, "
                      "anterior_posterior), got " + TomlQuote(name));
  if (*dof == Dof::kY)
    r.FailKey("step", "the vertical DOF cannot be stepped: y is solved by the V0 search (DESIGN §6); expected "
                      "horizontal, depth, roll, pitch or yaw");
  step = *dof;
}

void FinishMotionRange(const Reader& r, MotionSpec& m) {
  const std::string unit(DofUnit(m.step));
  const std::string from = FormatTomlFloat(ToFileUnit(m.step, m.from));
  const std::string to = FormatTomlFloat(ToFileUnit(m.step, m.to));
  if (m.to != m.from && ((m.to > m.from) != (m.by > 0)))
    r.FailKey("by", "by = " + FormatTomlFloat(ToFileUnit(m.step, m.by)) + " points away from to (from = " + from +
                        ", to = " + to + "); expected a " + (m.to > m.from ? "positive" : "negative") + " step");
  const double steps = std::floor((m.to - m.from) / m.by + 0.5) + 1;
  if (steps > static_cast<double>(kMaxSteps))
    r.FailKey("by", "from " + from + " to " + to + " by " + FormatTomlFloat(ToFileUnit(m.step, m.by)) + " " + unit +
                        " makes " + FormatTomlFloat(steps) + " steps; expected at most " + std::to_string(kMaxSteps));
  m.value_decimals = -1;
  m.value_decimals = m.StepDecimals();  // the decimals of from and by as written
}

void InitialKey(const Reader& r, MotionSpec& m) {
  const toml::node* node = r.Take("initial");
  if (!node) return;
  ReadDofTable(r, ToTable(r.ctx(), *node, r.Field("initial")), r.Field("initial"), [](Dof) { return std::string(); },
               [&](Dof dof, const toml::node& value, const std::string& field) {
                 m.initial[static_cast<int>(dof)] = DofFromFileUnit(dof, ToReal(r.ctx(), value, field));
               });
}

namespace {

/// held = ["horizontal", ...]: free DOFs, each once, at least one DOF left free; not with the thesis method.
void ReadHeld(const Reader& r, Method method, MotionSpec& m) {
  const toml::node* node = r.Take("held");
  if (!node) return;
  if (method == Method::kThesis)
    r.FailKey("held", "holding DOFs is not part of the thesis's method; remove it or use method = \"robust\"");
  const toml::array* list = node->as_array();
  if (!list) r.FailKey("held", "expected a list of DOF names such as [\"horizontal\", \"depth\"], got " + DescribeNode(*node));
  for (const toml::node& item : *list) {
    const std::string& name = ToString(r.ctx(), item, r.Field("held"), "a DOF name");
    const std::optional<Dof> dof = ParseDofName(name);
    if (!dof) r.FailKey("held", "expected DOF names (horizontal, depth, roll, pitch, yaw, or x, z, ry, rx, rz), got " + TomlQuote(name));
    if (const std::string reason = NotFreeReason(*dof, m.step); !reason.empty()) r.FailKey("held", reason);
    if (std::find(m.held.begin(), m.held.end(), *dof) != m.held.end())
      r.FailKey("held", TomlQuote(name) + " is listed twice; expected each DOF once");
    m.held.push_back(*dof);
  }
  if (m.held.size() + 2 >= static_cast<size_t>(kNumDofs))
    r.FailKey("held", "holds every free DOF; expected at least one DOF left to optimise");
}

}  // namespace

void RestraintKeys(const Reader& r, Method method, MotionSpec& m) {
  r.Real("restraint_mm", m.restraint_mm, kNonNegative);
  ReadHeld(r, method, m);
}

void CheckVolumeSteps(const Reader& r, const ContactVolumeSpec& v, double voxel_mm) {
  const double step_mm = v.step_mm ? std::abs(*v.step_mm) : 0.5 * voxel_mm;
  const double steps = v.maximum_mm / step_mm;
  if (steps > static_cast<double>(kMaxVolumeSteps))
    r.FailKey(v.step_mm ? "step_mm" : "maximum_mm",
              "maximum_mm / |step_mm| = " + FormatDouble(v.maximum_mm) + " / " + FormatDouble(step_mm) + " makes " +
                  std::to_string(static_cast<long long>(std::floor(steps))) + " V0 search steps; expected at most " +
                  std::to_string(kMaxVolumeSteps));
}

void CheckCriterionKeys(const Reader& r, const SceneSpec& s) {
  if (!IsCongruence(s)) return;
  if (s.method == Method::kThesis)
    r.FailKey("criterion", "\"congruence\" is not part of the thesis's method; use method = \"robust\"");
  if (s.motion.restraint_mm > 0)
    r.FailKey("restraint_mm", "the restraint is a factor on Hamilton's f; criterion = \"congruence\" restrains the "
                              "talus with [load] lateral_stiffness instead");
}

void RefuseSectionUnless(const Reader& r, bool allowed, std::string_view section, const std::string& why) {
  if (!allowed && r.table()) FailAt(r.ctx(), r.line(), std::string(section), why);
}

void CheckOnset(const Reader& r, const CongruenceSpec& c) {
  const double thinnest = c.layer == CongruenceSpec::Layer::kUniform ? c.cartilage_mm : c.joint_space_max_mm;
  if (c.onset_mm >= 0.5 * thinnest)
    r.FailKey("onset_mm", "expected an onset below half the layer (" + FormatTomlFloat(0.5 * thinnest) + " mm), got " +
                              FormatTomlFloat(c.onset_mm));
}

void LoadDirectionKey(const Reader& r, LoadSpec& l) {
  const toml::node* node = r.Take("direction");
  if (!node) return;
  if (const auto* text = node->as_string()) {
    if (text->get() != "facets")
      r.FailKey("direction", "expected \"facets\" or a direction [x, y, z], got " + TomlQuote(text->get()));
    l.direction_W.reset();
    return;
  }
  l.direction_W = ToDirection(r.ctx(), *node, r.Field("direction")).normalized();
}

void GradientStepKey(const Reader& r, OptimizerSpec& o, Dof step) {
  const toml::node* node = r.Take("gradient_step");
  if (!node) return;
  ReadDofTable(r, ToTable(r.ctx(), *node, r.Field("gradient_step")), r.Field("gradient_step"),
               [step](Dof dof) { return NotFreeReason(dof, step); },
               [&](Dof dof, const toml::node& value, const std::string& field) {
                 o.gradient_step[dof] = DofFromFileUnit(dof, ToReal(r.ctx(), value, field, kPositive));
               });
}

constexpr std::string_view kSampleRangeKeys[] = {"min", "max", "samples"};

void ExhaustiveRanges(const Reader& r, SceneSpec& s) {
  const toml::table* table = r.table();
  if (!table) return;
  const Dof step = s.motion.step;
  ReadDofTable(r, *table, "exhaustive", [step](Dof dof) { return NotFreeReason(dof, step); },
               [&](Dof dof, const toml::node& value, const std::string& field) {
                 const toml::table& t = ToTable(r.ctx(), value, field, "a table { min, max, samples }");
                 const Reader range_reader(r.ctx(), &t, field, kSampleRangeKeys, LineOf(t));
                 SampleRange range;
                 range_reader.DofReal("min", range.min, dof, kAnyReal, Need::kRequired);
                 range_reader.DofReal("max", range.max, dof, kAnyReal, Need::kRequired);
                 range_reader.Integer("samples", range.samples, kAtLeastOne, Need::kRequired);
                 const std::string min = FormatTomlFloat(ToFileUnit(dof, range.min));
                 const std::string max = FormatTomlFloat(ToFileUnit(dof, range.max));
                 if (range.max < range.min) range_reader.FailKey("max", "expected max >= min = " + min + ", got " + max);
                 if (range.samples == 1 && range.max != range.min)
                   range_reader.FailKey("samples", "expected samples >= 2 to cover " + min + " .. " + max +
                                                       " (both ends are sampled; 1 sample needs min = max)");
                 s.exhaustive.ranges[dof] = range;
               });
  double nodes = 1;
  std::string sizes;
  for (const auto& [dof, range] : s.exhaustive.ranges) {
    nodes *= range.samples;
    sizes += (sizes.empty() ? "" : " x ") + std::to_string(range.samples);
  }
  if (nodes > kMaxExhaustiveNodes)
    FailAt(r.ctx(), LineOf(*table), "exhaustive",
           "a grid of " + sizes + " = " + FormatDouble(nodes) + " poses per step is more than the cap of " +
               FormatDouble(kMaxExhaustiveNodes) + " poses");
}

namespace {

// ---------------------------------------------------------------------------------------------------
// Bodies.

constexpr std::string_view kBodyKeys[] = {"name", "fixed", "voxel_mm", "shape", "labels", "mesh",
                                          "center_mm", "lattice", "origin"};
constexpr std::string_view kSourceKeys[] = {"shape", "labels", "mesh"};
constexpr std::string_view kShapeKeys[] = {"box", "sphere", "ellipsoid", "track"};
constexpr std::string_view kTrackKeys[] = {"block", "width", "depth", "length"};
constexpr std::string_view kLabelsKeys[] = {"file", "label"};
constexpr std::string_view kMeshKeys[] = {"file", "transform"};
constexpr std::string_view kTransformKeys[] = {"scale", "rotate_deg", "translate_mm", "matrix"};

ShapeSpec ReadShape(const Context& ctx, const toml::node& node, const std::string& field) {
  const toml::table& table = ToTable(ctx, node, field, "a table such as { box = [9, 9, 9] }");
  const Reader r(ctx, &table, field, kShapeKeys, LineOf(table));
  std::vector<std::string_view> given;
  for (const std::string_view key : kShapeKeys)
    if (r.Take(key)) given.push_back(key);
  if (given.empty()) FailAt(ctx, LineOf(table), field, "empty; expected one of box, sphere, ellipsoid or track");
  if (given.size() > 1)
    r.FailKey(given[1], "a shape is one of box, sphere, ellipsoid or track; this one already has " + std::string(given[0]));
  ShapeSpec shape;
  const std::string_view kind = given[0];
  const toml::node& value = *r.Take(kind);
  if (kind == "box") {
    shape.kind = ShapeSpec::Kind::kBox;
    shape.size_vox = ToInt3(ctx, value, r.Field("box"), kAtLeastOne).cast<double>();
  } else if (kind == "sphere") {
    shape.kind = ShapeSpec::Kind::kSphere;
    shape.size_vox.setConstant(ToReal(ctx, value, r.Field("sphere"), kPositive));
  } else if (kind == "ellipsoid") {
    shape.kind = ShapeSpec::Kind::kEllipsoid;
    shape.size_vox = ToVec3(ctx, value, r.Field("ellipsoid"), kPositive);
  } else {
    shape.kind = ShapeSpec::Kind::kTrack;
    const std::string track_field = r.Field("track");
    const toml::table& track =
        ToTable(ctx, value, track_field, "a table { block = [nx, ny, nz], width = w, depth = k, length = L }");
    const Reader t(ctx, &track, track_field, kTrackKeys, LineOf(track));
    const toml::node* block = t.Take("block");
    if (!block) t.FailMissing("block", "3 integers [nx, ny, nz] (voxels)");
    shape.size_vox = ToInt3(ctx, *block, t.Field("block"), kAtLeastOne).cast<double>();
    t.Real("width", shape.track_width_vox, kPositive, Need::kRequired);
    t.Real("depth", shape.track_depth_vox, kPositive, Need::kRequired);
    t.Real("length", shape.track_length_vox, kPositive);  // absent: 0, the whole block
    shape.track_length_vox = shape.size_vox.x();  // default: the groove runs the whole block
    t.Real("length", shape.track_length_vox, kPositive);
    if (shape.track_length_vox > shape.size_vox.x())
      t.FailKey("length", "expected a groove no longer than the block's nx = " + FormatTomlFloat(shape.size_vox.x()) +
                              ", got " + FormatTomlFloat(shape.track_length_vox));
    // The groove must leave side walls and a floor (docs/method.md#synthetic-cases: a cube with a track).
    if (shape.track_width_vox >= shape.size_vox.z())
      t.FailKey("width", "expected a groove narrower than the block's nz = " + FormatTomlFloat(shape.size_vox.z()) +
                             ", got " + FormatTomlFloat(shape.track_width_vox));
    if (shape.track_depth_vox >= shape.size_vox.y())
      t.FailKey("depth", "expected a groove shallower than the block's ny = " + FormatTomlFloat(shape.size_vox.y()) +
                             ", got " + FormatTomlFloat(shape.track_depth_vox));
    if (shape.track_length_vox > shape.size_vox.x())
      t.FailKey("length", "expected a groove no longer than the block's nx = " + FormatTomlFloat(shape.size_vox.x()) +
                              ", got " + FormatTomlFloat(shape.track_length_vox));
  }
  return shape;
}

/// The table's required `file` key, as a path (ToPath); `expected` says what is missing when absent.
fs::path RequiredPath(const Reader& r, std::string_view expected) {
  const toml::node* file = r.Take("file");
  if (!file) r.FailMissing("file", expected);
  return ToPath(r.ctx(), *file, r.Field("file"));
}

LabelsSource ReadLabels(const Context& ctx, const toml::node& node, const std::string& field) {
  const toml::table& table = ToTable(ctx, node, field, "a table { file = \"...\", label = 3 }");
  const Reader r(ctx, &table, field, kLabelsKeys, LineOf(table));
  LabelsSource labels;
  labels.file = RequiredPath(r, "the label map's path (a string)");
  const toml::node* label = r.Take("label");
  if (!label) r.FailMissing("label", "a label value (integer >= 1) or a list of them");
  constexpr IntCheck kLabel{[](long long v) { return v >= 1; }, "a label value (integer >= 1; 0 is the background)"};
  if (const toml::array* list = label->as_array()) {
    if (list->empty()) r.FailKey("label", "expected at least one label value, got an empty array");
    for (size_t i = 0; i < list->size(); ++i) {
      const int value = ToInt(ctx, (*list)[i], IndexField(r.Field("label"), i), kLabel);
      if (std::find(labels.labels.begin(), labels.labels.end(), value) != labels.labels.end())
        FailAt(ctx, LineOf((*list)[i]), IndexField(r.Field("label"), i), "label " + std::to_string(value) + " is listed twice");
      labels.labels.push_back(value);
    }
  } else {
    labels.labels.push_back(ToInt(ctx, *label, r.Field("label"), kLabel));
  }
  return labels;
}

/// p_W = translate + R·(scale·p_file), R = R_z(rz)·R_y(ry)·R_x(rx): rotations about the world's fixed
/// x, then y, then z axes, in degrees.
Eigen::Matrix4d TransformFromParts(double scale, const Eigen::Vector3d& rotate_deg, const Eigen::Vector3d& translate_mm) {
  const Eigen::Vector3d r = rotate_deg * (M_PI / 180.0);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * R;
  m.topRightCorner<3, 1>() = translate_mm;
  return m;
}

Eigen::Matrix4d ReadMatrix(const Context& ctx, const toml::node& node, const std::string& field) {
  const toml::array& rows = ToArray(ctx, node, field, 4, "rows of 4 numbers");
  Eigen::Matrix4d m;
  for (size_t i = 0; i < 4; ++i) {
    const toml::array& row = ToArray(ctx, rows[i], IndexField(field, i), 4, "numbers");
    for (size_t j = 0; j < 4; ++j) m(int(i), int(j)) = ToReal(ctx, row[j], IndexField(IndexField(field, i), j));
  }
  const Eigen::RowVector4d last = m.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > kLastRowTol)
    FailAt(ctx, LineOf(rows[3]), IndexField(field, 3),
         "expected the last row [0, 0, 0, 1], got [" + FormatTomlFloat(last[0]) + ", " + FormatTomlFloat(last[1]) + ", " +
             FormatTomlFloat(last[2]) + ", " + FormatTomlFloat(last[3]) + "]");
  m.row(3) << 0, 0, 0, 1;
  // The upper-left 3×3 must be s·R with s > 0 and R a rotation: AᵀA = s²·I and det A > 0.
  const Eigen::Matrix3d A = m.topLeftCorner<3, 3>();
  const Eigen::Matrix3d AtA = A.transpose() * A;
  const double s2 = AtA.trace() / 3.0;
  const double off = s2 > 0 ? (AtA / s2 - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() : 1.0;
  if (!(s2 > 0) || off > kMatrixTol)
    FailAt(ctx, LineOf(node), field,
         "expected the upper-left 3x3 to be a rotation times a positive scale (AᵀA = s²·I within 1e-6), but AᵀA/s² "
         "differs from I by " + FormatShort(off) + " (a shear or an unequal scale)");
  if (A.determinant() < 0)
    FailAt(ctx, LineOf(node), field,
         "expected the upper-left 3x3 to be a rotation times a positive scale, got a reflection (determinant < 0)");
  return m;
}

MeshSource ReadMesh(const Context& ctx, const toml::node& node, const std::string& field) {
  const toml::table& table = ToTable(ctx, node, field, "a table { file = \"...\", transform = { ... } }");
  const Reader r(ctx, &table, field, kMeshKeys, LineOf(table));
  MeshSource mesh;
  mesh.file = RequiredPath(r, "the mesh's path (a string)");
  const toml::node* transform_node = r.Take("transform");
  if (!transform_node) return mesh;
  const std::string tf_field = r.Field("transform");
  const toml::table& transform = ToTable(ctx, *transform_node, tf_field,
                                         "a table { scale, rotate_deg, translate_mm } or { matrix }");
  const Reader t(ctx, &transform, tf_field, kTransformKeys, LineOf(transform));
  if (const toml::node* matrix = t.Take("matrix")) {
    for (const std::string_view key : {"scale", "rotate_deg", "translate_mm"})
      if (t.Take(key))
        t.FailKey(key, "expected either matrix or scale/rotate_deg/translate_mm, not both (matrix is on line " +
                           std::to_string(LineOf(*matrix)) + ")");
    mesh.file_to_world = ReadMatrix(ctx, *matrix, t.Field("matrix"));
    return mesh;
  }
  double scale = 1.0;
  Eigen::Vector3d rotate_deg = Eigen::Vector3d::Zero(), translate_mm = Eigen::Vector3d::Zero();
  t.Real("scale", scale, kPositive);
  if (const toml::node* n = t.Take("rotate_deg")) rotate_deg = ToVec3(ctx, *n, t.Field("rotate_deg"));
  if (const toml::node* n = t.Take("translate_mm")) translate_mm = ToVec3(ctx, *n, t.Field("translate_mm"));
  mesh.file_to_world = TransformFromParts(scale, rotate_deg, translate_mm);
  return mesh;
}

BodySpec ReadBody(const Context& ctx, const toml::table& table, const std::string& path) {
  const Reader r(ctx, &table, path, kBodyKeys, LineOf(table));
  BodySpec body;
  body.line = LineOf(table);
  r.String("name", body.name, Need::kRequired);
  if (std::optional<std::string> bad = CheckName(body.name)) r.FailKey("name", *bad);
  r.Bool("fixed", body.fixed);
  r.Real("voxel_mm", body.voxel_mm, kPositive, Need::kRequired);

  std::vector<std::string_view> given;
  for (const std::string_view key : kSourceKeys)
    if (r.Take(key)) given.push_back(key);
  if (given.empty()) FailAt(ctx, body.line, path, "no source; expected exactly one of shape, labels or mesh");
  if (given.size() > 1)
    r.FailKey(given[1], "a body has exactly one of shape, labels or mesh; this one already has " + std::string(given[0]) +
                            " (line " + std::to_string(r.Line(given[0])) + ")");
  const std::string_view source = given[0];
  const toml::node& source_node = *r.Take(source);
  if (source == "shape") {
    ShapeSource shape{ReadShape(ctx, source_node, r.Field("shape"))};
    if (const toml::node* n = r.Take("center_mm")) shape.center_mm = ToVec3(ctx, *n, r.Field("center_mm"));
    if (const toml::node* n = r.Take("lattice")) shape.shape.lattice = ToInt3(ctx, *n, r.Field("lattice"), kAtLeastOne);
    // The grid's size, checked before anything is allocated (computed in double: no overflow).
    Eigen::Vector3d n_vox = shape.shape.size_vox;
    if (shape.shape.lattice) n_vox = shape.shape.lattice->cast<double>();
    else n_vox = n_vox.array().ceil();
    if (std::string problem = GridSizeProblem(n_vox.x(), n_vox.y(), n_vox.z(), kMaxBodyVoxels); !problem.empty())
      r.FailKey(shape.shape.lattice ? "lattice" : "shape", problem);
    body.source = shape;
  } else {
    for (const std::string_view key : {"center_mm", "lattice"})
      if (r.Take(key)) r.FailKey(key, "only a shape body takes " + std::string(key) + "; this body's source is " + std::string(source));
    if (source == "labels") body.source = ReadLabels(ctx, source_node, r.Field("labels"));
    else body.source = ReadMesh(ctx, source_node, r.Field("mesh"));
  }

  if (const toml::node* origin = r.Take("origin")) {
    if (body.fixed)
      r.FailKey("origin", "the fixed body takes no origin; origin is the moving body's rotation centre");
    if (const auto* text = origin->as_string()) {
      if (text->get() != "centre_of_mass")
        r.FailKey("origin", "expected \"centre_of_mass\" or [x, y, z] in mm, got " + TomlQuote(text->get()));
    } else if (origin->is_array()) {
      body.origin_mm = ToVec3(ctx, *origin, r.Field("origin"));
    } else {
      r.FailKey("origin", "expected \"centre_of_mass\" or [x, y, z] in mm, got " + DescribeNode(*origin));
    }
  }
  return body;
}

void ReadBodies(const Context& ctx, const Reader& top, SceneSpec& s) {
  const toml::node* node = top.Take("body");
  if (!node) top.FailMissing("body", "two [[body]] tables (one with fixed = true)");
  const toml::array* bodies = node->as_array();
  if (!bodies || !bodies->is_array_of_tables())
    FailAt(ctx, LineOf(*node), "body", "expected [[body]] tables, got " + DescribeNode(*node));
  if (bodies->size() != 2)
    FailAt(ctx, LineOf((*bodies)[bodies->size() > 2 ? 2 : 0]), "body",
         "expected exactly two [[body]] tables (one fixed, one moving), got " + std::to_string(bodies->size()));
  for (size_t i = 0; i < 2; ++i) s.bodies.push_back(ReadBody(ctx, *(*bodies)[i].as_table(), IndexField("body", i)));

  const auto line_of = [&](size_t i, std::string_view key) {
    const toml::node* n = (*bodies)[i].as_table()->get(key);
    return n ? LineOf(*n) : s.bodies[i].line;
  };
  const BodySpec &a = s.bodies[0], &b = s.bodies[1];
  if (a.fixed && b.fixed)
    FailAt(ctx, line_of(1, "fixed"), "body[1].fixed",
         "both bodies have fixed = true; expected exactly one fixed (static) body and one moving body");
  if (!a.fixed && !b.fixed)
    FailAt(ctx, a.line, "body", "no body has fixed = true; expected exactly one fixed (static) body and one moving body");
  if (a.name == b.name) FailAt(ctx, line_of(1, "name"), "body[1].name", TomlQuote(b.name) + " is already body[0]'s name; expected unique names");
  if (a.voxel_mm != b.voxel_mm)
    FailAt(ctx, line_of(1, "voxel_mm"), "body[1].voxel_mm",
         "expected the same voxel_mm as body[0] (" + FormatTomlFloat(a.voxel_mm) + "), got " + FormatTomlFloat(b.voxel_mm) +
             "; both bodies share one voxel size (DESIGN §2)");
}

// ---------------------------------------------------------------------------------------------------
// The whole file.

std::vector<std::string_view> TopKeys() {
  std::vector<std::string_view> keys = {"version", "method", "body"};
  for (const SectionRow<Reader>& row : kSections<Reader>) keys.push_back(row.name);
  return keys;
}

SceneSpec ReadScene(const Context& ctx, const toml::table& root) {
  const std::vector<std::string_view> top_keys = TopKeys();
  Reader top(ctx, &root, "", top_keys, 1);
  SceneSpec s;
  s.file = ctx.file;
  const toml::node* version = top.Take("version");
  if (!version) top.FailMissing("version", "version = 1");
  if (!version->is_integer()) top.FailKey("version", "expected the integer 1, got " + DescribeNode(*version));
  if (version->as_integer()->get() != 1)
    top.FailKey("version", "unsupported version " + std::to_string(version->as_integer()->get()) +
                               "; expected 1 (the only version this jointsynth reads)");
  TopSection(top, s);
  if (ctx.options.method) s.method = *ctx.options.method;
  s.ApplyMethodDefaults();  // before the sections, whose own keys override it
  ReadBodies(ctx, top, s);
  for (const SectionRow<Reader>& row : kSections<Reader>) {
    const toml::node* node = top.Take(row.name);
    const toml::table* table = node ? &ToTable(ctx, *node, std::string(row.name), "a [" + std::string(row.name) + "] table") : nullptr;
    Reader r(ctx, table, std::string(row.name), row.keys, table ? LineOf(*table) : 1);
    row.run(r, s);
  }
  return s;
}

}  // namespace

}  // namespace jointsynth::scene_file

namespace jointsynth {

Expected<SceneSpec> ParseSceneString(std::string_view toml_text, const std::filesystem::path& file_for_messages,
                                     const SceneLoadOptions& options) {
  namespace fs = std::filesystem;
  scene_file::Context ctx;
  ctx.file = file_for_messages.string();
  ctx.options = options;
  std::error_code ec;
  const fs::path folder = file_for_messages.parent_path();
  ctx.base_dir = fs::absolute(folder.empty() ? fs::path(".") : folder, ec).lexically_normal();
  if (ec) return Error{ctx.file, 0, "", "cannot resolve the scene file's folder: " + ec.message()};
  Expected<toml::table> root = ParseStrictToml(toml_text, ctx.file, "invalid TOML: ");
  if (!root) return root.error();
  try {
    return scene_file::ReadScene(ctx, *root);
  } catch (const InputError& e) {
    return e.error();
  }
}

Expected<SceneSpec> LoadSceneFile(const std::filesystem::path& file, const SceneLoadOptions& options) {
  Expected<std::string> text = ReadRegularFile(file, kMaxSceneFileBytes, "scene file");
  if (!text) return text.error();
  return ParseSceneString(*text, file, options);
}

}  // namespace jointsynth
