// Tests sim/scene/scene_file.h: strict reading (each malformed scene is checked for its whole one-line
// message: file, line, key path and expectation), the defaults of sim/scene/scene_spec.h, DOF aliases,
// degree conversion, path resolution, and the print → parse → print round trip.
#include "sim/scene/scene_file.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace jointsynth {
namespace {

SceneLoadOptions DataDirOption(const char* dir) {
  SceneLoadOptions options;
  options.data_dir = dir;
  return options;
}

constexpr double kDeg = M_PI / 180.0;

// Lines 1–11: a floor and a cube. Tests add lines at 12 (inside the moving body) or after kMotion.
constexpr std::string_view kHead =
    "version = 1\n"                  // 1
    "[[body]]\n"                     // 2
    "name = \"floor\"\n"             // 3
    "fixed = true\n"                 // 4
    "voxel_mm = 1.0\n"               // 5
    "shape = { box = [8, 2, 8] }\n"  // 6
    "[[body]]\n"                     // 7
    "name = \"cube\"\n"              // 8
    "voxel_mm = 1.0\n"               // 9
    "shape = { box = [2, 2, 2] }\n"  // 10
    "center_mm = [0, 3, 0]\n";       // 11
// Five lines: 12–16 when nothing is added to the moving body.
constexpr std::string_view kMotion =
    "[motion]\n"              // 12
    "step = \"horizontal\"\n"  // 13
    "from = -2.0\n"           // 14
    "to = 2.0\n"              // 15
    "by = 1.0\n";             // 16

std::string Make(std::string_view moving_extra = "", std::string_view after = "") {
  return std::string(kHead) + std::string(moving_extra) + std::string(kMotion) + std::string(after);
}

/// `text` with the first `from` replaced (the test fails if it is not there).
std::string Replace(std::string text, std::string_view from, std::string_view to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the scene";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string ErrorOf(std::string_view toml, const SceneLoadOptions& options = {}) {
  const Expected<SceneSpec> scene = ParseSceneString(toml, "scenes/x.toml", options);
  return scene.ok() ? std::string("(no error)") : scene.error().ToString();
}

SceneSpec Parse(std::string_view toml, const std::filesystem::path& file = "/work/scenes/x.toml",
                const SceneLoadOptions& options = {}) {
  Expected<SceneSpec> scene = ParseSceneString(toml, file, options);
  if (!scene.ok()) ADD_FAILURE() << scene.error().ToString();
  return scene.ok() ? std::move(scene).value() : SceneSpec{};
}

/// Sets (or unsets, for nullopt) an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, std::optional<std::string> value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) setenv(name, value->c_str(), 1);
    else unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_) setenv(name_, old_->c_str(), 1);
    else unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// Unknown-key messages list the table's keys; later issues add keys at the end, so these tests check
// the message up to the keys that are settled (docs/scenes.md).
constexpr const char* kTopKeys =
    "version, method, body, frame, anatomy, motion, contact_volume, contact_area, optimizer, exhaustive";
#define EXPECT_STARTS_WITH(text, prefix) EXPECT_EQ(std::string(text).substr(0, std::string(prefix).size()), prefix)

// ---------------------------------------------------------------------------------------------------
// Malformed scenes.

TEST(SceneFileErrors, UnknownTopLevelKey) {
  const std::string toml = "version = 1\ncolour = 1\n" + std::string(kHead.substr(12)) + std::string(kMotion);
  EXPECT_STARTS_WITH(ErrorOf(toml), std::string("scenes/x.toml:2: colour: unknown key; expected one of: ") + kTopKeys);
}

TEST(SceneFileErrors, UnknownSection) {
  EXPECT_STARTS_WITH(ErrorOf(Make("", "[contact_volum]\nv0_mm3 = 2.0\n")),
            std::string("scenes/x.toml:17: contact_volum: unknown section [contact_volum]; expected one of: ") + kTopKeys);
}

TEST(SceneFileErrors, UnknownKeyInBody) {
  EXPECT_STARTS_WITH(ErrorOf(Make("colour = \"red\"\n")),
            "scenes/x.toml:12: body[1].colour: unknown key; expected one of: name, fixed, voxel_mm, shape, labels, "
            "mesh, center_mm, lattice, origin");
}

TEST(SceneFileErrors, UnknownKeyInShapeTable) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "shape = { box = [2, 2, 2] }", "shape = { cube = 3 }")),
            "scenes/x.toml:10: body[1].shape.cube: unknown key; expected one of: box, sphere, ellipsoid, track");
}

TEST(SceneFileErrors, UnknownKeyInSection) {
  EXPECT_STARTS_WITH(ErrorOf(Make("", "[contact_area]\niso = 1.0\nradius = 2\n")),
            "scenes/x.toml:19: contact_area.radius: unknown key; expected one of: iso, field_vox, perimeter");
}

TEST(SceneFileErrors, WrongType) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "voxel_mm = 1.0", "voxel_mm = \"1\"")),
            "scenes/x.toml:5: body[0].voxel_mm: expected a number > 0, got a string (\"1\")");
  EXPECT_EQ(ErrorOf(Replace(Make(), "fixed = true", "fixed = 1")),
            "scenes/x.toml:4: body[0].fixed: expected true or false, got an integer (1)");
}

TEST(SceneFileErrors, MissingVersion) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "version = 1\n", "")), "scenes/x.toml:1: version: missing; expected version = 1");
}

TEST(SceneFileErrors, Version2AndFloatVersion) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "version = 1", "version = 2")),
            "scenes/x.toml:1: version: unsupported version 2; expected 1 (the only version this jointsynth reads)");
  EXPECT_EQ(ErrorOf(Replace(Make(), "version = 1", "version = 1.0")),
            "scenes/x.toml:1: version: expected the integer 1, got a float (1.0)");
}

TEST(SceneFileErrors, BadMethod) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "version = 1\n", "version = 1\nmethod = \"fast\"\n")),
            "scenes/x.toml:2: method: expected \"thesis\" or \"robust\", got \"fast\"");
}

TEST(SceneFileErrors, ThreeBodies) {
  EXPECT_EQ(ErrorOf(Make("[[body]]\nname = \"extra\"\nvoxel_mm = 1.0\nshape = { sphere = 3 }\n")),
            "scenes/x.toml:12: body: expected exactly two [[body]] tables (one fixed, one moving), got 3");
}

TEST(SceneFileErrors, OneBody) {
  const std::string toml = std::string(kHead.substr(0, kHead.find("[[body]]\nname = \"cube\""))) + std::string(kMotion);
  EXPECT_EQ(ErrorOf(toml), "scenes/x.toml:2: body: expected exactly two [[body]] tables (one fixed, one moving), got 1");
}

TEST(SceneFileErrors, TwoFixedBodies) {
  EXPECT_EQ(ErrorOf(Make("fixed = true\n")),
            "scenes/x.toml:12: body[1].fixed: both bodies have fixed = true; expected exactly one fixed (static) "
            "body and one moving body");
}

TEST(SceneFileErrors, NoFixedBody) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "fixed = true", "fixed = false")),
            "scenes/x.toml:2: body: no body has fixed = true; expected exactly one fixed (static) body and one "
            "moving body");
}

