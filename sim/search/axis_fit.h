#pragma once
// The axis of rotation of a synthesised path (docs/method.md#axis-of-rotation, docs/method.md#one-fitted-axis).
//
// Input: the moving body's rigid motions in world coordinates, one per step of the path, all in the
// same body frame: motions_W[k] maps a point of the body at its placed (zero-pose) position to where
// step k puts it (PoseToWorldMotion's output). The motion from step i to step j is then
// X_ij = motions_W[j]·motions_W[i]⁻¹, a screw about a world-frame axis.
//
// Three estimates are made:
//  - finite helical axes between successive steps (the per-step axes);
//  - their angle-weighted mean (the thesis-style average of per-step axes);
//  - one axis fitted to all steps at once (docs/method.md#one-fitted-axis, the reported axis): the direction n
//    minimises Σ_{i<j} |(R_ij − I)·n|² over all pairs of steps (R_ij n = n for a fixed axis, and each
//    pair is weighted by 2(1 − cos θ_ij), so the large rotations between distant steps dominate);
//    the point c minimises Σ_{i<j} |(I − R_ij)·c − P·t_ij|², P = I − n nᵀ, over the plane through the
//    reference point perpendicular to n. Exact data give the exact axis; noisy data give a
//    least-squares fit whose error falls as the total range of rotation grows.
// Its dispersion is the RMS angle (degrees) between the per-step axes and the fitted axis (each
// per-step axis counted as a line, so its sign does not matter).
//
// Reporting (docs/method.md#pose, docs/method.md#axis-of-rotation). Given anatomical unit vectors superior, anterior and medial (orthonormal;
// the handedness depends on the side, so it is not checked), an axis is first oriented to point
// anterior (d·anterior ≥ 0; if d·anterior is 0, superior). Then
//   inclination = the angle of d above the horizontal plane (the plane ⟂ superior), in (−90°, 90°];
//   deviation   = the angle of d's horizontal projection from the anterior direction, positive towards
//                 medial, in (−90°, 90°].
// With superior = +y, anterior = +z, medial = +x, d = (cos A·sin B, sin A, cos A·cos B) reports
// inclination A and deviation B (the screw phantoms' convention, sim/validation/screw_phantom.h).
//
// Degenerate input is reported, never a NaN: a motion whose rotation is below min_angle_rad has no
// helical axis (valid = false), and a path with no such rotation at all has no fitted axis.

#include <vector>

#include <Eigen/Geometry>

#include "voxel/base/anatomical_frame.h"

namespace jointsynth {

/// A published series of subtalar axes in cadavers (docs/method.md#subtalar-literature): the mean
/// inclination and deviation (the convention below) and their ranges over the specimens.
struct CadaverAxisSeries {
  const char* source;
  int specimens;
  double inclination_deg, inclination_min_deg, inclination_max_deg;
  double deviation_deg, deviation_min_deg, deviation_max_deg;
};
inline constexpr CadaverAxisSeries kCadaverAxisSeries[] = {
    {"Manter 1941", 16, 42, 29, 47, 16, 8, 24},
    {"Isman and Inman 1968", 46, 42, 20, 68, 23, 4, 47},
};

/// Dispersions (RMS angle of the per-step axes about the fitted one) up to which a fitted axis is
/// called well defined, and beyond which poorly defined (the report's trust panel). The screw
/// phantoms, whose axes are known and recovered within 2°, give 2.7–7.0° (docs/validation.md).
inline constexpr double kWellDefinedDispersionDeg = 10.0;
inline constexpr double kPoorlyDefinedDispersionDeg = 20.0;

/// Rotations smaller than this (radians) have no helical axis.
inline constexpr double kDefaultMinHelicalAngleRad = 1e-6;

/// The finite helical (screw) axis of a rigid motion, in world coordinates.
struct HelicalAxis {
  Eigen::Vector3d direction_W = Eigen::Vector3d::Zero();  // unit; the motion rotates by +angle about it
  Eigen::Vector3d point_W_mm = Eigen::Vector3d::Zero();   // the axis point closest to the reference
  double angle_rad = 0;         // rotation about direction_W, in [0, π]
  double translation_mm = 0;    // translation along direction_W (signed); |t| when !valid
  bool valid = false;           // false: angle_rad < min_angle_rad, direction zero, point = reference
};

/// The helical axis of the motion from the body at `from_W` to the body at `to_W` (both as above),
/// i.e. of to_W·from_W⁻¹. reference_W_mm picks the reported point on the axis.
HelicalAxis FiniteHelicalAxis(const Eigen::Isometry3d& from_W, const Eigen::Isometry3d& to_W,
                              const Eigen::Vector3d& reference_W_mm,
                              double min_angle_rad = kDefaultMinHelicalAngleRad);


/// An axis as a line, oriented by the rule above, with its anatomical angles.
struct AxisLine {
  Eigen::Vector3d direction_W = Eigen::Vector3d::Zero();  // unit, oriented anterior (see above)
  Eigen::Vector3d point_W_mm = Eigen::Vector3d::Zero();   // closest to the reference (see each fit)
  double inclination_deg = 0;
  double deviation_deg = 0;
  bool valid = false;
};

struct AxisFit {
  // The axis fitted to all steps (docs/method.md#one-fitted-axis), oriented anterior.
  Eigen::Vector3d direction_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_W_mm = Eigen::Vector3d::Zero();   // on the axis, closest to the reference
  double inclination_deg = 0;
  double deviation_deg = 0;
  double dispersion_deg = 0;            // RMS angle of the valid per-step axes about the fitted one
  double total_rotation_deg = 0;        // the largest rotation between any two steps
  std::vector<HelicalAxis> per_step;    // per_step[k]: from step k to step k+1 (size N−1)
  int valid_steps = 0;                  // per-step axes with valid = true
  AxisLine mean_of_steps;               // angle-weighted mean of the valid per-step axes
  bool valid = false;                   // false: fewer than 2 motions or no rotation ≥ min_angle_rad
};

/// The anatomical angles of a direction (any sign; it is oriented first), in degrees.
/// Pre: direction_W non-zero; the frame orthonormal to 1e-6.
void InclinationDeviation(const Eigen::Vector3d& direction_W, const AnatomicalFrame& frame,
                          double* inclination_deg, double* deviation_deg);

/// `direction_W` flipped, if needed, to point anterior (superior when exactly horizontal-lateral).
Eigen::Vector3d OrientAnatomically(const Eigen::Vector3d& direction_W, const AnatomicalFrame& frame);

/// The angle-weighted mean of helical axes: the direction is the principal eigenvector of
/// Σ θ_k n_k n_kᵀ over the valid axes, and the point minimises Σ θ_k·dist²(p, axis k) over the plane
/// through reference_W_mm perpendicular to it. valid = false if no axis is valid.
AxisLine MeanHelicalAxis(const std::vector<HelicalAxis>& axes, const Eigen::Vector3d& reference_W_mm,
                         const AnatomicalFrame& frame);

/// Fits the path's axis as described at the top of this file. reference_W_mm: e.g. the moving body's
/// origin at its placed position.
AxisFit FitAxis(const std::vector<Eigen::Isometry3d>& motions_W, const Eigen::Vector3d& reference_W_mm,
                const AnatomicalFrame& frame, double min_angle_rad = kDefaultMinHelicalAngleRad);

}  // namespace jointsynth
