#pragma once
// A complete scene from two bones, with nothing typed by hand (`jointsynth joint-scene`).
//
// Given the fixed bone (calcaneus) and the moving bone (talus) as meshes or label maps, the side of
// the foot and the superior direction, MakeJointScene derives every value a subtalar scene needs by
// the rules of scenes/real/README.md ("How the scenes are made"), and prints the scene with a
// comment beside each derived value saying how it was obtained:
//  - both bodies at voxel_mm, the moving one about its centre of mass (its voxels' centroid);
//  - [anatomy]: superior = the given direction (default the scanner's +z); anterior = the fixed
//    bone's long axis (1st principal axis of its voxels' second moments) projected ⊥ superior and
//    signed towards the moving bone's centroid; medial = superior × anterior for a right foot,
//    anterior × superior for a left one;
//  - [frame]: vertical = superior (the V0 search presses along −superior); horizontal = the positive
//    scanner axis nearest to medial, made ⊥ vertical (FrameChoice::kScanner, the default: the frame
//    of the hand-written scenes), or medial itself (kAnatomy: depth = horizontal × vertical =
//    ±anterior, so yaw turns about the calcaneal anterior axis, with the same anatomical sense on
//    both sides). Why scanner is the default: scenes/real/README.md ("How the scenes are made");
//  - [motion]: the stepped DOF (default yaw, −12° … 12° by 1°), criterion hamilton, initial 0.1 mm
//    for each free translation and 0.5° for each free rotation (the thesis's small non-zero start);
//  - the criterion (--criterion, default congruence): [congruence] cartilage_mm and [load] load_mm3,
//    direction = "facets" and lateral_stiffness at their physical defaults, with the facets' normal
//    that the scene resolves written beside the direction (sim/scene/congruence_bodies.h);
//  - or, with --criterion hamilton, method and [contact_volume] v0_mm3: V0 by the press rule, measured
//    with the method's own volume model by a V0Rule (sim/search/press_v0.h; this room cannot use the
//    search room, so the rule is passed in): press the moving body straight down from the scanned pose
//    to first overlap d₀, V0 = the overlap at d₀ + press_past_contact_mm, rounded to 3 significant digits.
// Printed directions are rounded to 7 decimals (orthogonal within 2e-7, well inside the parser's
// 1e-6), so that the text does not depend on the last bits of an eigen-solver.
//
// Errors (Expected): an unreadable or bad bone file, a label absent from its map (the body
// builder's message, prefixed with --fixed/--moving), a zero superior direction, a range that
// steps away from `to`, a long axis within 6° of superior or a moving bone that lies neither
// anterior nor posterior of the fixed one (anterior cannot be signed).

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/scene/joint_coordinates.h"  // FootSide
#include "sim/scene/scene.h"
#include "sim/scene/scene_spec.h"
#include "voxel/base/error.h"
#include "voxel/base/grid.h"

