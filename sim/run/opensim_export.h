#pragma once
// A run's path as an OpenSim 4 joint (`jointsynth export RUN --format opensim`, docs/opensim.md): a
// CustomJoint between the fixed body (calcaneus, the parent) and the moving body (talus, the child)
// whose one coordinate is the scene's stepped DOF and whose five other transform axes are SimmSpline
// functions of it through the run's feasible steps, i.e. the synthesised coupled motion.
//
// Frames and units (what the model's numbers are):
//  - Both bodies' frames are the scene's world frame in metres: the fixed body is welded to ground
//    with the identity; the moving body's frame is where the world frame is carried by its motion
//    (at the zero pose, the scanned placement, it coincides with the world frame).
//  - The joint's parent frame (on the fixed body) and child frame (on the moving body) both sit at
//    the moving body's rotation origin c_W (sim/scene/pose.h) with the motion frame's axes
//    (horizontal, vertical, depth) as x, y, z: translation c_W / 1000, orientation the body-fixed
//    x-y-z Euler angles of R_WN (OpenSim's PhysicalOffsetFrame convention).
//  - OpenSim's SpatialTransform gives the child frame in the parent frame as
//      R = R(a1, q1)·R(a2, q2)·R(a3, q3),  p = t1·a4 + t2·a5 + t3·a6
//    (rotation axes applied in order, each about the frame turned by those before; translations in
//    the parent frame). jointsynth's pose [x y z roll pitch yaw] moves a point by
//    R_y(roll)·R_z(yaw)·R_x(pitch) about c and then t = (x, y, z), all in the motion frame; so
//    rotation1 = roll about (0 1 0), rotation2 = yaw about (0 0 1), rotation3 = pitch about
//    (1 0 0), translation1..3 = x, y, z (metres) along (1 0 0), (0 1 0), (0 0 1).
//  - The coordinate is the stepped value in OpenSim's units (radians, or metres for a translation
//    step), each step's value as path.csv writes it (MotionSpec::StepValueInFileUnit); its own axis has LinearFunction 1·q + 0, every other axis a SimmSpline through
//    (q_k, value_k) of the feasible steps in ascending q (a Constant where every value is the same,
//    e.g. a held DOF). SimmSpline is OpenSim's cubic spline (Forsythe, Malcolm and Moler's end
//    conditions), so the joint passes through every step exactly and is smooth between them.
//  - Its name is "<joint>_<name>" where <name> is the anatomical motion when the stepped axis lies
//    within 5° of an [anatomy] axis (rotation about anterior: inversion_eversion, about superior:
//    internal_external, about medial: dorsi_plantar; translation along them: anterior_posterior,
//    superior_inferior, medial_lateral), else the DOF's name (roll, yaw, ...). Its sign is
//    jointsynth's: positive is the right-hand rotation about (or motion along) the motion frame's
//    +axis; the file's comment says which anatomical direction that axis points.
// Every number is written in the shortest form that reads back to the same double.
//
// Files (WriteOpenSimExport, each atomically): model.osim (the complete two-body model: ground, both
// bodies with mass properties from their voxels at a uniform density and their display surfaces as
// meshes, the weld and the CustomJoint), custom_joint.xml (the CustomJoint element alone, for a
// model whose JointSet has bodies of the same names), motion.mot (the coordinate over the feasible
// steps in run order, one row per step a second apart, degrees for a rotation), <fixed>.stl and
// <moving>.stl (display surfaces in mm; the model scales them by 0.001).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/search/path_search.h"
#include "voxel/base/grid.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct OpenSimExportOptions {
  std::string model_name = "jointsynth";
  std::string joint_name = "subtalar";
  /// Uniform density of both bones for their mass and inertia (kg/m³; whole tarsal bones are about
  /// 1.2–1.6 g/cm³ of cortical shell and trabecular core). > 0.
  double density_kg_m3 = 1400;
};

/// One rigid body's mass properties in its frame (the world frame), SI units.
struct OpenSimMassProperties {
  double mass_kg = 0;
  Eigen::Vector3d mass_center_m = Eigen::Vector3d::Zero();
  /// [Ixx Iyy Izz Ixy Ixz Iyz] about the mass centre (OpenSim's <inertia> order), kg·m².
  Eigen::Matrix<double, 6, 1> inertia_kg_m2 = Eigen::Matrix<double, 6, 1>::Zero();
};

/// The mass properties of a voxel body at `density_kg_m3`: each occupied voxel a uniform cube of
/// edge h (its own inertia m·h²/6 included), placed in world.
OpenSimMassProperties VoxelMassProperties(const VoxelGrid& grid, double density_kg_m3);

/// The body-fixed x-y-z Euler angles (radians) of a rotation: R = R_x(a)·R_y(b)·R_z(c). At
/// |b| = 90° (gimbal lock) c is 0 and a takes the whole remaining rotation.
Eigen::Vector3d BodyFixedXyzAngles(const Eigen::Matrix3d& R);

struct OpenSimExport {
  std::string coordinate;  // the coordinate's name, e.g. "subtalar_inversion_eversion"
  bool rotational = true;  // false for a translation step (the coordinate is in metres)
  std::string joint_xml;   // custom_joint.xml
  std::string model_xml;   // model.osim
  std::string motion_mot;  // motion.mot
  int knots = 0;           // feasible steps the splines pass through
};

/// The texts (header). `steps` is a run's steps (e.g. read back from its state.txt); infeasible
/// steps are left out. Errors: fewer than two feasible steps (field "steps"), an empty or non-XML
/// name (field "model_name"/"joint_name": letters, digits, '_' and '-' only), density ≤ 0.
Expected<OpenSimExport> MakeOpenSimExport(const Scene& scene, const std::vector<StepRecord>& steps,
                                          const OpenSimExportOptions& options = {});

/// Writes the files of the header into `dir` (created if needed) and returns their paths
/// (model.osim first). Errors: those of MakeOpenSimExport, an unwritable file (named).
Expected<std::vector<std::filesystem::path>> WriteOpenSimExport(const std::filesystem::path& dir, const Scene& scene,
                                                                const std::vector<StepRecord>& steps,
                                                                const OpenSimExportOptions& options = {});

}  // namespace jointsynth
