#include "sim/scene/joint_coordinates.h"

#include <algorithm>
#include <cmath>

#include "voxel/base/demand.h"

namespace jointsynth {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

struct CoordinateText {
  const char* name;
  const char* positive;
  const char* negative;
  const char* abbreviation;
};
constexpr CoordinateText kText[kNumJointCoordinates] = {
    {"dorsi_plantar", "dorsiflexion", "plantarflexion", "DF"},
    {"inversion_eversion", "inversion", "eversion", "INV"},
    {"internal_external", "internal rotation", "external rotation", "IR"},
    {"medial_lateral", "medial", "lateral", "MED"},
    {"anterior_posterior", "anterior", "posterior", "ANT"},
    {"superior_inferior", "superior", "inferior", "SUP"},
};
constexpr const char* kLabels[kNumJointCoordinates] = {
    "dorsiflexion (+) / plantarflexion", "inversion (+) / eversion", "internal rotation (+) / external rotation",
    "medial (+) / lateral",              "anterior (+) / posterior",  "superior (+) / inferior"};

// The orthonormalised anatomical directions (superior first, then anterior; medial keeps its side).
struct Axes {
  Eigen::Vector3d S, A, M;
  Eigen::Matrix3d B;  // columns anterior, superior, lateral (= −medial): ISB's X, Y, Z
};

Axes Orthonormal(const AnatomicalFrame& anatomy) {
  Axes a;
  a.S = anatomy.superior_W.normalized();
  a.A = (anatomy.anterior_W - anatomy.anterior_W.dot(a.S) * a.S).normalized();
  const Eigen::Vector3d right_medial = a.S.cross(a.A);  // medial of a right foot
  a.M = right_medial.dot(anatomy.medial_W) >= 0 ? right_medial : Eigen::Vector3d(-right_medial);
  JOINTSYNTH_DEMAND(a.S.allFinite() && a.A.allFinite() && a.M.allFinite());
  a.B.col(0) = a.A;
  a.B.col(1) = a.S;
  a.B.col(2) = -a.M;
  return a;
}

}  // namespace

FootSide SideOf(const AnatomicalFrame& anatomy) {
  const double handedness = anatomy.superior_W.cross(anatomy.anterior_W).dot(anatomy.medial_W);
  JOINTSYNTH_DEMAND(std::isfinite(handedness) && handedness != 0);
  return handedness > 0 ? FootSide::kRight : FootSide::kLeft;
}

std::string_view FootSideName(FootSide side) { return side == FootSide::kRight ? "right" : "left"; }

std::string_view JointCoordinateName(JointCoordinate c) { return kText[static_cast<int>(c)].name; }
std::string_view JointCoordinateUnit(JointCoordinate c) { return IsAngular(c) ? "deg" : "mm"; }
std::string_view JointCoordinateLabel(JointCoordinate c) { return kLabels[static_cast<int>(c)]; }
std::string_view JointCoordinateAbbreviation(JointCoordinate c) { return kText[static_cast<int>(c)].abbreviation; }

std::string JointCoordinateLabel(JointCoordinate c, int sign) {
  const CoordinateText& t = kText[static_cast<int>(c)];
  return std::string(sign >= 0 ? t.positive : t.negative) + " (+) / " + (sign >= 0 ? t.negative : t.positive);
}

std::optional<JointCoordinate> ParseJointCoordinateName(std::string_view name) {
  for (int k = 0; k < kNumJointCoordinates; ++k)
    if (name == kText[k].name || name == kJointCoordinateColumns[k]) return JointCoordinate(k);
  return std::nullopt;
}

JointCoordinates JointCoordinatesOfMotion(const Eigen::Isometry3d& motion_W, const Eigen::Vector3d& origin_W_mm,
                                          const AnatomicalFrame& anatomy) {
  const Axes a = Orthonormal(anatomy);
  // R = R_Y(γ)·R_X(β)·R_Z(α): row 1 is (cos β sin α, cos β cos α, −sin β); column 2 is
  // (sin γ cos β, −sin β, cos γ cos β).
  const Eigen::Matrix3d R = a.B.transpose() * motion_W.linear() * a.B;
  JointCoordinates q{};
  q[0] = std::atan2(R(1, 0), R(1, 1)) * kRadToDeg;
  q[1] = std::asin(std::clamp(-R(1, 2), -1.0, 1.0)) * kRadToDeg;
  q[2] = std::atan2(R(0, 2), R(2, 2)) * kRadToDeg;
  const Eigen::Vector3d t_W = motion_W * origin_W_mm - origin_W_mm;
  q[3] = t_W.dot(a.M);
  q[4] = t_W.dot(a.A);
  q[5] = t_W.dot(a.S);
  return q;
}

