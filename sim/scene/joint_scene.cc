#include "sim/scene/joint_scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include <Eigen/Eigenvalues>

#include "sim/scene/congruence_bodies.h"
#include "sim/scene/scene_file.h"
#include "voxel/support/parallel.h"
#include "voxel/toml/toml_values.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kDataVariable = "${JOINTSYNTH_DATA}";
constexpr double kDefaultFromDeg = -12, kDefaultToDeg = 12, kDefaultByDeg = 1;
constexpr double kFreeTranslationMm = 0.1, kFreeRotationDeg = 0.5;  // the thesis's small non-zero start
constexpr double kMinProjectedLongAxis = 0.1045;  // sin 6°: a long axis nearer superior cannot define anterior
constexpr long long kMaxSteps = 100000;

double Deg(double rad) { return rad * 180.0 / M_PI; }
double Rad(double deg) { return deg * M_PI / 180.0; }

std::string Format(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

/// "(a, b, c)" with `format` per component.
std::string FormatVec(const Eigen::Vector3d& v, const char* format = "%.2f") {
  return "(" + Format(format, v.x()) + ", " + Format(format, v.y()) + ", " + Format(format, v.z()) + ")";
}

/// Shortest %g text (for the command line): 0.5, -12, 1e-05.
std::string Short(double v) {
  const double clean = std::abs(v) < 1e-12 ? 0.0 : v;
  return Format("%.10g", clean);
}

/// Components rounded to 7 decimals: the printed directions stay orthogonal within 2e-7.
Eigen::Vector3d Round7(const Eigen::Vector3d& v) {
  Eigen::Vector3d r;
  for (int i = 0; i < 3; ++i) {
    r[i] = std::round(v[i] * 1e7) / 1e7;
    if (r[i] == 0) r[i] = 0;  // no −0
  }
  return r;
}

/// 3 significant digits.
double Round3(double v) { return std::strtod(Format("%.3g", v).c_str(), nullptr); }

std::string DofArg(Dof dof, double internal) { return Short(DofToFileUnit(dof, internal)); }

std::string ShellQuote(const std::string& s) {
  // Control characters (a newline in a path or name) in bash's $'...' quoting, escaped.
  if (std::any_of(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
    std::string out = "$'";
    for (const char c : s) {
      if (c == '\'' || c == '\\') {
        out += '\\';
        out += c;
      } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
        out += buf;
      } else {
        out += c;
      }
    }
    return out + "'";
  }
  if (s.find_first_of(" $'\"\\*?;&|<>()`") == std::string::npos) return s;
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string PortablePathText(const fs::path& file, const std::optional<fs::path>& data_dir) {
  return data_dir ? PortableScenePath(file, *data_dir) : file.string();
}

std::string BoneText(const BoneInput& bone, const std::optional<fs::path>& data_dir) {
  std::string text = PortablePathText(bone.file, data_dir);
  for (size_t i = 0; i < bone.labels.size(); ++i) text.append(i ? "," : ":").append(std::to_string(bone.labels[i]));
  return text;
}

Error OptionError(const std::string& flag, std::string message) { return Error{"", 0, flag, std::move(message)}; }

/// `text` as a message shows it: whole up to 80 characters, else its first 60 and its length (a
/// 309-digit label or a pasted path is not echoed back whole).
std::string ShownValue(const std::string& text) {
  if (text.size() <= 80) return text;
  return text.substr(0, 60) + "… (" + std::to_string(text.size()) + " characters)";
}

/// Whether `path` names a volume the label-map reader takes (NIfTI, NRRD, MetaImage), by its extension.
bool IsVolumePath(const std::string& path) {
  std::string lower = path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  for (std::string_view ext : {".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd"})
    if (lower.size() > ext.size() && lower.ends_with(ext)) return true;
  return false;
}

/// A body-builder error (field "body[i]....", message with the file's own error) as one naming the flag.
Error BoneError(const Error& e, const JointSceneOptions& options) {
  const bool fixed = e.field.rfind("body[0]", 0) == 0;
  const BoneInput& bone = fixed ? options.fixed : options.moving;
  std::string message = e.message;
  if (e.field.ends_with(".source")) message = bone.file.string() + ": " + message;
  return OptionError(fixed ? "--fixed" : "--moving", message);
}

BodySpec MakeBody(const BoneInput& bone, const std::string& name, bool fixed, double voxel_mm) {
  BodySpec body;
  body.name = name;
  body.fixed = fixed;
  body.voxel_mm = voxel_mm;
  if (bone.labels.empty()) {
    body.source = MeshSource{bone.file, Eigen::Matrix4d::Identity()};
  } else {
    body.source = LabelsSource{bone.file, bone.labels};
  }
  return body;
}

}  // namespace

Expected<BoneInput> ParseBoneArgument(const std::string& text, const std::string& flag,
                                      const std::optional<fs::path>& data_dir) {
  if (text.empty()) return OptionError(flag, "expected a mesh file or FILE:LABEL, got an empty string");
  BoneInput bone;
  std::string path = text;
  const size_t colon = text.rfind(':');
  const std::string after = colon == std::string::npos ? "" : text.substr(colon + 1);
  if (colon != std::string::npos && colon > 0 && !after.empty() &&
      after.find_first_not_of("0123456789,") == std::string::npos) {
    path = text.substr(0, colon);
    size_t start = 0;
    while (start <= after.size()) {
      const size_t end = std::min(after.find(',', start), after.size());
      const std::string item = after.substr(start, end - start);
      const long value = item.empty() || item.size() > 6 ? -1 : std::strtol(item.c_str(), nullptr, 10);
      if (value < 1 || value > 65535)
        return OptionError(flag, "expected label values from 1 to 65535 after ':' in '" + ShownValue(text) + "', got '" +
                                     ShownValue(item) + "'");
      if (std::find(bone.labels.begin(), bone.labels.end(), int(value)) != bone.labels.end())
        return OptionError(flag, "label " + item + " is listed twice in '" + ShownValue(text) + "'");
      bone.labels.push_back(static_cast<int>(value));
      start = end + 1;
    }
  } else if (colon != std::string::npos && IsVolumePath(text.substr(0, colon))) {
    // A label map whose list is not labels ("map.nii.gz:talus", "map.nii.gz:", "map.nii.gz:-1"):
    // named as such, not read as a mesh with the extension ".gz:talus".
    return OptionError(flag, "expected label values from 1 to 65535 after ':' in '" + ShownValue(text) + "', got " +
                                 (after.empty() ? std::string("nothing") : "'" + ShownValue(after) + "'"));
  } else if (IsVolumePath(text)) {
    return OptionError(flag, "'" + ShownValue(text) + "' is a volume; a label map needs the bone's labels: FILE:LABEL[,LABEL] (e.g. '" +
                                 ShownValue(text) + ":3')");
  }
  if (path.starts_with(kDataVariable)) {
    fs::path data;
    if (data_dir) {
      data = *data_dir;
    } else if (const char* env = std::getenv("JOINTSYNTH_DATA"); env && *env) {
      data = env;
    } else {
      return OptionError(flag, "'" + text + "' uses ${JOINTSYNTH_DATA}, which is not set; pass --data DIR or set JOINTSYNTH_DATA");
    }
    std::string rest = path.substr(kDataVariable.size());
    while (!rest.empty() && rest.front() == '/') rest.erase(0, 1);
    bone.file = data / rest;
  } else {
    bone.file = path;
  }
  std::error_code ec;
  bone.file = fs::absolute(bone.file, ec).lexically_normal();
  if (ec) return OptionError(flag, "cannot resolve '" + text + "': " + ec.message());
  return bone;
}

BodyMoments VoxelMoments(const VoxelGrid& grid) {
  const Eigen::Vector3i& n = grid.dims();
  const std::vector<uint8_t>& occupancy = grid.occupancy();
  BodyMoments m;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        if (occupancy[grid.LinearIndex(i, j, k)]) {
          ++m.voxels;
          sum += grid.VoxelCentre_G_mm(Eigen::Vector3i(i, j, k));
        }
  JOINTSYNTH_DEMAND(m.voxels > 0);
  const Eigen::Vector3d mean_G = sum / static_cast<double>(m.voxels);
  Eigen::Matrix3d cov_G = Eigen::Matrix3d::Zero();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        if (occupancy[grid.LinearIndex(i, j, k)]) {
          const Eigen::Vector3d d = grid.VoxelCentre_G_mm(Eigen::Vector3i(i, j, k)) - mean_G;
          cov_G += d * d.transpose();
        }
  cov_G /= static_cast<double>(m.voxels);
  const Eigen::Matrix3d R = grid.X_WG().linear();
  const Eigen::Matrix3d cov_W = R * cov_G * R.transpose();
  m.centroid_W_mm = grid.X_WG() * mean_G;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov_W);
  for (int c = 0; c < 3; ++c) {  // eigenvalues ascend: largest first here
    Eigen::Vector3d axis = eig.eigenvectors().col(2 - c);
    Eigen::Index largest = 0;
    axis.cwiseAbs().maxCoeff(&largest);
    if (axis[largest] < 0) axis = -axis;  // a fixed sign, for printing
    m.axes_W.col(c) = axis;
    m.sd_mm[c] = std::sqrt(std::max(0.0, eig.eigenvalues()[2 - c]));
  }
  return m;
}

