#include "sim/scene/pose.h"

#include <algorithm>
#include <cmath>

namespace jointsynth {

std::string_view DofName(Dof dof) {
  switch (dof) {
    case Dof::kX: return "horizontal";
    case Dof::kY: return "vertical";
    case Dof::kZ: return "depth";
    case Dof::kRoll: return "roll";
    case Dof::kPitch: return "pitch";
    case Dof::kYaw: return "yaw";
  }
  return "?";
}

std::optional<Dof> ParseDofName(std::string_view name) {
  if (name == "horizontal" || name == "x") return Dof::kX;
  if (name == "vertical" || name == "y") return Dof::kY;
  if (name == "depth" || name == "z") return Dof::kZ;
  if (name == "roll" || name == "ry") return Dof::kRoll;
  if (name == "pitch" || name == "rx") return Dof::kPitch;
  if (name == "yaw" || name == "rz") return Dof::kYaw;
  return std::nullopt;
}

std::string_view DofUnit(Dof dof) { return IsAngular(dof) ? "deg" : "mm"; }

double DofFromFileUnit(Dof dof, double value) { return IsAngular(dof) ? value * M_PI / 180.0 : value; }
double DofToFileUnit(Dof dof, double value) { return IsAngular(dof) ? value * 180.0 / M_PI : value; }

Eigen::Matrix3d PoseRotation(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d PoseToWorldMotion(const PoseVector& pose, const Eigen::Vector3d& origin_W_mm,
                                    const Eigen::Matrix3d& R_WN) {
  const Eigen::Matrix3d R_N = PoseRotation(pose[3], pose[4], pose[5]);
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = R_WN * R_N * R_WN.transpose();
  // p' = c + R (p − c) + t  (all world): translation = c − R c + t_W.
  motion.translation() = origin_W_mm - motion.linear() * origin_W_mm + R_WN * pose.head<3>();
  return motion;
}

PoseVector WorldMotionToPose(const Eigen::Isometry3d& motion_W, const Eigen::Vector3d& origin_W_mm,
                             const Eigen::Matrix3d& R_WN) {
  const Eigen::Matrix3d R_N = R_WN.transpose() * motion_W.linear() * R_WN;
  // R = R_y(roll)·R_z(yaw)·R_x(pitch). Its second row is (sin yaw, cos yaw cos pitch, −cos yaw sin pitch)
  // and its first column is (cos roll cos yaw, sin yaw, −sin roll cos yaw).
  const double yaw = std::asin(std::clamp(R_N(1, 0), -1.0, 1.0));
  const double pitch = std::atan2(-R_N(1, 2), R_N(1, 1));
  const double roll = std::atan2(-R_N(2, 0), R_N(0, 0));
  PoseVector pose;
  const Eigen::Vector3d t_W = motion_W.translation() - origin_W_mm + motion_W.linear() * origin_W_mm;
  pose.head<3>() = R_WN.transpose() * t_W;
  pose[3] = roll;
  pose[4] = pitch;
  pose[5] = yaw;
  return pose;
}

Eigen::Vector3d DofAxis_W(const Eigen::Matrix3d& R_WN, Dof dof) {
  switch (dof) {
    case Dof::kX: case Dof::kPitch: return R_WN.col(0);
    case Dof::kY: case Dof::kRoll: return R_WN.col(1);
    case Dof::kZ: case Dof::kYaw: return R_WN.col(2);
  }
  return R_WN.col(0);
}

}  // namespace jointsynth