JointCoordinates JointCoordinatesOfPose(const PoseVector& pose, const Eigen::Vector3d& origin_W_mm,
                                        const Eigen::Matrix3d& R_WN, const AnatomicalFrame& anatomy) {
  return JointCoordinatesOfMotion(PoseToWorldMotion(pose, origin_W_mm, R_WN), origin_W_mm, anatomy);
}

Eigen::Isometry3d MotionOfJointCoordinates(const JointCoordinates& q, const Eigen::Vector3d& origin_W_mm,
                                           const AnatomicalFrame& anatomy) {
  const Axes a = Orthonormal(anatomy);
  const double deg = M_PI / 180.0;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(q[2] * deg, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(q[1] * deg, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(q[0] * deg, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = a.B * R * a.B.transpose();  // Bᵀ = B⁻¹ on either side
  const Eigen::Vector3d t_W = q[3] * a.M + q[4] * a.A + q[5] * a.S;
  motion.translation() = origin_W_mm - motion.linear() * origin_W_mm + t_W;
  return motion;
}

std::optional<AnatomicalAlias> AnatomicalAliasOf(Dof dof, const Eigen::Matrix3d& R_WN,
                                                 const AnatomicalFrame& anatomy, double tolerance_deg) {
  const Axes a = Orthonormal(anatomy);
  // The DOF's axis in world: roll turns about vertical, pitch about horizontal, yaw about depth;
  // x, y, z move along horizontal, vertical, depth (sim/scene/pose.h).
  static constexpr int kColumn[kNumDofs] = {0, 1, 2, 1, 0, 2};
  const Eigen::Vector3d u = R_WN.col(kColumn[static_cast<int>(dof)]).normalized();
  const Eigen::Vector3d directions[3] = {a.A, a.S, a.M};
  static constexpr JointCoordinate kRotation[3] = {JointCoordinate::kInversionEversion,
                                                   JointCoordinate::kInternalExternal, JointCoordinate::kDorsiPlantar};
  static constexpr JointCoordinate kTranslation[3] = {JointCoordinate::kAnteriorPosterior,
                                                      JointCoordinate::kSuperiorInferior, JointCoordinate::kMedialLateral};
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(u.dot(directions[k])) > std::abs(u.dot(directions[best]))) best = k;
  const double off_deg = std::acos(std::min(1.0, std::abs(u.dot(directions[best])))) * kRadToDeg;
  if (!(off_deg <= tolerance_deg)) return std::nullopt;
  AnatomicalAlias alias;
  alias.off_axis_deg = off_deg;
  if (!IsAngular(dof)) {
    alias.coordinate = kTranslation[best];
    alias.sign = u.dot(directions[best]) > 0 ? 1 : -1;
    return alias;
  }
  alias.coordinate = kRotation[best];
  // The sign of d(coordinate)/d(DOF), from a small turn (the handedness of the side enters here).
  PoseVector pose = PoseVector::Zero();
  pose[static_cast<int>(dof)] = 1e-3;
  const JointCoordinates q = JointCoordinatesOfPose(pose, Eigen::Vector3d::Zero(), R_WN, anatomy);
  alias.sign = q[static_cast<int>(alias.coordinate)] > 0 ? 1 : -1;
  return alias;
}

std::optional<std::pair<Dof, AnatomicalAlias>> DofForCoordinate(JointCoordinate coordinate,
                                                                const Eigen::Matrix3d& R_WN,
                                                                const AnatomicalFrame& anatomy,
                                                                double tolerance_deg) {
  for (int d = 0; d < kNumDofs; ++d) {
    if (IsAngular(Dof(d)) != IsAngular(coordinate)) continue;
    const std::optional<AnatomicalAlias> alias = AnatomicalAliasOf(Dof(d), R_WN, anatomy, tolerance_deg);
    if (alias && alias->coordinate == coordinate) return std::pair{Dof(d), *alias};
  }
  return std::nullopt;
}

std::string SteppedDofLabel(Dof dof, const Eigen::Matrix3d& R_WN, const AnatomicalFrame& anatomy) {
  const std::string unit = " (" + std::string(DofUnit(dof)) + ")";
  const std::optional<AnatomicalAlias> alias = AnatomicalAliasOf(dof, R_WN, anatomy);
  if (!alias) return std::string(DofName(dof)) + unit;
  return std::string(DofName(dof)) + " = " + JointCoordinateLabel(alias->coordinate, alias->sign) + unit;
}

}  // namespace jointsynth