Expected<JointAxes> DeriveJointAxes(const BodyMoments& fixed, const BodyMoments& moving,
                                    const Eigen::Vector3d& superior, FootSide side, FrameChoice frame) {
  if (!superior.allFinite() || !(superior.norm() > 0))
    return OptionError("--superior", "expected a non-zero direction x,y,z");
  JointAxes a;
  const Eigen::Vector3d S = superior.normalized();
  a.moving_minus_fixed_mm = moving.centroid_W_mm - fixed.centroid_W_mm;
  const Eigen::Vector3d axis = fixed.axes_W.col(0);
  const Eigen::Vector3d projected = axis - axis.dot(S) * S;
  if (projected.norm() < kMinProjectedLongAxis)
    return OptionError("--fixed", "the bone's long axis " + FormatVec(axis, "%.3f") +
                                      " lies within 6 degrees of superior; it cannot define anterior (check --superior)");
  Eigen::Vector3d A = projected.normalized();
  const double along = a.moving_minus_fixed_mm.dot(A);
  if (std::abs(along) < 0.01 * fixed.sd_mm[0])
    return OptionError("--moving", "the moving bone's centroid lies neither anterior nor posterior of the fixed bone's "
                                   "along its long axis (offset " + Format("%.3g", along) + " mm); anterior cannot be signed");
  if (along < 0) A = -A;
  a.long_axis_W = axis.dot(A) < 0 ? Eigen::Vector3d(-axis) : axis;
  a.long_axis_sd_mm = fixed.sd_mm[0];
  a.long_axis_pitch_deg = Deg(std::asin(std::clamp(a.long_axis_W.dot(S), -1.0, 1.0)));
  const Eigen::Vector3d M = side == FootSide::kRight ? S.cross(A) : A.cross(S);
  a.anatomy = AnatomicalFrame{S, A, M.normalized()};
  a.frame.vertical = S;
  if (frame == FrameChoice::kAnatomy) {
    a.frame.horizontal = a.anatomy.medial_W;
  } else {
    int best = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(M[i]) > std::abs(M[best]) + 1e-12) best = i;
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(best);
    a.frame.horizontal = (e - e.dot(S) * S).normalized();
  }
  return a;
}