namespace jointsynth {

/// kScanner (default): horizontal = the scanner axis nearest to medial. kAnatomy: horizontal = medial.
enum class FrameChoice { kScanner, kAnatomy };

/// A bone on the command line: a mesh file, or a label map `FILE:LABEL[,LABEL...]`.
struct BoneInput {
  std::filesystem::path file;
  std::vector<int> labels;  // empty: `file` is a mesh
};

/// "FILE" (a mesh) or "FILE:3" / "FILE:3,4" (labels of a label map): the suffix after the last ':'
/// is read as labels when it holds only digits and commas. A leading ${JOINTSYNTH_DATA} expands to
/// data_dir (an Error naming `flag` when it is not set). Relative paths resolve against the current
/// directory; the result is absolute and lexically normal.
Expected<BoneInput> ParseBoneArgument(const std::string& text, const std::string& flag,
                                      const std::optional<std::filesystem::path>& data_dir);

struct JointSceneOptions {
  BoneInput fixed, moving;
  std::string fixed_name = "calcaneus", moving_name = "talus";
  FootSide side = FootSide::kRight;
  Eigen::Vector3d superior = Eigen::Vector3d::UnitZ();  // world (scanner) direction, any length > 0
  Dof step = Dof::kYaw;
  std::optional<double> from, to, by;  // internal units; unset: −12°, 12°, 1° (required for a translation)
  double voxel_mm = 0.5;
  FrameChoice frame = FrameChoice::kScanner;
  Method method = Method::kRobust;
  /// kCongruence (the default; the CLI defaults to kHamilton with --method thesis): the elastic layer at a load along the facets' normal, every key at its
  /// physical default (sim/scene/scene_spec.h: CongruenceSpec, LoadSpec), no V0. kHamilton: f = A/D with
  /// V0 by the press rule.
  Criterion criterion = Criterion::kCongruence;
  double press_past_contact_mm = 1.0;  // the V0 rule's press beyond first overlap
  /// Paths under it are written as ${JOINTSYNTH_DATA}/... (and the command in the header too).
  std::optional<std::filesystem::path> data_dir;
  /// The output's file name, for the command line recorded in the header.
  std::string out_name = "scene.toml";
};

/// The centroid and principal axes of a grid's occupied voxel centres (world mm).
struct BodyMoments {
  int64_t voxels = 0;
  Eigen::Vector3d centroid_W_mm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes_W = Eigen::Matrix3d::Identity();  // columns: principal axes, largest sd first
  Eigen::Vector3d sd_mm = Eigen::Vector3d::Zero();       // standard deviation along each axis
};
/// Pre: the grid has an occupied voxel. Deterministic (a fixed summation order).
BodyMoments VoxelMoments(const VoxelGrid& grid);

/// [anatomy] and [frame] from the two bones' moments, and what they were derived from.
struct JointAxes {
  AnatomicalFrame anatomy;
  FrameSpec frame;
  Eigen::Vector3d long_axis_W = Eigen::Vector3d::Zero();  // the fixed bone's 1st principal axis, signed anterior
  double long_axis_sd_mm = 0;
  double long_axis_pitch_deg = 0;  // its angle above the plane ⊥ superior (removed by the projection)
  Eigen::Vector3d moving_minus_fixed_mm = Eigen::Vector3d::Zero();  // centroid difference
};
Expected<JointAxes> DeriveJointAxes(const BodyMoments& fixed, const BodyMoments& moving,
                                    const Eigen::Vector3d& superior, FootSide side, FrameChoice frame);

/// What the V0 rule measured (by pressing the moving body along −vertical from the scanned pose).
struct PressMeasurement {
  double first_overlap_mm = 0;  // d₀: the press (mm below the scanned pose) at first overlap
  double press_mm = 0;          // d₀ + press_past_contact_mm
  double volume_mm3 = 0;        // the overlap there (unrounded)
  int overlap_evaluations = 0;  // volume-model calls the measurement made
};
/// Measures the press on a built scene (its method's volume model). sim/search/press_v0.h has the
/// project's one rule, MeasurePressV0.
using V0Rule = std::function<Expected<PressMeasurement>(const Scene& scene, double press_past_contact_mm)>;

struct JointScene {
  SceneSpec spec;  // as printed (rounded values), for BuildScene
  JointAxes axes;
  BodyMoments fixed_moments, moving_moments;
  PressMeasurement press;          // --criterion hamilton
  Eigen::Vector3d load_direction_W = Eigen::Vector3d::Zero();  // --criterion congruence: the facets' normal
  double facet_area_mm2 = 0;
  std::string toml;  // the scene file's text
};

/// Builds the bodies, derives the axes, measures V0 with `rule`, and prints the scene.
Expected<JointScene> MakeJointScene(const JointSceneOptions& options, const V0Rule& rule);

/// The command line that makes this scene, as recorded in its header (paths portable, the
/// defaults left out), e.g. "jointsynth joint-scene --fixed A --moving B --side right --out x.toml".
std::string JointSceneCommand(const JointSceneOptions& options);

}  // namespace jointsynth