TEST(SceneFileErrors, MismatchedVoxelSize) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "name = \"cube\"\nvoxel_mm = 1.0", "name = \"cube\"\nvoxel_mm = 0.5")),
            "scenes/x.toml:9: body[1].voxel_mm: expected the same voxel_mm as body[0] (1.0), got 0.5; both bodies "
            "share one voxel size (DESIGN §2)");
}

TEST(SceneFileErrors, MissingVoxelSize) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "name = \"cube\"\nvoxel_mm = 1.0\n", "name = \"cube\"\n")),
            "scenes/x.toml:7: body[1].voxel_mm: missing; expected a number > 0");
}

TEST(SceneFileErrors, DuplicateBodyName) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "name = \"cube\"", "name = \"floor\"")),
            "scenes/x.toml:8: body[1].name: \"floor\" is already body[0]'s name; expected unique names");
}

TEST(SceneFileErrors, TwoSources) {
  EXPECT_EQ(ErrorOf(Make("mesh = { file = \"cube.stl\" }\n")),
            "scenes/x.toml:12: body[1].mesh: a body has exactly one of shape, labels or mesh; this one already has "
            "shape (line 10)");
}

TEST(SceneFileErrors, NoSource) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]\n", "")),
            "scenes/x.toml:7: body[1]: no source; expected exactly one of shape, labels or mesh");
}

TEST(SceneFileErrors, TwoShapesInOneShapeTable) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "{ box = [2, 2, 2] }", "{ box = [2, 2, 2], sphere = 3 }")),
            "scenes/x.toml:10: body[1].shape.sphere: a shape is one of box, sphere, ellipsoid or track; this one "
            "already has box");
}

TEST(SceneFileErrors, CenterWithTwoNumbers) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "center_mm = [0, 3, 0]", "center_mm = [0, 3]")),
            "scenes/x.toml:11: body[1].center_mm: expected 3 numbers, got 2");
}

TEST(SceneFileErrors, LatticeWithAFloat) {
  EXPECT_EQ(ErrorOf(Make("lattice = [2, 7.5, 2]\n")),
            "scenes/x.toml:12: body[1].lattice[1]: expected an integer >= 1, got a float (7.5)");
}

TEST(SceneFileErrors, BoxWithAFloatAndSphereNegative) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "{ box = [2, 2, 2] }", "{ box = [2, 2.0, 2] }")),
            "scenes/x.toml:10: body[1].shape.box[1]: expected an integer >= 1, got a float (2.0)");
  EXPECT_EQ(ErrorOf(Replace(Make(), "{ box = [2, 2, 2] }", "{ sphere = -3 }")),
            "scenes/x.toml:10: body[1].shape.sphere: expected a number > 0, got -3");
}

TEST(SceneFileErrors, TrackGrooveWiderThanBlock) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "{ box = [8, 2, 8] }", "{ track = { block = [20, 8, 12], width = 12, depth = 4 } }")),
            "scenes/x.toml:6: body[0].shape.track.width: expected a groove narrower than the block's nz = 12.0, "
            "got 12.0");
  EXPECT_EQ(ErrorOf(Replace(Make(), "{ box = [8, 2, 8] }", "{ track = { block = [20, 8, 12], width = 11 } }")),
            "scenes/x.toml:6: body[0].shape.track.depth: missing; expected a number > 0");
  EXPECT_EQ(ErrorOf(Replace(Make(), "{ box = [8, 2, 8] }",
                            "{ track = { block = [20, 8, 12], width = 11, depth = 3, length = 21 } }")),
            "scenes/x.toml:6: body[0].shape.track.length: expected a groove no longer than the block's nx = 20.0, "
            "got 21.0");
}

TEST(SceneFileErrors, CenterOnAMeshBody) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "shape = { box = [2, 2, 2] }", "mesh = { file = \"cube.stl\" }")),
            "scenes/x.toml:11: body[1].center_mm: only a shape body takes center_mm; this body's source is mesh");
}

TEST(SceneFileErrors, OriginOnTheFixedBody) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "fixed = true\n", "fixed = true\norigin = [0, 0, 0]\n")),
            "scenes/x.toml:5: body[0].origin: the fixed body takes no origin; origin is the moving body's rotation "
            "centre");
  EXPECT_EQ(ErrorOf(Make("origin = \"center\"\n")),
            "scenes/x.toml:12: body[1].origin: expected \"centre_of_mass\" or [x, y, z] in mm, got \"center\"");
}

TEST(SceneFileErrors, Labels) {
  const std::string labels = Replace(Make(), "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]",
                                     "labels = { file = \"ankle.nii.gz\", label = [2, 0] }");
  EXPECT_EQ(ErrorOf(labels),
            "scenes/x.toml:10: body[1].labels.label[1]: expected a label value (integer >= 1; 0 is the background), "
            "got 0");
  EXPECT_EQ(ErrorOf(Replace(labels, "\"ankle.nii.gz\"", "\"\"")),
            "scenes/x.toml:10: body[1].labels.file: expected a file path, got an empty string");
  EXPECT_EQ(ErrorOf(Replace(labels, "label = [2, 0]", "label = [2, 2]")),
            "scenes/x.toml:10: body[1].labels.label[1]: label 2 is listed twice");
  EXPECT_EQ(ErrorOf(Replace(labels, ", label = [2, 0]", "")),
            "scenes/x.toml:10: body[1].labels.label: missing; expected a label value (integer >= 1) or a list of them");
}

TEST(SceneFileErrors, BadDofName) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "step = \"horizontal\"", "step = \"twist\"")),
            "scenes/x.toml:13: motion.step: expected a DOF name (horizontal, depth, roll, pitch, yaw, or x, z, ry, rx, "
            "rz) or a joint coordinate (dorsi_plantar, inversion_eversion, internal_external, medial_lateral, "
            "anterior_posterior), got \"twist\"");
  EXPECT_EQ(ErrorOf(Make("", "initial = { Roll = 1.0 }\n")),
            "scenes/x.toml:17: motion.initial.Roll: unknown DOF; expected horizontal, vertical, depth, roll, pitch or "
            "yaw (or x, y, z, ry, rx, rz)");
}

TEST(SceneFileErrors, SteppingVertical) {
  const std::string expected =
      "scenes/x.toml:13: motion.step: the vertical DOF cannot be stepped: y is solved by the V0 search (DESIGN §6); "
      "expected horizontal, depth, roll, pitch or yaw";
  EXPECT_EQ(ErrorOf(Replace(Make(), "step = \"horizontal\"", "step = \"vertical\"")), expected);
  EXPECT_EQ(ErrorOf(Replace(Make(), "step = \"horizontal\"", "step = \"y\"")), expected);
}

TEST(SceneFileErrors, ByZero) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "by = 1.0", "by = 0")), "scenes/x.toml:16: motion.by: expected a non-zero number, got 0");
  EXPECT_EQ(ErrorOf(Replace(Make(), "by = 1.0", "by = 0.0")),
            "scenes/x.toml:16: motion.by: expected a non-zero number, got 0.0");
}

TEST(SceneFileErrors, ByInTheWrongDirection) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "by = 1.0", "by = -1.0")),
            "scenes/x.toml:16: motion.by: by = -1.0 points away from to (from = -2.0, to = 2.0); expected a positive "
            "step");
  // A single step (from = to) takes either sign.
  EXPECT_EQ(ErrorOf(Replace(Replace(Make(), "to = 2.0", "to = -2.0"), "by = 1.0", "by = -1.0")), "(no error)");
  EXPECT_EQ(ErrorOf(Replace(Make(), "from = -2.0", "from = 2.0")), "(no error)");
}