std::string JointSceneCommand(const JointSceneOptions& o) {
  std::string cmd = "jointsynth joint-scene --fixed " + ShellQuote(BoneText(o.fixed, o.data_dir)) + " --moving " +
                    ShellQuote(BoneText(o.moving, o.data_dir)) + " --side " +
                    (o.side == FootSide::kRight ? "right" : "left");
  if (o.superior != Eigen::Vector3d::UnitZ())
    cmd += " --superior " + Short(o.superior.x()) + "," + Short(o.superior.y()) + "," + Short(o.superior.z());
  if (o.step != Dof::kYaw) cmd += " --step " + std::string(DofName(o.step));
  if (o.from) cmd += " --from " + DofArg(o.step, *o.from);
  if (o.to) cmd += " --to " + DofArg(o.step, *o.to);
  if (o.by) cmd += " --by " + DofArg(o.step, *o.by);
  if (o.voxel_mm != 0.5) cmd += " --voxel-mm " + Short(o.voxel_mm);
  if (o.frame != FrameChoice::kScanner) cmd += " --frame anatomy";
  if (o.method != Method::kRobust) cmd += " --method thesis";
  if (o.method == Method::kRobust && o.criterion != Criterion::kCongruence) cmd += " --criterion hamilton";
  if (o.fixed_name != "calcaneus") cmd += " --fixed-name " + ShellQuote(o.fixed_name);
  if (o.moving_name != "talus") cmd += " --moving-name " + ShellQuote(o.moving_name);
  return cmd + " --out " + ShellQuote(o.out_name);
}

