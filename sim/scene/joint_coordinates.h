#pragma once
// The joint coordinate system (docs/coordinates.md): the moving body's (talus's) pose relative to the
// fixed body (calcaneus) as three anatomical angles and three anatomical translations, with signs
// that mean the same motion on a left and on a right foot.
//
// The frames. Both bones carry the scene's [anatomy] frame (superior S, anterior A, medial M, world
// directions; voxel/base/anatomical_frame.h) at the scanned pose; the calcaneus keeps it, the talus
// carries its copy with it, so every coordinate is 0 at the scanned pose. The side is the frame's
// handedness (SideOf): right when (S × A)·M > 0, as `joint-scene --side right` writes it. Let
// L = −M (lateral) and B = [A S L] (columns, world): ISB's X anterior, Y superior, Z lateral; B is
// right-handed for a right foot and left-handed for a left one, i.e. a left foot is measured as its
// mirror image, a right foot. With R_W the talus's world rotation (the step's motion, transforms.csv),
// R = Bᵀ·R_W·B is the talus's orientation in the calcaneus frame (a proper rotation on either side).
//
// The angles (degrees) follow ISB's subtalar joint coordinate system (Wu et al. 2002, after Grood and
// Suntay): e1 = the talus's mediolateral axis (Z, fixed in the talus), e3 = the calcaneus's superior
// axis (Y, fixed in the calcaneus), e2 = the floating axis ⟂ both (anterior at the scanned pose):
//   R = R_Y(internal_external) · R_X(inversion_eversion) · R_Z(dorsi_plantar),
// each positive for the talus's own motion relative to the calcaneus:
//   dorsi_plantar_deg       > 0: dorsiflexion, the talus's anterior end turns superiorly (about e1);
//   inversion_eversion_deg  > 0: inversion, its superior side turns laterally (sole medially; about e2);
//   internal_external_deg   > 0: internal rotation, its anterior end turns medially (about e3).
// ISB reports the calcaneus relative to the talus; with the same axes on the same bones those angles
// are exactly the negatives of these (R⁻¹ = R_Z(−dp)·R_X(−ie)·R_Y(−ii)).
// The translations (mm) are the displacement t_W of the talus's origin c (the rotation origin,
// sim/scene/pose.h) from its scanned place, along the calcaneus's fixed axes:
//   medial_lateral_mm = t_W·M (> 0 medial), anterior_posterior_mm = t_W·A (> 0 anterior),
//   superior_inferior_mm = t_W·S (> 0 superior).
// The decomposition is singular only at inversion_eversion = ±90°, far outside any joint's range.
//
// An anatomical alias for a stepped DOF (AnatomicalAlias): a pose DOF whose axis lies within 5° of an
// anatomical axis names the coordinate it drives, with the sign relating the two (a [motion] step may
// be given by that name, sim/scene/scene_file_read.cc).

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Geometry>

#include "sim/scene/pose.h"
#include "voxel/base/anatomical_frame.h"