TEST(SceneFileErrors, MissingFrom) {
  EXPECT_EQ(ErrorOf(Replace(Make(), "from = -2.0\n", "")), "scenes/x.toml:12: motion.from: missing; expected a number in mm");
  // No [motion] at all: the missing key is reported at the top of the file; the default step is roll.
  EXPECT_EQ(ErrorOf(std::string(kHead)), "scenes/x.toml:1: motion.from: missing; expected a number in degrees");
}

TEST(SceneFileErrors, DofNamedTwice) {
  EXPECT_EQ(ErrorOf(Make("", "initial = { roll = 1.0, ry = 2.0 }\n")),
            "scenes/x.toml:17: motion.initial.ry: names the same DOF as 'roll' (line 17); expected each DOF once");
}

TEST(SceneFileErrors, PerimeterSeven) {
  EXPECT_EQ(ErrorOf(Make("", "[contact_area]\nperimeter = 7\n")),
            "scenes/x.toml:18: contact_area.perimeter: expected 6, 18 or 26, got 7");
}

TEST(SceneFileErrors, IntegersOnlyWhereIntegers) {
  EXPECT_EQ(ErrorOf(Make("", "[optimizer]\nmax_iterations = 50.0\n")),
            "scenes/x.toml:18: optimizer.max_iterations: expected an integer from 1 to 100000, got a float (50.0)");
  EXPECT_EQ(ErrorOf(Make("", "[contact_area]\nperimeter = 26.0\n")),
            "scenes/x.toml:18: contact_area.perimeter: expected 6, 18 or 26, got a float (26.0)");
}

TEST(SceneFileErrors, BadContactVolume) {
  EXPECT_EQ(ErrorOf(Make("", "[contact_volume]\nv0_mm3 = -1\n")),
            "scenes/x.toml:18: contact_volume.v0_mm3: expected a number > 0, got -1");
  EXPECT_EQ(ErrorOf(Make("", "[contact_volume]\nstep_mm = 0.0\n")),
            "scenes/x.toml:18: contact_volume.step_mm: expected a non-zero number of mm with 1e-4 <= |step_mm| <= 1000, got 0.0");
  EXPECT_EQ(ErrorOf(Make("", "[contact_volume]\nv0_mm3 = nan\n")),
            "scenes/x.toml:18: contact_volume.v0_mm3: expected a finite number, got a float (nan)");
  EXPECT_EQ(ErrorOf(Replace(Make(), "version = 1\n", "version = 1\ncontact_volume = 3\n")),
            "scenes/x.toml:2: contact_volume: expected a [contact_volume] table, got an integer (3)");
}

TEST(SceneFileErrors, GradientStepForNonFreeDofs) {
  EXPECT_EQ(ErrorOf(Make("", "[optimizer]\ngradient_step = { depth = 0.5, x = 0.5 }\n")),
            "scenes/x.toml:18: optimizer.gradient_step.x: horizontal is the stepped DOF ([motion] step); expected a "
            "free DOF: depth, roll, pitch, yaw");
  EXPECT_EQ(ErrorOf(Make("", "[optimizer]\ngradient_step = { vertical = 0.5 }\n")),
            "scenes/x.toml:18: optimizer.gradient_step.vertical: vertical is solved by the V0 search (DESIGN §6), not "
            "optimised; expected a free DOF: depth, roll, pitch, yaw");
  EXPECT_EQ(ErrorOf(Make("", "[optimizer]\ngradient_step = { yaw = 0 }\n")),
            "scenes/x.toml:18: optimizer.gradient_step.yaw: expected a number > 0, got 0");
}

TEST(SceneFileErrors, Exhaustive) {
  EXPECT_EQ(ErrorOf(Make("", "[exhaustive]\ndepth = { min = -1.0, max = 1.0, samples = 5.0 }\n")),
            "scenes/x.toml:18: exhaustive.depth.samples: expected an integer >= 1, got a float (5.0)");
  EXPECT_EQ(ErrorOf(Make("", "[exhaustive]\nyaw = { min = 0.0, max = -70.0, samples = 10 }\n")),
            "scenes/x.toml:18: exhaustive.yaw.max: expected max >= min = 0.0, got -70.0");
  EXPECT_EQ(ErrorOf(Make("", "[exhaustive]\nx = { min = 0.0, max = 1.0, samples = 3 }\n")),
            "scenes/x.toml:18: exhaustive.x: horizontal is the stepped DOF ([motion] step); expected a free DOF: "
            "depth, roll, pitch, yaw");
  EXPECT_EQ(ErrorOf(Make("", "[exhaustive]\ndepth = { min = 0.0, max = 1.0 }\n")),
            "scenes/x.toml:18: exhaustive.depth.samples: missing; expected an integer >= 1");
  EXPECT_EQ(ErrorOf(Make("", "[exhaustive]\ntwist = { min = 0.0, max = 1.0, samples = 2 }\n")),
            "scenes/x.toml:18: exhaustive.twist: unknown key; expected one of: horizontal, vertical, depth, roll, "
            "pitch, yaw, x, y, z, ry, rx, rz");
  EXPECT_EQ(ErrorOf(Make("", "[exhaustive]\ndepth = { min = 0.0, max = 1.0, samples = 1 }\n")),
            "scenes/x.toml:18: exhaustive.depth.samples: expected samples >= 2 to cover 0.0 .. 1.0 (both ends are "
            "sampled; 1 sample needs min = max)");
}

TEST(SceneFileErrors, UnsetDataVariable) {
  const ScopedEnv unset("JOINTSYNTH_DATA", std::nullopt);
  EXPECT_EQ(ErrorOf(Replace(Make(), "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]",
                            "mesh = { file = \"${JOINTSYNTH_DATA}/talus.stl\" }")),
            "scenes/x.toml:10: body[1].mesh.file: \"${JOINTSYNTH_DATA}/talus.stl\" uses ${JOINTSYNTH_DATA}, which is "
            "not set; pass --data DIR or set the environment variable JOINTSYNTH_DATA to the data folder");
  EXPECT_EQ(ErrorOf(Replace(Make(), "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]",
                            "mesh = { file = \"${DATA}/talus.stl\" }")),
            "scenes/x.toml:10: body[1].mesh.file: unknown variable in \"${DATA}/talus.stl\"; only a leading "
            "${JOINTSYNTH_DATA} is expanded");
}

// Found by fuzz_scene: a variable after the leading ${JOINTSYNTH_DATA} was kept as text, so the printed
// scene (with the path expanded) failed to parse again. It is refused like any other unknown variable.
TEST(SceneFileErrors, AVariableAfterTheLeadingDataVariableIsRefusedFoundByFuzzing) {
  const ScopedEnv env("JOINTSYNTH_DATA", "/data");
  EXPECT_EQ(ErrorOf(Replace(Make(), "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]",
                            "mesh = { file = \"${JOINTSYNTH_DATA}/Tal${JOINTSYNTH_DATA}us.stl\" }")),
            "scenes/x.toml:10: body[1].mesh.file: unknown variable in \"${JOINTSYNTH_DATA}/Tal${JOINTSYNTH_DATA}us.stl\"; "
            "only a leading ${JOINTSYNTH_DATA} is expanded");
}

