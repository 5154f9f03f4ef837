#include "sim/run/opensim_export.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numbers>
#include <utility>

#include "sim/run/scene_surfaces.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/format.h"
#include "voxel/support/xml_escape.h"

namespace jointsynth {
namespace {

constexpr double kMetresPerMm = 1e-3;
constexpr double kAnatomicalAxisToleranceDeg = 5.0;

// The SpatialTransform's axes in the joint frames (= the motion frame): the pose DOF each one carries
// and its direction (header). Rotations first, in R_y(roll)·R_z(yaw)·R_x(pitch) order.
struct AxisSpec {
  const char* name;
  Dof dof;
  const char* axis;
};
constexpr AxisSpec kAxes[6] = {
    {"rotation1", Dof::kRoll, "0 1 0"},     {"rotation2", Dof::kYaw, "0 0 1"},  {"rotation3", Dof::kPitch, "1 0 0"},
    {"translation1", Dof::kX, "1 0 0"},     {"translation2", Dof::kY, "0 1 0"}, {"translation3", Dof::kZ, "0 0 1"}};

bool IsXmlName(const std::string& name) {
  if (name.empty()) return false;
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::string Vec(const Eigen::Vector3d& v) {
  return FormatDouble(v.x()) + " " + FormatDouble(v.y()) + " " + FormatDouble(v.z());
}

// A DOF's value in OpenSim's units: radians stay, millimetres become metres.
double OpenSimValue(Dof dof, double internal) { return IsAngular(dof) ? internal : internal * kMetresPerMm; }

struct CoordinateName {
  std::string name;     // without the joint prefix
  std::string comment;  // which anatomical direction the positive axis points, or why none
};

CoordinateName NameCoordinate(const Scene& scene) {
  const Dof step = scene.spec.motion.step;
  const Eigen::Vector3d axis = DofAxis_W(scene.R_WN, step).normalized();
  const AnatomicalFrame& a = scene.spec.anatomy;
  struct Candidate {
    const char* rotation;
    const char* translation;
    const char* direction;
    Eigen::Vector3d d;
  };
  const Candidate candidates[3] = {{"inversion_eversion", "anterior_posterior", "anterior", a.anterior_W.normalized()},
                                   {"internal_external", "superior_inferior", "superior", a.superior_W.normalized()},
                                   {"dorsi_plantar", "medial_lateral", "medial", a.medial_W.normalized()}};
  const double cos_tol = std::cos(kAnatomicalAxisToleranceDeg * std::numbers::pi / 180.0);
  const std::string axis_name = std::string(DofName(step));
  for (const Candidate& c : candidates) {
    const double dot = axis.dot(c.d);
    if (std::abs(dot) >= cos_tol) {
      const std::string sense = dot > 0 ? "+" : "-";
      return {IsAngular(step) ? c.rotation : c.translation,
              "positive " + axis_name + " turns (moves) about (along) the motion frame's +axis, which points " +
                  sense + c.direction + " (within " + FormatDouble(kAnatomicalAxisToleranceDeg) + " deg)"};
    }
  }
  return {axis_name, "the stepped axis is more than " + FormatDouble(kAnatomicalAxisToleranceDeg) +
                         " deg from every [anatomy] axis: named by its DOF"};
}

// An indenting text builder for the XML (tabs, as OpenSim writes its files).
class Xml {
 public:
  explicit Xml(int depth = 0) : depth_(depth) {}
  Xml& Open(const std::string& tag, const std::string& name = "") {
    Line("<" + tag + (name.empty() ? "" : " name=\"" + XmlEscape(name) + "\"") + ">");
    ++depth_;
    return *this;
  }
  Xml& Close(const std::string& tag) {
    --depth_;
    return Line("</" + tag + ">");
  }
  Xml& Leaf(const std::string& tag, const std::string& text) {
    return Line(text.empty() ? "<" + tag + " />" : "<" + tag + ">" + XmlEscape(text) + "</" + tag + ">");
  }
  Xml& Comment(const std::string& text) { return Line("<!--" + text + "-->"); }
  Xml& Line(const std::string& text) {
    text_.append(static_cast<size_t>(depth_), '\t').append(text).append("\n");
    return *this;
  }
  Xml& Raw(const std::string& text) {
    text_ += text;
    return *this;
  }
  const std::string& text() const { return text_; }
  int depth() const { return depth_; }

 private:
  int depth_;
  std::string text_;
};

void OffsetFrame(Xml& x, const std::string& name, const std::string& parent_path, const Eigen::Vector3d& translation_m,
                 const Eigen::Vector3d& orientation_rad) {
  x.Open("PhysicalOffsetFrame", name)
      .Leaf("socket_parent", parent_path)
      .Leaf("translation", Vec(translation_m))
      .Leaf("orientation", Vec(orientation_rad))
      .Close("PhysicalOffsetFrame");
}

struct Knots {
  std::vector<double> q;                 // coordinate values, ascending
  std::vector<std::array<double, 6>> v;  // per knot: each pose DOF in OpenSim units
};

std::string CustomJointXml(const Scene& scene, const Knots& knots, const std::string& joint, const std::string& coordinate,
                           const std::string& coordinate_comment, const std::string& fixed, const std::string& moving,
                           int depth) {
  const Dof step = scene.spec.motion.step;
  const Eigen::Vector3d c_m = scene.origin_W_mm * kMetresPerMm;
  const Eigen::Vector3d orientation = BodyFixedXyzAngles(scene.R_WN);
  const double q_lo = knots.q.front(), q_hi = knots.q.back();
  // The scanned pose (stepped value 0) when the path covers it, else the nearer end.
  const double q_default = std::clamp(0.0, q_lo, q_hi);
  Xml x(depth);
  x.Comment(std::string(" jointsynth: the synthesised path of ") + scene.spec.file.filename().string() + " (" +
            std::to_string(knots.q.size()) + " feasible steps). Parent frame on " + fixed + ", child frame on " +
            moving + ": both at the moving body's rotation origin with the motion frame's axes (x horizontal, "
            "y vertical, z depth). Rotations R_y(roll) R_z(yaw) R_x(pitch), then the translation, in the "
            "parent frame; metres and radians. ");
  x.Open("CustomJoint", joint);
  x.Leaf("socket_parent_frame", fixed + "_offset").Leaf("socket_child_frame", moving + "_offset");
  x.Open("coordinates").Comment(" " + coordinate_comment + " ").Open("Coordinate", coordinate);
  x.Leaf("default_value", FormatDouble(q_default))
      .Leaf("default_speed_value", "0")
      .Leaf("range", FormatDouble(q_lo) + " " + FormatDouble(q_hi))
      .Leaf("clamped", "true")
      .Leaf("locked", "false")
      .Leaf("prescribed_function", "")
      .Leaf("prescribed", "false")
      .Leaf("is_free_to_satisfy_constraints", "false");
  x.Close("Coordinate").Close("coordinates");
  x.Open("frames");
  OffsetFrame(x, fixed + "_offset", "/bodyset/" + fixed, c_m, orientation);
  OffsetFrame(x, moving + "_offset", "/bodyset/" + moving, c_m, orientation);
  x.Close("frames");
  x.Open("SpatialTransform");
  for (const AxisSpec& a : kAxes) {
    x.Open("TransformAxis", a.name);
    const int d = static_cast<int>(a.dof);
    if (a.dof == step) {
      x.Leaf("coordinates", coordinate).Leaf("axis", a.axis);
      x.Open("LinearFunction", "function").Leaf("coefficients", "1 0").Close("LinearFunction");
    } else {
      std::string xs, ys;
      bool constant = true;
      for (size_t k = 0; k < knots.q.size(); ++k) {
        // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on `const char* + std::string&&`.
        if (k) {
          xs += ' ';
          ys += ' ';
        }
        xs += FormatDouble(knots.q[k]);
        ys += FormatDouble(knots.v[k][d]);
        constant = constant && knots.v[k][d] == knots.v[0][d];
      }
      if (constant) {
        x.Leaf("coordinates", "").Leaf("axis", a.axis);
        x.Open("Constant", "function").Leaf("value", FormatDouble(knots.v[0][d])).Close("Constant");
      } else {
        x.Leaf("coordinates", coordinate).Leaf("axis", a.axis);
        std::string comment(" ");  // a std::string on the left: see above
        comment.append(DofName(a.dof)).append(IsAngular(a.dof) ? " (rad)" : " (m)");
        x.Comment(comment + " as a function of " + coordinate + " ");
        x.Open("SimmSpline", "function").Leaf("x", xs).Leaf("y", ys).Close("SimmSpline");
      }
    }
    x.Close("TransformAxis");
  }
  x.Close("SpatialTransform");
  x.Close("CustomJoint");
  return x.text();
}

void BodyXml(Xml& x, const std::string& name, const OpenSimMassProperties& mass, const std::string& mesh_file) {
  x.Open("Body", name);
  x.Open("attached_geometry").Open("Mesh", name + "_geometry");
  x.Leaf("socket_frame", "..").Leaf("scale_factors", "0.001 0.001 0.001").Leaf("mesh_file", mesh_file);
  x.Close("Mesh").Close("attached_geometry");
  std::string inertia;
  for (int i = 0; i < 6; ++i) {
    if (i) inertia += ' ';
    inertia += FormatDouble(mass.inertia_kg_m2[i]);
  }
  x.Leaf("mass", FormatDouble(mass.mass_kg)).Leaf("mass_center", Vec(mass.mass_center_m)).Leaf("inertia", inertia);
  x.Close("Body");
}

}  // namespace

OpenSimMassProperties VoxelMassProperties(const VoxelGrid& grid, double density_kg_m3) {
  const Eigen::Vector3i& n = grid.dims();
  const std::vector<uint8_t>& occupancy = grid.occupancy();
  int64_t voxels = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        if (occupancy[grid.LinearIndex(i, j, k)]) {
          ++voxels;
          sum += grid.VoxelCentre_G_mm(Eigen::Vector3i(i, j, k));
        }
  OpenSimMassProperties out;
  if (voxels == 0) return out;
  const Eigen::Vector3d mean_G = sum / static_cast<double>(voxels);
  Eigen::Matrix3d second_G = Eigen::Matrix3d::Zero();  // Σ d dᵀ about the centroid, mm²
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        if (occupancy[grid.LinearIndex(i, j, k)]) {
          const Eigen::Vector3d d = grid.VoxelCentre_G_mm(Eigen::Vector3i(i, j, k)) - mean_G;
          second_G += d * d.transpose();
        }
  const double h = grid.voxel_mm();
  const double voxel_m3 = std::pow(h * kMetresPerMm, 3);
  const double voxel_kg = density_kg_m3 * voxel_m3;
  out.mass_kg = voxel_kg * static_cast<double>(voxels);
  const Eigen::Matrix3d R = grid.X_WG().linear();
  const Eigen::Matrix3d second_W_m2 = R * second_G * R.transpose() * (kMetresPerMm * kMetresPerMm);
  // Point masses at the voxel centres, plus each voxel's own inertia as a cube: m·h²/6 about any axis.
  const Eigen::Matrix3d I = voxel_kg * (second_W_m2.trace() * Eigen::Matrix3d::Identity() - second_W_m2) +
                            out.mass_kg * std::pow(h * kMetresPerMm, 2) / 6.0 * Eigen::Matrix3d::Identity();
  out.inertia_kg_m2 << I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2);
  out.mass_center_m = grid.X_WG() * mean_G * kMetresPerMm;
  return out;
}

Eigen::Vector3d BodyFixedXyzAngles(const Eigen::Matrix3d& R) {
  // R_x(a)·R_y(b)·R_z(c) has R(0,2) = sin b, R(1,2) = −sin a cos b, R(2,2) = cos a cos b,
  // R(0,1) = −cos b sin c, R(0,0) = cos b cos c.
  const double sb = std::clamp(R(0, 2), -1.0, 1.0);
  const double b = std::asin(sb);
  if (std::abs(sb) > 1 - 1e-12) {  // gimbal lock: c = 0, a from the lower-left block
    return {std::atan2(R(2, 1), R(1, 1)), b, 0.0};
  }
  return {std::atan2(-R(1, 2), R(2, 2)), b, std::atan2(-R(0, 1), R(0, 0))};
}

Expected<OpenSimExport> MakeOpenSimExport(const Scene& scene, const std::vector<StepRecord>& steps,
                                          const OpenSimExportOptions& options) {
  if (!IsXmlName(options.model_name))
    return Error{"", 0, "model_name", "expected letters, digits, '_' or '-', got '" + options.model_name + "'"};
  if (!IsXmlName(options.joint_name))
    return Error{"", 0, "joint_name", "expected letters, digits, '_' or '-', got '" + options.joint_name + "'"};
  if (!(options.density_kg_m3 > 0) || !std::isfinite(options.density_kg_m3))
    return Error{"", 0, "density_kg_m3", "expected a density > 0 kg/m3, got " + FormatDouble(options.density_kg_m3)};
  const Dof step = scene.spec.motion.step;
  // Each feasible step's coordinate value is its stepped value as the run's files write it (−7.5°, not
  // −7.499999999999999°; 0, not 1.4e-17) in OpenSim's units; `file_values` keeps it in mm or degrees.
  const MotionSpec& motion = scene.spec.motion;
  std::vector<std::pair<double, std::array<double, 6>>> rows;
  std::vector<double> file_values;
  for (const StepRecord& s : steps) {
    if (!s.measures.feasible) continue;
    std::array<double, 6> v;
    for (int d = 0; d < kNumDofs; ++d) v[d] = OpenSimValue(Dof(d), s.measures.pose[d]);
    file_values.push_back(motion.StepValueInFileUnit(s.step_value));
    rows.emplace_back(OpenSimValue(step, DofFromFileUnit(step, file_values.back())), v);
  }
  if (rows.size() < 2)
    return Error{"", 0, "steps", "the run has " + std::to_string(rows.size()) +
                                     " feasible steps; a spline needs at least two"};
  std::vector<std::pair<double, std::array<double, 6>>> ascending = rows;
  std::sort(ascending.begin(), ascending.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  Knots knots;
  for (const auto& [q, v] : ascending) {
    if (!knots.q.empty() && q <= knots.q.back())
      return Error{"", 0, "steps", "two feasible steps share the stepped value " + FormatDouble(q)};
    knots.q.push_back(q);
    knots.v.push_back(v);
  }

  OpenSimExport out;
  // The bodies' component names are their mesh files' stems (sim/run/scene_surfaces.h).
  const std::array<std::string, 2> files = SceneSurfaceNames(scene);
  const std::string fixed = files[0].substr(0, files[0].size() - 4), moving = files[1].substr(0, files[1].size() - 4);
  const CoordinateName name = NameCoordinate(scene);
  out.coordinate = options.joint_name + "_" + name.name;
  out.rotational = IsAngular(step);
  out.knots = static_cast<int>(knots.q.size());
  out.joint_xml = CustomJointXml(scene, knots, options.joint_name, out.coordinate, name.comment, fixed, moving, 0);

  const OpenSimMassProperties fixed_mass = VoxelMassProperties(scene.fixed.grid(), options.density_kg_m3);
  const OpenSimMassProperties moving_mass = VoxelMassProperties(scene.moving.grid(), options.density_kg_m3);
  Xml x;
  x.Line("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>");
  x.Open("OpenSimDocument Version=\"40000\"");
  x.Open("Model", options.model_name);
  x.Open("Ground", "ground").Close("Ground");
  x.Leaf("gravity", "0 -9.80665 0");
  x.Leaf("credits",
         std::string("jointsynth " JOINTSYNTH_VERSION ": synthesised from ") + scene.spec.file.filename().string());
  x.Leaf("publications", "");
  x.Leaf("length_units", "meters").Leaf("force_units", "N");
  x.Comment(" Both bodies' frames are the scene's world frame in metres (the moving body's at its scanned "
            "placement); masses from the voxels at " + FormatDouble(options.density_kg_m3) + " kg/m3. ");
  x.Open("BodySet", "bodyset").Open("objects");
  BodyXml(x, fixed, fixed_mass, files[0]);
  BodyXml(x, moving, moving_mass, files[1]);
  x.Close("objects").Leaf("groups", "").Close("BodySet");
  x.Open("JointSet", "jointset").Open("objects");
  x.Open("WeldJoint", "ground_" + fixed);
  x.Leaf("socket_parent_frame", "ground_offset").Leaf("socket_child_frame", fixed + "_offset");
  x.Open("frames");
  OffsetFrame(x, "ground_offset", "/ground", Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  OffsetFrame(x, fixed + "_offset", "/bodyset/" + fixed, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  x.Close("frames").Close("WeldJoint");
  x.Raw(CustomJointXml(scene, knots, options.joint_name, out.coordinate, name.comment, fixed, moving, x.depth()));
  x.Close("objects").Leaf("groups", "").Close("JointSet");
  x.Close("Model");
  x.Close("OpenSimDocument");
  out.model_xml = x.text();

  // The motion: the feasible steps in run order, a second apart.
  std::string mot = options.model_name + "_" + out.coordinate + "\nversion=1\nnRows=" + std::to_string(rows.size()) +
                    "\nnColumns=2\ninDegrees=" + (out.rotational ? "yes" : "no") + "\nendheader\ntime\t" +
                    out.coordinate + "\n";
  for (size_t k = 0; k < rows.size(); ++k) {
    // A rotation in degrees (inDegrees=yes), a translation in metres.
    const double value = out.rotational ? file_values[k] : rows[k].first;
    mot += FormatDouble(static_cast<double>(k)) + "\t" + FormatDouble(value) + "\n";
  }
  out.motion_mot = mot;
  return out;
}

Expected<std::vector<std::filesystem::path>> WriteOpenSimExport(const std::filesystem::path& dir, const Scene& scene,
                                                                const std::vector<StepRecord>& steps,
                                                                const OpenSimExportOptions& options) {
  Expected<OpenSimExport> made = MakeOpenSimExport(scene, steps, options);
  if (!made.ok()) return made.error();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{dir.string(), 0, "", "cannot create the folder: " + ec.message()};
  std::vector<std::filesystem::path> files;
  const std::pair<const char*, const std::string*> texts[] = {
      {"model.osim", &made->model_xml}, {"custom_joint.xml", &made->joint_xml}, {"motion.mot", &made->motion_mot}};
  for (const auto& [name, text] : texts) {
    Expected<bool> ok = WriteFileAtomic(dir / name, *text);
    if (!ok.ok()) return ok.error();
    files.push_back(dir / name);
  }
  // The display surfaces at the scanned placement, in world mm (the model scales them to metres).
  Expected<std::array<std::filesystem::path, 2>> meshes = WriteSceneSurfacesStl(dir, scene);
  if (!meshes.ok()) return meshes.error();
  files.insert(files.end(), meshes->begin(), meshes->end());
  return files;
}

}  // namespace jointsynth