namespace jointsynth {

enum class FootSide { kRight, kLeft };

/// Right when (superior × anterior)·medial > 0 (header). Pre: the frame's vectors are not parallel.
FootSide SideOf(const AnatomicalFrame& anatomy);
/// "right" | "left".
std::string_view FootSideName(FootSide side);

/// The six coordinates, in output column order.
enum class JointCoordinate : int {
  kDorsiPlantar = 0,
  kInversionEversion = 1,
  kInternalExternal = 2,
  kMedialLateral = 3,
  kAnteriorPosterior = 4,
  kSuperiorInferior = 5,
};
inline constexpr int kNumJointCoordinates = 6;

/// The output columns, with units, in JointCoordinate order: what path.csv, rom.csv and invivo.csv
/// append (invivo.csv with measured_/model_ prefixes).
inline constexpr const char* kJointCoordinateColumns[kNumJointCoordinates] = {
    "dorsi_plantar_deg",    "inversion_eversion_deg", "internal_external_deg",
    "medial_lateral_mm",    "anterior_posterior_mm",  "superior_inferior_mm"};

inline bool IsAngular(JointCoordinate c) { return static_cast<int>(c) < 3; }
/// "dorsi_plantar", ... (the column without its unit; a [motion] step alias).
std::string_view JointCoordinateName(JointCoordinate c);
/// "deg" or "mm".
std::string_view JointCoordinateUnit(JointCoordinate c);
/// For people, the positive sense first: "dorsiflexion (+) / plantarflexion", "medial (+) / lateral".
std::string_view JointCoordinateLabel(JointCoordinate c);
/// A short form for progress lines and captions: "DF", "INV", "IR", "MED", "ANT", "SUP".
std::string_view JointCoordinateAbbreviation(JointCoordinate c);
/// JointCoordinateName's inverse, also accepting the column name with its unit. nullopt if unknown.
std::optional<JointCoordinate> ParseJointCoordinateName(std::string_view name);

/// The six values in JointCoordinate order: degrees, then mm.
using JointCoordinates = std::array<double, kNumJointCoordinates>;

/// The coordinates of the moving body's world motion `motion_W` (placed position → the step's,
/// transforms.csv) about its origin c (world mm), in `anatomy`'s frame (header). The anatomy is
/// orthonormalised first (superior, then anterior; the medial sign kept).
JointCoordinates JointCoordinatesOfMotion(const Eigen::Isometry3d& motion_W, const Eigen::Vector3d& origin_W_mm,
                                          const AnatomicalFrame& anatomy);

/// The same for a pose in the motion frame (sim/scene/pose.h; PoseToWorldMotion first).
JointCoordinates JointCoordinatesOfPose(const PoseVector& pose, const Eigen::Vector3d& origin_W_mm,
                                        const Eigen::Matrix3d& R_WN, const AnatomicalFrame& anatomy);

/// The inverse of JointCoordinatesOfMotion: the world motion with these coordinates.
Eigen::Isometry3d MotionOfJointCoordinates(const JointCoordinates& q, const Eigen::Vector3d& origin_W_mm,
                                           const AnatomicalFrame& anatomy);

/// Where a scene's poses are measured: the moving body's origin, the motion frame and the anatomy
/// (JointFrameOf(scene), sim/scene/scene.h). The default is the world frame with the default anatomy.
struct JointFrame {
  Eigen::Vector3d origin_W_mm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WN = Eigen::Matrix3d::Identity();
  AnatomicalFrame anatomy;
  JointCoordinates OfPose(const PoseVector& pose) const {
    return JointCoordinatesOfPose(pose, origin_W_mm, R_WN, anatomy);
  }
  JointCoordinates OfMotion(const Eigen::Isometry3d& motion_W) const {
    return JointCoordinatesOfMotion(motion_W, origin_W_mm, anatomy);
  }
};

/// A pose DOF that drives one anatomical coordinate (header).
struct AnatomicalAlias {
  JointCoordinate coordinate = JointCoordinate::kDorsiPlantar;
  int sign = 1;              // d(coordinate)/d(DOF) at the scanned pose: +1 or −1 (file units)
  double off_axis_deg = 0;   // the angle between the DOF's axis and the anatomical one
};

/// The tolerance of AnatomicalAlias: the DOF's axis within this angle of an anatomical axis.
inline constexpr double kAnatomicalAliasToleranceDeg = 5.0;

/// The coordinate `dof` drives where its axis (a rotation's, or a translation's direction, in the
/// motion frame R_WN) lies within `tolerance_deg` of one of the anatomy's axes; nullopt otherwise, and
/// for vertical when it is not along superior. Pre: R_WN orthonormal, the anatomy non-degenerate.
std::optional<AnatomicalAlias> AnatomicalAliasOf(Dof dof, const Eigen::Matrix3d& R_WN,
                                                 const AnatomicalFrame& anatomy,
                                                 double tolerance_deg = kAnatomicalAliasToleranceDeg);

/// The DOF whose alias is `coordinate` (AnatomicalAliasOf), if any DOF's axis is within tolerance.
std::optional<std::pair<Dof, AnatomicalAlias>> DofForCoordinate(JointCoordinate coordinate,
                                                                const Eigen::Matrix3d& R_WN,
                                                                const AnatomicalFrame& anatomy,
                                                                double tolerance_deg = kAnatomicalAliasToleranceDeg);

/// JointCoordinateLabel with the senses swapped when sign < 0: "eversion (+) / inversion".
std::string JointCoordinateLabel(JointCoordinate c, int sign);

/// "yaw (deg)" or, with an alias, "yaw = inversion (+) / eversion (deg)" ("yaw = eversion (+) /
/// inversion (deg)" when the DOF turns the other way): how plots and pages label a stepped DOF.
std::string SteppedDofLabel(Dof dof, const Eigen::Matrix3d& R_WN, const AnatomicalFrame& anatomy);

}  // namespace jointsynth