TEST(SceneFileErrors, NonOrthogonalFrame) {
  EXPECT_EQ(ErrorOf(Make("", "[frame]\nvertical = [0, 0, 1]\nhorizontal = [0, 3, 4]\n")),
            "scenes/x.toml:19: frame.horizontal: not orthogonal to frame.vertical (cosine 0.8); expected directions at "
            "90 degrees (|cosine| <= 1e-6)");
  EXPECT_EQ(ErrorOf(Make("", "[frame]\nvertical = [0, 0, 0]\n")),
            "scenes/x.toml:18: frame.vertical: expected a non-zero direction, got [0, 0, 0]");
}

TEST(SceneFileErrors, NonOrthogonalAnatomy) {
  // medial along the default superior (+y).
  EXPECT_EQ(ErrorOf(Make("", "[anatomy]\nmedial = [0, -2, 0]\n")),
            "scenes/x.toml:18: anatomy.medial: not orthogonal to anatomy.superior (cosine -1); expected directions at "
            "90 degrees (|cosine| <= 1e-6)");
}

TEST(SceneFileErrors, BadMatrix) {
  const auto with_matrix = [](std::string_view rows) {
    return Replace(Make(), "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]",
                   "mesh = { file = \"t.stl\", transform = { matrix = " + std::string(rows) + " } }");
  };
  // A shear: AᵀA = [[1, .5, 0], [.5, 1.25, 0], [0, 0, 1]], s² = 3.25/3, so |AᵀA/s² − I| peaks at 0.5/s² = 0.462.
  EXPECT_EQ(ErrorOf(with_matrix("[[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]")),
            "scenes/x.toml:10: body[1].mesh.transform.matrix: expected the upper-left 3x3 to be a rotation times a "
            "positive scale (AᵀA = s²·I within 1e-6), but AᵀA/s² differs from I by 0.462 (a shear or an unequal scale)");
  EXPECT_EQ(ErrorOf(with_matrix("[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0], [0, 0, 0, 1]]")),
            "scenes/x.toml:10: body[1].mesh.transform.matrix: expected the upper-left 3x3 to be a rotation times a "
            "positive scale, got a reflection (determinant < 0)");
  EXPECT_EQ(ErrorOf(with_matrix("[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]")),
            "scenes/x.toml:10: body[1].mesh.transform.matrix[3]: expected the last row [0, 0, 0, 1], got [0.0, 0.0, "
            "1.0, 1.0]");
  EXPECT_EQ(ErrorOf(with_matrix("[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]")),
            "scenes/x.toml:10: body[1].mesh.transform.matrix: expected 4 rows of 4 numbers, got 3");
  EXPECT_EQ(ErrorOf(Replace(Make(), "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]",
                            "mesh = { file = \"t.stl\", transform = { scale = 2.0, matrix = [] } }")),
            "scenes/x.toml:10: body[1].mesh.transform.scale: expected either matrix or scale/rotate_deg/translate_mm, "
            "not both (matrix is on line 10)");
}

TEST(SceneFileErrors, InvalidTomlAndMissingFile) {
  const std::string message = ErrorOf("version = 1\nname = \n");
  EXPECT_EQ(message.rfind("scenes/x.toml:2: invalid TOML: ", 0), 0u) << message;
  const Expected<SceneSpec> missing = LoadSceneFile("no/such/scene.toml");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().ToString(), "no/such/scene.toml: no such file");
}

// ---------------------------------------------------------------------------------------------------
// Well-formed scenes.