namespace {

/// The [motion] table: --step over --from/--to/--by (a rotation has a default range), Hamilton's
/// criterion, the free DOFs started a little off zero.
Expected<MotionSpec> JointMotion(const JointSceneOptions& o) {
  MotionSpec motion;
  motion.step = o.step;
  if (!IsAngular(o.step) && !(o.from && o.to && o.by))
    return OptionError("--step", "a translation step has no default range; give --from, --to and --by in mm");
  motion.from = o.from.value_or(Rad(kDefaultFromDeg));
  motion.to = o.to.value_or(Rad(kDefaultToDeg));
  motion.by = o.by.value_or(Rad(kDefaultByDeg));
  for (const double v : {motion.from, motion.to, motion.by})
    if (!std::isfinite(v)) return OptionError("--from", "expected finite --from, --to and --by");
  if (motion.by == 0) return OptionError("--by", "expected a non-zero step");
  if (motion.to != motion.from && ((motion.to > motion.from) != (motion.by > 0)))
    return OptionError("--by", "by = " + DofArg(o.step, motion.by) + " steps away from --to " + DofArg(o.step, motion.to) +
                                   " (--from " + DofArg(o.step, motion.from) + ")");
  if ((motion.to - motion.from) / motion.by > double(kMaxSteps))
    return OptionError("--by", "the range makes more than " + std::to_string(kMaxSteps) + " steps");
  if (o.criterion == Criterion::kCongruence && o.method == Method::kThesis)
    return OptionError("--criterion", "congruence is not part of the thesis's method; use --method robust or --criterion hamilton");
  if (o.criterion == Criterion::kContactArea) return OptionError("--criterion", "expected congruence or hamilton");
  motion.criterion = o.criterion;
  for (int d = 0; d < kNumDofs; ++d) {
    const Dof dof = Dof(d);
    if (dof == Dof::kY || dof == o.step) continue;
    motion.initial[d] = IsAngular(dof) ? Rad(kFreeRotationDeg) : kFreeTranslationMm;
  }
  return motion;
}

/// The file's layout: the keys joint-scene sets, each with a comment saying how it was obtained.
ScenePrintOptions JointScenePrint(const JointSceneOptions& o, const JointScene& out) {
  const bool congruence = o.criterion == Criterion::kCongruence;
  const bool right = o.side == FootSide::kRight;
  const bool anatomy_frame = o.frame == FrameChoice::kAnatomy;
  const JointAxes& ax = out.axes;
  const auto body_comment = [&](const BodyMoments& m, const BoneInput& bone, const char* role) {
    return std::string(role) + ": " + (bone.labels.empty() ? "mesh" : "label map") + ", " + std::to_string(m.voxels) +
           " voxels = " + Format("%.0f", m.voxels * std::pow(o.voxel_mm, 3)) + " mm³ at voxel_mm, centroid " +
           FormatVec(m.centroid_W_mm) + " mm.";
  };
  ScenePrintOptions print;
  print.data_dir = o.data_dir;
  print.header = {
      "Made by jointsynth joint-scene from the two bones alone (remake it rather than edit it):",
      "  " + JointSceneCommand(o),
      "Each derived value says how it was obtained; the rules are in scenes/real/README.md",
      "(\"How the scenes are made\"). Keys not written take their defaults (scenes/README.md).",
  };
  print.keys = {"version", "method", "body.name", "body.fixed", "body.voxel_mm", "body.mesh.file", "body.labels",
                "body.origin", "frame", "anatomy", "motion.step", "motion.from", "motion.to", "motion.by",
                "motion.criterion", "motion.initial"};
  if (congruence)
    print.keys.insert(print.keys.end(), {"congruence.layer", "congruence.joint_space_max_mm", "load.load_mm3", "load.direction", "load.lateral_stiffness"});
  else
    print.keys.push_back("contact_volume.v0_mm3");
  std::map<std::string, std::string>& c = print.comments;
  c["method"] = congruence ? "--method" : "--method; V0 below is measured with this method's volume model";
  c["body[0]"] = body_comment(out.fixed_moments, o.fixed, "The fixed bone");
  c["body[1]"] = body_comment(out.moving_moments, o.moving, "The moving bone");
  c["body[1].origin"] = "its voxels' centroid: the rotation centre";
  c["frame"] = anatomy_frame
                   ? std::string("--frame anatomy: horizontal = medial, so depth = horizontal × vertical = ") +
                         (right ? "anterior" : "posterior") +
                         "\nand yaw turns about the calcaneal anterior axis, with the same anatomical sense on both sides."
                   : std::string("--frame scanner (the default): horizontal = the scanner axis nearest medial, so yaw turns about\n"
                                 "depth = horizontal × vertical, the scanner axis nearest anterior-posterior.");
  c["frame.vertical"] = congruence ? "= superior: the translation the load solve replaces (it moves the talus along the load)"
                                   : "= superior: the V0 search presses along -vertical";
  c["frame.horizontal"] = anatomy_frame ? "= medial" : "the scanner axis nearest medial, made ⊥ vertical";
  c["anatomy.superior"] = o.superior == Eigen::Vector3d::UnitZ() ? "--superior (default: the scanner's +z)"
                                                                 : "--superior, normalised";
  c["anatomy.anterior"] = "the " + o.fixed_name + "'s long axis (1st principal, sd " + Format("%.1f", ax.long_axis_sd_mm) +
                          " mm) " + FormatVec(ax.long_axis_W, "%.3f") + " ⊥ superior (pitch " +
                          Format("%.1f", ax.long_axis_pitch_deg) + "° removed), towards the " + o.moving_name +
                          " (centroid offset " + FormatVec(ax.moving_minus_fixed_mm, "%.1f") + " mm)";
  c["anatomy.medial"] = right ? "superior × anterior (--side right)" : "anterior × superior (--side left)";
  c["motion.step"] = o.step == Dof::kYaw ? "yaw (inversion/eversion): the DOF walking moves most" : "--step";
  c["motion.by"] = o.from || o.to || o.by ? "--from/--to/--by" : "the default range, -12 … 12° by 1°";
  c["motion.initial"] = "0.1 mm per free translation, 0.5° per free rotation (thesis: a small non-zero start)";
  if (congruence) {
    const Eigen::Vector3d& d = out.load_direction_W;
    const double from_inferior = Deg(std::acos(std::clamp(-d.dot(out.axes.anatomy.superior_W.normalized()), -1.0, 1.0)));
    c["motion.criterion"] = "--criterion (default): the most congruent pose of an elastic cartilage layer at the load";
    c["congruence.layer"] = "the layer fills the scanned joint space (the unloaded cartilage); the default";
    c["congruence.joint_space_max_mm"] = "gaps up to this are cartilage (hindfoot: at most about 1.5 mm per side); the default";
    c["load.load_mm3"] = "W/k: one body weight (700 N) over k = (1 - nu) E / ((1 + nu)(1 - 2 nu) h) = 25 N/mm³ "
                         "(E 10 MPa, nu 0.45, h 1.5 mm); the default";
    c["load.direction"] = "the facets' mean outward normal, resolved now as " + FormatVec(d, "%.4f") + " (" +
                          Format("%.1f", from_inferior) + "° from -superior, over " + Format("%.0f", out.facet_area_mm2) +
                          " mm² of " + o.moving_name + " within 2 mm of the " + o.fixed_name + ")";
    c["load.lateral_stiffness"] = "per mm, a fraction of the load: the ligaments and the mortise the model lacks; the default";
  } else {
    c["motion.criterion"] = "--criterion hamilton";
    c["contact_volume.v0_mm3"] =
        "press rule (" + std::string(o.method == Method::kRobust ? "robust, smooth V" : "thesis kernel V") +
        "): first overlap at d0 = " + Format("%.3f", out.press.first_overlap_mm) + " mm below the scan pose; V(d0 + " +
        Short(o.press_past_contact_mm) + " mm) = " + Format("%.4g", out.press.volume_mm3) + " mm³, to 3 digits";
  }
  return print;
}

}  // namespace

