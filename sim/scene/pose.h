#pragma once
// The pose of the moving body (docs/method.md#pose, thesis §4.3.2 "Transform").
//
// A pose is [x y z roll pitch yaw] in the scene's *motion frame* (x horizontal, y vertical, z depth),
// relative to where the scene places the moving body (the zero pose is the scanned/placed position).
// Lengths are mm and angles radians internally; scene files and outputs use degrees.
//
// A point p of the moving body moves to  p' = c + R·(p − c) + t,  R = R_y(roll)·R_z(yaw)·R_x(pitch),
// where c is the body's origin (its centre of mass by default) and t = (x, y, z), all in the motion
// frame. In world coordinates, with X_WN the motion frame's rotation (columns: horizontal, vertical,
// depth), the motion is  X_W = T(c_W)·X_WN·[R | t]·X_WN⁻¹·T(−c_W).

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

namespace jointsynth {

/// The six degrees of freedom, in pose-vector order.
enum class Dof : int { kX = 0, kY = 1, kZ = 2, kRoll = 3, kPitch = 4, kYaw = 5 };
inline constexpr int kNumDofs = 6;

using PoseVector = Eigen::Matrix<double, 6, 1>;  // [x_mm y_mm z_mm roll_rad pitch_rad yaw_rad]

/// True for roll, pitch and yaw (radians inside, degrees in files).
inline bool IsAngular(Dof dof) { return static_cast<int>(dof) >= 3; }

/// Canonical names: horizontal, vertical, depth, roll, pitch, yaw.
std::string_view DofName(Dof dof);
/// Accepts horizontal/vertical/depth/roll/pitch/yaw and x/y/z/ry/rx/rz. nullopt if unknown.
std::optional<Dof> ParseDofName(std::string_view name);
/// The unit a scene file uses for the DOF: "mm" or "deg".
std::string_view DofUnit(Dof dof);
/// Converts a scene-file value (mm or degrees) to the internal unit (mm or radians), and back.
double DofFromFileUnit(Dof dof, double value);
double DofToFileUnit(Dof dof, double value);

/// R = R_y(roll)·R_z(yaw)·R_x(pitch), in the motion frame.
Eigen::Matrix3d PoseRotation(double roll_rad, double pitch_rad, double yaw_rad);

/// The rigid motion of the moving body in world coordinates for `pose`, about origin c_W (world mm),
/// with R_WN the motion frame (columns horizontal, vertical, depth; orthonormal, right-handed).
Eigen::Isometry3d PoseToWorldMotion(const PoseVector& pose, const Eigen::Vector3d& origin_W_mm,
                                    const Eigen::Matrix3d& R_WN);

/// The world direction that `dof` moves along or turns about at the zero pose: the motion frame's
/// column (x and pitch: horizontal, y and roll: vertical, z and yaw: depth).
Eigen::Vector3d DofAxis_W(const Eigen::Matrix3d& R_WN, Dof dof);

/// Inverse of PoseToWorldMotion for rotations away from gimbal lock (|yaw| < 90°).
PoseVector WorldMotionToPose(const Eigen::Isometry3d& motion_W, const Eigen::Vector3d& origin_W_mm,
                             const Eigen::Matrix3d& R_WN);

}  // namespace jointsynth