TEST(SceneFile, DefaultsAreSceneSpecs) {
  const SceneSpec s = Parse(Make());
  const SceneSpec d;  // the defaults, from sim/scene/scene_spec.h
  EXPECT_EQ(s.version, 1);
  EXPECT_EQ(s.method, Method::kRobust);
  ASSERT_EQ(s.bodies.size(), 2u);
  EXPECT_EQ(s.FixedBody().name, "floor");
  EXPECT_EQ(s.MovingBody().name, "cube");
  EXPECT_FALSE(s.MovingBody().origin_mm.has_value());  // centre of mass
  EXPECT_EQ(s.bodies[0].line, 2);
  EXPECT_EQ(s.bodies[1].line, 7);
  const auto& cube = std::get<ShapeSource>(s.MovingBody().source);
  EXPECT_EQ(cube.shape.kind, ShapeSpec::Kind::kBox);
  EXPECT_EQ(cube.shape.size_vox, Eigen::Vector3d(2, 2, 2));
  EXPECT_FALSE(cube.shape.lattice.has_value());
  EXPECT_EQ(cube.center_mm, Eigen::Vector3d(0, 3, 0));
  EXPECT_EQ(std::get<ShapeSource>(s.FixedBody().source).center_mm, Eigen::Vector3d::Zero());

  EXPECT_EQ(s.frame.vertical, Eigen::Vector3d::UnitY());
  EXPECT_EQ(s.frame.horizontal, Eigen::Vector3d::UnitX());
  EXPECT_EQ(s.R_WN(), Eigen::Matrix3d::Identity());
  EXPECT_EQ(s.anatomy.superior_W, Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(s.anatomy.anterior_W, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(s.anatomy.medial_W, Eigen::Vector3d(-1, 0, 0));

  EXPECT_EQ(s.motion.step, Dof::kX);
  EXPECT_EQ(s.motion.from, -2.0);
  EXPECT_EQ(s.motion.to, 2.0);
  EXPECT_EQ(s.motion.by, 1.0);
  EXPECT_EQ(s.motion.criterion, Criterion::kHamilton);
  EXPECT_EQ(s.motion.area_over, AreaOver::kStatic);
  EXPECT_EQ(s.motion.initial, PoseVector::Zero());

  EXPECT_EQ(s.contact_volume.v0_mm3, d.contact_volume.v0_mm3);
  EXPECT_FALSE(s.contact_volume.step_mm.has_value());
  EXPECT_EQ(s.ResolvedStep_mm(), -0.5);  // −0.5 voxel at h = 1 mm (docs/method.md#volume-constraint)
  EXPECT_EQ(s.contact_volume.maximum_mm, 20.0);
  EXPECT_EQ(s.contact_volume.accuracy_mm, 0.005);
  EXPECT_EQ(s.contact_area.iso, 1.0);
  EXPECT_EQ(s.contact_area.field_vox, 1.0);
  EXPECT_EQ(s.contact_area.perimeter, 26);
  EXPECT_TRUE(s.optimizer.gradient_step.empty());
  // The one default (scenes/README.md): 0.5 mm, and 1° in radians for an angle.
  EXPECT_EQ(s.optimizer.GradientStep(Dof::kZ), 0.5);
  EXPECT_EQ(s.optimizer.GradientStep(Dof::kPitch), M_PI / 180);
  EXPECT_EQ(s.optimizer.line_step, 1.0);
  EXPECT_EQ(s.optimizer.line_accuracy, 0.01);
  EXPECT_EQ(s.optimizer.gradient_tol, 1e-3);
  EXPECT_EQ(s.optimizer.max_iterations, 50);
  EXPECT_TRUE(s.optimizer.scaled);
  EXPECT_TRUE(s.exhaustive.ranges.empty());
}

TEST(SceneFile, IntegersAreAcceptedForFloats) {
  const SceneSpec s = Parse(Replace(Make("", "[contact_volume]\nv0_mm3 = 20\nstep_mm = -1\n"), "voxel_mm = 1.0", "voxel_mm = 1"));
  EXPECT_EQ(s.contact_volume.v0_mm3, 20.0);
  EXPECT_EQ(s.ResolvedStep_mm(), -1.0);
}

TEST(SceneFile, AliasesAndDegrees) {
  const SceneSpec s = Parse(Replace(Make("", "initial = { x = 1.0, y = 3, z = -0.5, rx = 10, rz = -30 }\n"
                                             "[optimizer]\ngradient_step = { x = 0.25, rz = 2.0 }\n"
                                             "[exhaustive]\nrz = { min = -70, max = 0, samples = 10 }\n"),
                                    "step = \"horizontal\"", "step = \"ry\""));
  EXPECT_EQ(s.motion.step, Dof::kRoll);
  // from/to/by are degrees for a roll step: −2°, 2°, 1°.
  EXPECT_DOUBLE_EQ(s.motion.from, -2 * kDeg);
  EXPECT_DOUBLE_EQ(s.motion.to, 2 * kDeg);
  EXPECT_DOUBLE_EQ(s.motion.by, 1 * kDeg);
  EXPECT_EQ(s.motion.initial[0], 1.0);
  EXPECT_EQ(s.motion.initial[1], 3.0);
  EXPECT_EQ(s.motion.initial[2], -0.5);
  EXPECT_EQ(s.motion.initial[3], 0.0);  // roll not given
  EXPECT_DOUBLE_EQ(s.motion.initial[4], 10 * kDeg);
  EXPECT_DOUBLE_EQ(s.motion.initial[5], -30 * kDeg);
  ASSERT_EQ(s.optimizer.gradient_step.size(), 2u);
  EXPECT_EQ(s.optimizer.gradient_step.at(Dof::kX), 0.25);
  EXPECT_DOUBLE_EQ(s.optimizer.gradient_step.at(Dof::kYaw), 2 * kDeg);
  EXPECT_EQ(s.optimizer.GradientStep(Dof::kX), 0.25);                 // given
  EXPECT_DOUBLE_EQ(s.optimizer.GradientStep(Dof::kPitch), 1 * kDeg);  // the default
  ASSERT_EQ(s.exhaustive.ranges.count(Dof::kYaw), 1u);
  EXPECT_DOUBLE_EQ(s.exhaustive.ranges.at(Dof::kYaw).min, -70 * kDeg);
  EXPECT_EQ(s.exhaustive.ranges.at(Dof::kYaw).max, 0.0);
  EXPECT_EQ(s.exhaustive.ranges.at(Dof::kYaw).samples, 10);
}

// A stepped DOF named by the joint coordinate it drives (sim/scene/joint_coordinates.h). The default
// frames: motion frame = world, anatomy superior +y, anterior +z, medial −x, a left foot. Yaw turns
// about +z = anterior; inversion (superior towards lateral = +x) turns +y towards +x, i.e. about −z.
// So a positive yaw is eversion here, and "inversion_eversion from −2 to 2 by 1" is yaw from 2 to −2
// by −1: the same poses in the same order.
TEST(SceneFile, JointCoordinateNamesTheSteppedDof) {
  const std::string text = Replace(Make(), "step = \"horizontal\"", "step = \"inversion_eversion\"");
  const SceneSpec s = Parse(text);
  EXPECT_EQ(s.motion.step, Dof::kYaw);
  EXPECT_DOUBLE_EQ(s.motion.from, 2 * kDeg);
  EXPECT_DOUBLE_EQ(s.motion.to, -2 * kDeg);
  EXPECT_DOUBLE_EQ(s.motion.by, -1 * kDeg);
  const std::string printed = PrintSceneToml(s);
  EXPECT_NE(printed.find("step = \"yaw\""), std::string::npos) << printed;
  EXPECT_NE(printed.find("from = 2.0"), std::string::npos) << printed;
  // Medial is −x: horizontal moves laterally, so medial_lateral steps horizontal negated.
  const SceneSpec ml = Parse(Replace(text, "\"inversion_eversion\"", "\"medial_lateral\""));
  EXPECT_EQ(ml.motion.step, Dof::kX);
  EXPECT_EQ(ml.motion.from, 2.0);
  EXPECT_EQ(ml.motion.by, -1.0);
  // With the anatomy turned 14° about superior no DOF's axis is within 5° of anterior: refused, with
  // the angles found.
  const std::string turned = text + "[anatomy]\nsuperior = [0, 1, 0]\nanterior = [0.2419219, 0, 0.9702957]\n"
                                    "medial = [-0.9702957, 0, 0.2419219]\n";
  const std::string error = ErrorOf(turned);
  EXPECT_NE(error.find("motion.step: \"inversion_eversion\" names no DOF of this scene"), std::string::npos) << error;
  EXPECT_NE(error.find("yaw is 14 deg from inversion_eversion"), std::string::npos) << error;
  EXPECT_EQ(ErrorOf(Replace(text, "\"inversion_eversion\"", "\"superior_inferior\"")),
            "scenes/x.toml:13: motion.step: \"superior_inferior\" is the vertical DOF here, which is solved by the "
            "V0 search, not stepped");
}

TEST(SceneFile, RelativePathsResolveAgainstTheSceneFolder) {
  const std::string toml = Replace(Replace(Make(), "shape = { box = [8, 2, 8] }", "labels = { file = \"../data/ankle.nii.gz\", label = 2 }"),
                                   "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]", "mesh = { file = \"meshes/talus.stl\" }");
  const SceneSpec s = Parse(toml, "/work/scenes/real/x.toml");
  const auto& labels = std::get<LabelsSource>(s.FixedBody().source);
  EXPECT_EQ(labels.file, std::filesystem::path("/work/scenes/data/ankle.nii.gz"));
  EXPECT_EQ(labels.labels, std::vector<int>{2});
  EXPECT_EQ(std::get<MeshSource>(s.MovingBody().source).file, std::filesystem::path("/work/scenes/real/meshes/talus.stl"));
  EXPECT_EQ(std::get<MeshSource>(s.MovingBody().source).file_to_world, Eigen::Matrix4d::Identity());
  // An absolute path stays as it is.
  const SceneSpec a = Parse(Replace(toml, "meshes/talus.stl", "/data/t.stl"), "/work/scenes/real/x.toml");
  EXPECT_EQ(std::get<MeshSource>(a.MovingBody().source).file, std::filesystem::path("/data/t.stl"));
  // A scene file named without a folder resolves against the current directory.
  const SceneSpec c = Parse(toml, "x.toml");
  EXPECT_EQ(std::get<MeshSource>(c.MovingBody().source).file,
            (std::filesystem::current_path() / "meshes/talus.stl").lexically_normal());
}

TEST(SceneFile, DataVariableExpandsFromOptionThenEnvironment) {
  const std::string toml = Replace(Replace(Make(), "shape = { box = [8, 2, 8] }",
                                           "labels = { file = \"${JOINTSYNTH_DATA}/ankle.nii.gz\", label = [2, 4] }"),
                                   "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]",
                                   "mesh = { file = \"${JOINTSYNTH_DATA}/stl/talus.stl\" }");
  {
    const ScopedEnv env("JOINTSYNTH_DATA", "/from/env");
    const SceneSpec e = Parse(toml);
    EXPECT_EQ(std::get<LabelsSource>(e.FixedBody().source).file, std::filesystem::path("/from/env/ankle.nii.gz"));
    EXPECT_EQ(std::get<LabelsSource>(e.FixedBody().source).labels, (std::vector<int>{2, 4}));
    EXPECT_EQ(std::get<MeshSource>(e.MovingBody().source).file, std::filesystem::path("/from/env/stl/talus.stl"));
    // --data wins over the environment.
    const SceneSpec o = Parse(toml, "/work/scenes/x.toml", DataDirOption("/from/option/"));
    EXPECT_EQ(std::get<LabelsSource>(o.FixedBody().source).file, std::filesystem::path("/from/option/ankle.nii.gz"));
    EXPECT_EQ(std::get<MeshSource>(o.MovingBody().source).file, std::filesystem::path("/from/option/stl/talus.stl"));
  }
  const ScopedEnv unset("JOINTSYNTH_DATA", std::nullopt);
  const SceneSpec o = Parse(toml, "/work/scenes/x.toml", DataDirOption("/opt/data"));
  EXPECT_EQ(std::get<MeshSource>(o.MovingBody().source).file, std::filesystem::path("/opt/data/stl/talus.stl"));
}

TEST(SceneFile, MeshTransformFromParts) {
  const auto transform_of = [](std::string_view transform) {
    const SceneSpec s = Parse(Replace(Make(), "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]",
                                      "mesh = { file = \"t.stl\", transform = " + std::string(transform) + " }"));
    return s.bodies.size() == 2 ? std::get<MeshSource>(s.MovingBody().source).file_to_world : Eigen::Matrix4d::Zero().eval();
  };
  // 90° about z takes +x to +y; scaled by 2 and moved by (1, 2, 3): (1, 0, 0) → (1, 4, 3).
  const Eigen::Matrix4d m = transform_of("{ scale = 2, rotate_deg = [0, 0, 90], translate_mm = [1, 2, 3] }");
  EXPECT_TRUE((m * Eigen::Vector4d(1, 0, 0, 1)).isApprox(Eigen::Vector4d(1, 4, 3, 1), 1e-12));
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  // x first, then y (fixed axes): (0, 1, 0) —R_x(90°)→ (0, 0, 1) —R_y(90°)→ (1, 0, 0).
  const Eigen::Matrix4d xy = transform_of("{ rotate_deg = [90, 90, 0] }");
  EXPECT_LT((xy * Eigen::Vector4d(0, 1, 0, 1) - Eigen::Vector4d(1, 0, 0, 1)).norm(), 1e-12);
  // A matrix (a similarity) is stored as given.
  const Eigen::Matrix4d g = transform_of("{ matrix = [[0, -2, 0, 5], [2, 0, 0, 6], [0, 0, 2, 7], [0, 0, 0, 1]] }");
  Eigen::Matrix4d expected;
  expected << 0, -2, 0, 5, 2, 0, 0, 6, 0, 0, 2, 7, 0, 0, 0, 1;
  EXPECT_EQ(g, expected);
}

TEST(SceneFile, FrameIsNormalisedAndRightHanded) {
  const SceneSpec s = Parse(Make("origin = [1, 2.5, -3]\n", "[frame]\nvertical = [0, 0, 2]\nhorizontal = [3, 0, 0]\n"));
  EXPECT_EQ(s.frame.vertical, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(s.frame.horizontal, Eigen::Vector3d(1, 0, 0));
  const Eigen::Matrix3d R = s.R_WN();
  EXPECT_EQ(R.col(0), Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(R.col(1), Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(R.col(2), Eigen::Vector3d(0, -1, 0));  // depth = horizontal × vertical = x × z = −y
  EXPECT_DOUBLE_EQ(R.determinant(), 1.0);
  EXPECT_EQ(s.MovingBody().origin_mm, Eigen::Vector3d(1, 2.5, -3));
}

// A scene that sets every key, with sources of all three kinds between the two variants.
std::string RichScene() {
  return "version = 1\n"
         "method = \"thesis\"\n"
         "[[body]]\n"
         "name = \"track\"\n"
         "fixed = true\n"
         "voxel_mm = 0.5\n"
         "shape = { track = { block = [24, 9, 15], width = 11, depth = 4.5 } }\n"
         "center_mm = [0.25, -1, 0]\n"
         "[[body]]\n"
         "name = \"talus\"\n"
         "voxel_mm = 0.5\n"
         "mesh = { file = \"${JOINTSYNTH_DATA}/talus.stl\", transform = { scale = 1.5, rotate_deg = [10, 20, 30], "
         "translate_mm = [1, 2, 3] } }\n"
         "origin = [1.5, 2.25, -3.125]\n"
         "[frame]\nvertical = [0, 0, 1]\nhorizontal = [0.6, 0.8, 0]\n"
         "[anatomy]\nsuperior = [0, 0, 1]\nanterior = [0, 1, 0]\nmedial = [1, 0, 0]\n"
         "[motion]\nstep = \"roll\"\nfrom = -10\nto = 10\nby = 2.5\ncriterion = \"contact_area\"\n"
         "area_over = \"moving\"\ninitial = { vertical = 3.0, horizontal = 0.1, depth = 0.1, pitch = 0.5, yaw = 0.7 }\n"
         "[contact_volume]\nv0_mm3 = 20.0\nstep_mm = -0.25\nmaximum_mm = 15.0\naccuracy_mm = 0.001\n"
         "[contact_area]\niso = 0.5\nfield_vox = 1.5\nperimeter = 18\n"
         "[optimizer]\ngradient_step = { horizontal = 0.3, pitch = 0.7 }\nline_step = 2.0\nline_accuracy = 0.05\n"
         "gradient_tol = 1e-4\nmax_iterations = 80\nscaled = false\n"
         "[exhaustive]\nyaw = { min = -70.0, max = 0.0, samples = 10 }\ndepth = { min = -1, max = 1, samples = 5 }\n";
}

TEST(SceneFile, PrintRoundTripIsAFixedPoint) {
  const SceneLoadOptions data = DataDirOption("/data");
  for (const std::string& toml :
       {RichScene(), Make(),
        Replace(Replace(RichScene(), "shape = { track = { block = [24, 9, 15], width = 11, depth = 4.5 } }\ncenter_mm = [0.25, -1, 0]",
                        "labels = { file = \"labels/ankle.nii.gz\", label = [4, 2] }"),
                "transform = { scale = 1.5, rotate_deg = [10, 20, 30], translate_mm = [1, 2, 3] }",
                "transform = { matrix = [[0, -1, 0, 5], [1, 0, 0, 6], [0, 0, 1, 7], [0, 0, 0, 1]] }")}) {
    const SceneSpec first = Parse(toml, "/work/scenes/rich.toml", data);
    const std::string printed = PrintSceneToml(first);
    const SceneSpec second = Parse(printed, "/work/scenes/rich.toml", data);
    EXPECT_EQ(PrintSceneToml(second), printed) << printed;
    EXPECT_EQ(SceneToJson(second), SceneToJson(first));
    // The re-read scene is the same scene (angles to round-off of the degree printing).
    EXPECT_EQ(second.motion.step, first.motion.step);
    EXPECT_NEAR(second.motion.by, first.motion.by, 1e-15);
    EXPECT_LT((second.motion.initial - first.motion.initial).norm(), 1e-15);
    EXPECT_EQ(second.ResolvedStep_mm(), first.ResolvedStep_mm());
  }
}

TEST(SceneFile, PrintShowsEveryResolvedKeyInFileUnits) {
  const std::string printed = PrintSceneToml(Parse(Make()));
  for (const char* line : {
           "\nversion = 1\n", "\nmethod = \"robust\"\n", "\n[[body]]\nname = \"floor\"\nfixed = true\nvoxel_mm = 1.0\n",
           "\nshape = { box = [8, 2, 8] }\ncenter_mm = [0.0, 0.0, 0.0]\nlattice = [8, 2, 8]\n",  // DefaultLattice
           "\norigin = \"centre_of_mass\"\n", "\n[frame]\nvertical = [0.0, 1.0, 0.0]\nhorizontal = [1.0, 0.0, 0.0]\n",
           "\nmedial = [-1.0, 0.0, 0.0]\n", "\nstep = \"horizontal\"\nfrom = -2.0\nto = 2.0\nby = 1.0\n",
           "\ncriterion = \"hamilton\"\narea_over = \"static\"\n",
           "\ninitial = { horizontal = 0.0, vertical = 0.0, depth = 0.0, roll = 0.0, pitch = 0.0, yaw = 0.0 }\n",
           "\nv0_mm3 = 1.0\nstep_mm = -0.5\nmaximum_mm = 20.0\naccuracy_mm = 0.005\n",  // step_mm = −0.5 voxel
           "\niso = 1.0\nfield_vox = 1.0\nperimeter = 26\n",
           "\ngradient_step = { depth = 0.5, roll = 1.0, pitch = 1.0, yaw = 1.0 }\n",  // mm, degrees
           "\nline_step = 1.0\nline_accuracy = 0.01\ngradient_tol = 0.001\nmax_iterations = 50\nscaled = true\n",
           "\n[exhaustive]\n"}) {
    EXPECT_NE(printed.find(line), std::string::npos) << "missing:\n" << line << "\nin:\n" << printed;
  }
  // The fixed body has no origin line; only the moving one does.
  EXPECT_EQ(printed.find("origin"), printed.rfind("origin"));

  // Degrees come back as the file wrote them, not as radians or with round-off noise.
  const std::string rich = PrintSceneToml(Parse(RichScene(), "/work/scenes/rich.toml", DataDirOption("/data")));
  for (const char* line : {"\nstep = \"roll\"\nfrom = -10.0\nto = 10.0\nby = 2.5\n",
                           "\ninitial = { horizontal = 0.1, vertical = 3.0, depth = 0.1, roll = 0.0, pitch = 0.5, yaw = 0.7 }\n",
                           "\ngradient_step = { horizontal = 0.3, depth = 0.5, pitch = 0.7, yaw = 1.0 }\n",
                           "\ndepth = { min = -1.0, max = 1.0, samples = 5 }\nyaw = { min = -70.0, max = 0.0, samples = 10 }\n",
                           "\nshape = { track = { block = [24, 9, 15], width = 11.0, depth = 4.5, length = 24.0 } }\n",  // whole block
                           "\nmesh = { file = \"/data/talus.stl\", transform = { matrix = [[",
                           "\norigin = [1.5, 2.25, -3.125]\n", "\nhorizontal = [0.6, 0.8, 0.0]\n"}) {
    EXPECT_NE(rich.find(line), std::string::npos) << "missing:\n" << line << "\nin:\n" << rich;
  }
}

TEST(SceneFile, JsonHasTheSameContent) {
  const nlohmann::json j = nlohmann::json::parse(SceneToJson(Parse(RichScene(), "/work/scenes/rich.toml", DataDirOption("/data"))));
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["method"], "thesis");
  ASSERT_EQ(j["body"].size(), 2u);
  EXPECT_EQ(j["body"][0]["name"], "track");
  EXPECT_EQ(j["body"][1]["mesh"]["file"], "/data/talus.stl");
  EXPECT_EQ(j["motion"]["by"], 2.5);
  EXPECT_EQ(j["motion"]["initial"]["yaw"], 0.7);
  EXPECT_EQ(j["contact_volume"]["step_mm"], -0.25);
  EXPECT_EQ(j["contact_area"]["perimeter"], 18);
  EXPECT_EQ(j["optimizer"]["scaled"], false);
  EXPECT_EQ(j["exhaustive"]["yaw"]["samples"], 10);
  // The mesh matrix: scale 1.5 times R_z(30°)·R_y(20°)·R_x(10°); its (2, 0) entry is −1.5·sin 20°.
  EXPECT_NEAR(j["body"][1]["mesh"]["transform"]["matrix"][2][0].get<double>(), -1.5 * std::sin(20 * kDeg), 1e-12);
  EXPECT_EQ(j["body"][1]["mesh"]["transform"]["matrix"][0][3], 1.0);
}

TEST(SceneFile, RepositoryScenesLoadAndRoundTrip) {
  // Every scene shipped in scenes/ (not scenes/real/, which needs the data) is valid.
  const std::filesystem::path dir = std::filesystem::path(JOINTSYNTH_SOURCE_DIR) / "scenes";
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    ++n;
    const Expected<SceneSpec> s = LoadSceneFile(entry.path());
    ASSERT_TRUE(s.ok()) << s.error().ToString();
    const std::string printed = PrintSceneToml(*s);
    EXPECT_EQ(PrintSceneToml(Parse(printed, entry.path())), printed) << entry.path();
    if (entry.path().filename() == "ellipsoid_in_track.toml") {
      const ShapeSpec& track = std::get<ShapeSource>(s->FixedBody().source).shape;
      EXPECT_EQ(track.kind, ShapeSpec::Kind::kTrack);
      EXPECT_EQ(track.size_vox, Eigen::Vector3d(40, 8, 21));
      EXPECT_EQ(track.track_width_vox, 11.0);
      EXPECT_EQ(track.track_depth_vox, 3.0);
      EXPECT_EQ(track.track_length_vox, 24.0);
    }
  }
  EXPECT_GT(n, 0);
}

TEST(SceneFile, LoadsFromDisk) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "jointsynth_scene_file_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "s.toml";
  {
    std::ofstream out(file);
    out << Replace(Make(), "shape = { box = [2, 2, 2] }\ncenter_mm = [0, 3, 0]", "mesh = { file = \"m.stl\" }");
  }
  const Expected<SceneSpec> s = LoadSceneFile(file);
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  EXPECT_EQ(s->file, file);
  EXPECT_EQ(std::get<MeshSource>(s->MovingBody().source).file, dir / "m.stl");
  std::filesystem::remove_all(dir);
}

// The decimals of `from` and `by` as written are kept with the parsed motion, so that path.csv,
// transforms.csv, compare.csv and .pvd print the step values as the scene wrote them.
TEST(SceneFileMotion, KeepsTheDecimalsOfFromAndBy) {
  const SceneSpec a = Parse(Make());
  EXPECT_EQ(a.motion.value_decimals, 0);  // from = -2.0, by = 1.0
  const SceneSpec b =
      Parse(Replace(Replace(Make(), "from = -2.0", "from = -0.7"), "by = 1.0", "by = 0.1"));
  EXPECT_EQ(b.motion.value_decimals, 1);
  EXPECT_EQ(b.motion.StepValueInFileUnit(b.motion.from + 7 * b.motion.by), 0.0);
  const SceneSpec c = Parse(Replace(Replace(Replace(Make(), "step = \"horizontal\"", "step = \"roll\""),
                                            "from = -2.0", "from = -7.5"), "by = 1.0", "by = 2.5"));
  EXPECT_EQ(c.motion.value_decimals, 1);
  EXPECT_EQ(c.motion.StepValueInFileUnit(c.motion.from + 1 * c.motion.by), -5.0);
  EXPECT_EQ(c.motion.StepValueInFileUnit(c.motion.from + 4 * c.motion.by), 2.5);
  // The printed scene reads back with the same count.
  const SceneSpec d = Parse(PrintSceneToml(c));
  EXPECT_EQ(d.motion.value_decimals, 1);
}

// Found by tests/fuzz (fuzz_scene): toml++ 3.3.0 reaches __builtin_unreachable() on a code point in
// U+00A1…U+0499 or U+2DFE…U+31F7 outside a string (voxel/toml/toml_precheck.h). Such a file is an
// error naming its line; the same characters inside strings and comments stay accepted.
TEST(SceneFile, NonAsciiOutsideStringsIsALineErrorFoundByFuzzing) {
  for (const char* bad : {"\xc2\xa7", "\xc3\xa9", "\xe3\x80\x81", "\xd0\x96"}) {  // § é 、 Ж
    const Expected<SceneSpec> s =
        ParseSceneString(Make("", std::string("[optimizer]\nmax_iterations = 5") + bad + "\n"), "scenes/x.toml");
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_EQ(s.error().file, "scenes/x.toml");
    EXPECT_EQ(s.error().line, 18) << s.error().ToString();
    EXPECT_NE(s.error().message.find("non-ASCII"), std::string::npos) << s.error().ToString();
  }
  // The second finding: inside a malformed bare value toml++ tests every character, quotes included.
  const Expected<SceneSpec> value =
      ParseSceneString(Make("", "[optimizer]\nmax_iterations = 005/x\"${JOINTSYNTH_DATA\xc3\x97\n"), "scenes/x.toml");
  ASSERT_FALSE(value.ok());
  EXPECT_EQ(value.error().line, 18) << value.error().ToString();
  EXPECT_NE(value.error().message.find("non-ASCII"), std::string::npos) << value.error().ToString();
  const Expected<SceneSpec> ok = ParseSceneString(
      Replace(Make("# a 2\xc3\x97" "2\xc3\x97" "2 cube, \xe3\x80\x81\n"), "name = \"cube\"", "name = \"cube \xc2\xa7 \xe3\x80\x81\""),
      "scenes/x.toml");
  ASSERT_TRUE(ok.ok()) << ok.error().ToString();
  EXPECT_EQ(ok->MovingBody().name, "cube \xc2\xa7 \xe3\x80\x81");
}

// ---------------------------------------------------------------------------------------------------
// The congruence criterion's keys: each bad value is one error naming the file, the line and the key.

constexpr const char* kCongruenceScene = R"(version = 1
[[body]]
name = "plate"
fixed = true
voxel_mm = 1.0
shape = { box = [20, 4, 20] }
[[body]]
name = "ball"
voxel_mm = 1.0
shape = { sphere = 8 }
center_mm = [0.0, 6.5, 0.0]
[motion]
step = "yaw"
from = 0.0
to = 1.0
by = 1.0
criterion = "congruence"
[congruence]
layer = "uniform"
cartilage_mm = 1.5
[load]
load_mm3 = 28.0
direction = [0.0, -1.0, 0.0]
)";

std::string WithCongruence(const std::string& replace, const std::string& with) {
  std::string toml = kCongruenceScene;
  const size_t at = toml.find(replace);
  EXPECT_NE(at, std::string::npos) << replace;
  return toml.replace(at, replace.size(), with);
}

TEST(SceneFileErrors, CongruenceKeysAreCheckedAndNamed) {
  const SceneSpec good = Parse(kCongruenceScene);
  EXPECT_EQ(good.motion.criterion, Criterion::kCongruence);
  EXPECT_EQ(good.congruence.layer, CongruenceSpec::Layer::kUniform);
  ASSERT_TRUE(good.load.direction_W.has_value());
  EXPECT_EQ(*good.load.direction_W, Eigen::Vector3d(0, -1, 0));
  struct Case {
    const char* replace;
    const char* with;
    const char* expected_start;  // the message's start: file:line: field
  };
  const Case cases[] = {
      {"cartilage_mm = 1.5", "cartilage_mm = 0.0", "scenes/x.toml:20: congruence.cartilage_mm: "},
      {"cartilage_mm = 1.5", "cartilage_mm = nan", "scenes/x.toml:20: congruence.cartilage_mm: "},
      {"layer = \"uniform\"", "layer = \"foam\"", "scenes/x.toml:19: congruence.layer: "},
      {"cartilage_mm = 1.5", "cartilage_mm = 1.5\nonset_mm = 0.9", "scenes/x.toml:21: congruence.onset_mm: "},
      {"cartilage_mm = 1.5", "cartilage_mm = 1.5\nthickness_offset_mm = 6.0",
       "scenes/x.toml:21: congruence.thickness_offset_mm: "},
      {"load_mm3 = 28.0", "load_mm3 = -1.0", "scenes/x.toml:22: load.load_mm3: "},
      {"load_mm3 = 28.0", "load_mm3 = inf", "scenes/x.toml:22: load.load_mm3: "},
      {"direction = [0.0, -1.0, 0.0]", "direction = [0.0, 0.0, 0.0]", "scenes/x.toml:23: load.direction: "},
      {"direction = [0.0, -1.0, 0.0]", "direction = \"down\"", "scenes/x.toml:23: load.direction: "},
      {"direction = [0.0, -1.0, 0.0]", "direction = [0.0, -1.0, 0.0]\nlateral_stiffness = -0.1",
       "scenes/x.toml:24: load.lateral_stiffness: "},
      {"direction = [0.0, -1.0, 0.0]", "direction = [0.0, -1.0, 0.0]\nmaximum_mm = 0.0",
       "scenes/x.toml:24: load.maximum_mm: "},
      {"load_mm3 = 28.0", "load_mm3 = 28.0\nspeed = 1", "scenes/x.toml:23: load.speed: unknown key"},
      // The other criteria's keys are refused with this one ...
      {"[load]", "[contact_volume]\nv0_mm3 = 3.0\n[load]", "scenes/x.toml:21: contact_volume"},
      {"criterion = \"congruence\"", "criterion = \"congruence\"\nrestraint_mm = 2.0",
       "scenes/x.toml:18: motion.restraint_mm: "},
      // ... and its sections without it.
      {"criterion = \"congruence\"", "criterion = \"hamilton\"", "scenes/x.toml:18: congruence"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.with));
    const std::string error = ErrorOf(WithCongruence(c.replace, c.with));
    EXPECT_STARTS_WITH(error, std::string(c.expected_start));
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
  // The thesis method has no congruence criterion.
  const std::string thesis = ErrorOf(std::string("method = \"thesis\"\n") + kCongruenceScene);
  EXPECT_STARTS_WITH(thesis, std::string("scenes/x.toml:"));
  EXPECT_NE(thesis.find("congruence"), std::string::npos) << thesis;
}

}  // namespace
}  // namespace jointsynth