Expected<JointScene> MakeJointScene(const JointSceneOptions& o, const V0Rule& rule) {
  // The options a command line can get wrong, before any file is read.
  if (!(o.voxel_mm > 0) || !std::isfinite(o.voxel_mm)) return OptionError("--voxel-mm", "expected a number > 0");
  if (!o.superior.allFinite() || !(o.superior.norm() > 0))
    return OptionError("--superior", "expected a non-zero direction x,y,z");
  if (o.step == Dof::kY)
    return OptionError("--step", "the vertical DOF cannot be stepped: y is solved by the V0 search (DESIGN §6)");
  JOINTSYNTH_DEMAND(o.press_past_contact_mm > 0);
  if (std::optional<std::string> bad = CheckName(o.fixed_name)) return OptionError("--fixed-name", *bad);
  if (std::optional<std::string> bad = CheckName(o.moving_name)) return OptionError("--moving-name", *bad);
  if (o.fixed_name == o.moving_name)
    return OptionError("--fixed-name", "expected two different body names, got " + TomlQuote(o.fixed_name) + " twice");
  Expected<MotionSpec> motion = JointMotion(o);
  if (!motion.ok()) return motion.error();

  SceneSpec spec;
  spec.method = o.method;
  spec.ApplyMethodDefaults();
  spec.bodies = {MakeBody(o.fixed, o.fixed_name, true, o.voxel_mm), MakeBody(o.moving, o.moving_name, false, o.voxel_mm)};
  spec.motion = *motion;
  Expected<Scene> built = BuildSceneBodies(spec);  // the congruence preparation needs the frame derived below
  if (!built.ok()) return BoneError(built.error(), o);
  Scene& scene = *built;

  JointScene out;
  out.fixed_moments = VoxelMoments(scene.fixed.grid());
  out.moving_moments = VoxelMoments(scene.moving.grid());
  Expected<JointAxes> axes = DeriveJointAxes(out.fixed_moments, out.moving_moments, o.superior, o.side, o.frame);
  if (!axes.ok()) return axes.error();
  out.axes = *axes;
  // The scene holds what the file will say (rounded), so that V0 is measured on the scene as loaded.
  scene.spec.anatomy = AnatomicalFrame{Round7(out.axes.anatomy.superior_W), Round7(out.axes.anatomy.anterior_W),
                                   Round7(out.axes.anatomy.medial_W)};
  scene.spec.frame = FrameSpec{Round7(out.axes.frame.vertical), Round7(out.axes.frame.horizontal)};
  scene.R_WN = scene.spec.R_WN();

  if (o.criterion == Criterion::kCongruence) {
    // The facets' normal, resolved on the scene as the file will give it ([load] direction = "facets").
    Expected<CongruenceBodies> bodies = PrepareCongruenceBodies(scene, DefaultThreadCount());
    if (!bodies.ok()) return BoneError(bodies.error(), o);
    out.load_direction_W = bodies->load_direction_W;
    out.facet_area_mm2 = bodies->facet_area_mm2;
  } else {
    Expected<PressMeasurement> press = rule(scene, o.press_past_contact_mm);
    if (!press.ok()) return press.error();
    out.press = *press;
    const double v0 = Round3(out.press.volume_mm3);
    if (!(v0 > 0))
      return OptionError("--moving", "no overlap " + Format("%.2f", o.press_past_contact_mm) +
                                         " mm past first contact; the bones cannot be pressed together along -superior");
    scene.spec.contact_volume.v0_mm3 = v0;
  }
  out.spec = scene.spec;

  out.toml = PrintSceneToml(out.spec, JointScenePrint(o, out));
  return out;
}

}  // namespace jointsynth
