// Tests sim/scene/joint_scene.h (a scene from two bones) and its V0 rule, sim/search/press_v0.h.
//  - Synthetic bones with known axes (boxes written as meshes in the test, and a label map): the
//    derived [anatomy] and [frame] against the analytic axes, for both frame choices;
//  - a left foot (the right one mirrored in x) gives the mirrored axes and the same press;
//  - the press rule against a brute-force press in the test (both methods' volume models);
//  - the written file loads, reproduces its V0, and prints to a fixed point; portable paths;
//  - bad input gives one Error naming the flag;
//  - RealJointScene: the generated JMA and Lenz scenes equal the committed scenes/real files (JOINTSYNTH_DATA).
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sim/scene/joint_scene.h"
#include "tests/support/warning_guard.h"
#include "sim/scene/scene.h"
#include "sim/scene/scene_file.h"
#include "sim/search/contact_evaluator.h"
#include "sim/search/press_v0.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

/// An OBJ of the box with half-extents `half` about `centre`, edges along R's columns, outward faces.
void WriteBoxObj(const fs::path& file, const Eigen::Vector3d& centre, const Eigen::Matrix3d& R,
                 const Eigen::Vector3d& half, bool mirror_x = false, bool with_nan = false) {
  std::ofstream out(file);
  const Eigen::Vector3d flip(mirror_x ? -1 : 1, 1, 1);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                                 (i & 4) ? half.z() : -half.z());
    const Eigen::Vector3d p = flip.cwiseProduct(centre + R * corner);
    if (with_nan && i == 3) out << "v nan 0 0\n";
    else out << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    // A mirror turns the faces inside out: reverse them to keep them outward.
    if (mirror_x) out << "f " << q[3] + 1 << " " << q[2] + 1 << " " << q[1] + 1 << " " << q[0] + 1 << "\n";
    else out << "f " << q[0] + 1 << " " << q[1] + 1 << " " << q[2] + 1 << " " << q[3] + 1 << "\n";
  }
}

// The synthetic joint: a "calcaneus" box 60 × 20 × 30 mm whose long edge runs along u (pitched 20°
// up towards anterior −y, turned 15° about z), and an axis-aligned "talus" box on top of it,
// offset anteriorly. Analytic: anterior = u projected on the x-y plane, signed towards the talus.
const Eigen::Vector3d kCalcHalf(30, 10, 15), kTalusHalf(12, 10, 8);
const double kPitchDeg = 20, kTurnDeg = 15;

Eigen::Matrix3d CalcRotation() {
  // Long edge (box x) → u; box y → the mediolateral direction; box z → completes.
  const double p = kPitchDeg * M_PI / 180, t = kTurnDeg * M_PI / 180;
  const Eigen::Vector3d u(std::sin(t) * std::cos(p), -std::cos(t) * std::cos(p), std::sin(p));  // anterior −y, rising
  const Eigen::Vector3d m = Eigen::Vector3d::UnitZ().cross(u).normalized();
  Eigen::Matrix3d R;
  R.col(0) = u;
  R.col(1) = m;
  R.col(2) = u.cross(m);
  return R;
}
Eigen::Vector3d AnalyticAnterior() {
  Eigen::Vector3d u = CalcRotation().col(0);
  u.z() = 0;
  return u.normalized();
}
const Eigen::Vector3d kTalusCentre(0, -8, 40);  // its bottom, z = 32, clears the calcaneus (z < 24.5)

class JointSceneTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // The press rule's first touch is a V0 search with a vanishing V0 (sim/search/press_v0.h), whose D
    // is below the search's accuracy by construction; its f is never used.
    JOINTSYNTH_ALLOW_WARNINGS(Warning::kDFloor);
    dir_ = fs::temp_directory_path() / ("joint_scene_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    WriteBoxObj(dir_ / "calc.obj", Eigen::Vector3d::Zero(), CalcRotation(), kCalcHalf);
    WriteBoxObj(dir_ / "talus.obj", kTalusCentre, Eigen::Matrix3d::Identity(), kTalusHalf);
    WriteBoxObj(dir_ / "calc_left.obj", Eigen::Vector3d::Zero(), CalcRotation(), kCalcHalf, true);
    WriteBoxObj(dir_ / "talus_left.obj", kTalusCentre, Eigen::Matrix3d::Identity(), kTalusHalf, true);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  JointSceneOptions Options(const std::string& fixed = "calc.obj", const std::string& moving = "talus.obj") const {
    JointSceneOptions o;
    o.fixed = {dir_ / fixed, {}};
    o.moving = {dir_ / moving, {}};
    o.voxel_mm = 1.0;
    // The boxes lie 4.5 mm apart (no facets for the congruence load): these tests are about the axes
    // and the V0 rule, so Hamilton's criterion; CongruenceLoadsAlongTheFacetNormal covers the default.
    o.criterion = Criterion::kHamilton;
    return o;
  }
  fs::path dir_;
};

TEST_F(JointSceneTest, DerivedAxesMatchTheAnalyticBoxAxes) {
  for (const FrameChoice frame : {FrameChoice::kAnatomy, FrameChoice::kScanner}) {
    SCOPED_TRACE(frame == FrameChoice::kAnatomy ? "anatomy" : "scanner");
    JointSceneOptions o = Options();
    o.frame = frame;
    const Expected<JointScene> js = MakeJointScene(o, &MeasurePressV0);
    ASSERT_TRUE(js.ok()) << js.error().ToString();
    const AnatomicalFrame& a = js->spec.anatomy;
    const Eigen::Vector3d A = AnalyticAnterior(), S = Eigen::Vector3d::UnitZ(), M = S.cross(A);
    EXPECT_NEAR(a.superior_W.dot(S), 1.0, 1e-12);
    // The voxelised box's principal axis is its long edge to a fraction of a degree.
    EXPECT_GT(a.anterior_W.normalized().dot(A), std::cos(0.5 * M_PI / 180)) << a.anterior_W.transpose();
    EXPECT_GT(a.medial_W.normalized().dot(M), std::cos(0.5 * M_PI / 180)) << a.medial_W.transpose();
    EXPECT_NEAR(js->axes.long_axis_pitch_deg, kPitchDeg, 0.5);
    EXPECT_NEAR(js->axes.long_axis_sd_mm, 60 / std::sqrt(12.0), 0.1);  // a uniform 60 mm edge
    EXPECT_NEAR(js->spec.frame.vertical.dot(S), 1.0, 1e-12);
    if (frame == FrameChoice::kAnatomy) {
      EXPECT_LT((js->spec.frame.horizontal - a.medial_W).norm(), 1e-12);
      // Depth = horizontal × vertical = anterior for a right foot: yaw turns about anterior.
      EXPECT_GT(js->spec.R_WN().col(2).dot(A), std::cos(0.5 * M_PI / 180));
    } else {
      EXPECT_EQ(js->spec.frame.horizontal, Eigen::Vector3d::UnitX());  // medial ≈ (0.97, 0.26, 0)
    }
    // The moving body's centroid is the talus box's centre within half a voxel per axis (its faces
    // fall on voxel centres here), and exactly the scene's rotation origin (grid.h's own centroid).
    EXPECT_LE((js->moving_moments.centroid_W_mm - kTalusCentre).cwiseAbs().maxCoeff(), 0.5 + 1e-9);
    Expected<Scene> scene = BuildScene(js->spec);
    ASSERT_TRUE(scene.ok());
    EXPECT_LT((js->moving_moments.centroid_W_mm - scene->origin_W_mm).norm(), 1e-9);
    EXPECT_EQ(js->spec.motion.step, Dof::kYaw);
    EXPECT_NEAR(js->spec.motion.from * 180 / M_PI, -12, 1e-12);
    EXPECT_NEAR(js->spec.motion.to * 180 / M_PI, 12, 1e-12);
    EXPECT_NEAR(js->spec.motion.by * 180 / M_PI, 1, 1e-12);
  }
}

// OpenSim's convention: +y superior, +x anterior, +z right (lateral for a right foot). Axis-aligned
// boxes: the calcaneus long along x, the talus above (+y) and anterior (+x) of it.
TEST_F(JointSceneTest, SuperiorAlongYGivesTheOpenSimAxes) {
  WriteBoxObj(dir_ / "calc_y.obj", Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d(30, 8, 10));
  WriteBoxObj(dir_ / "talus_y.obj", Eigen::Vector3d(10, 20, 0), Eigen::Matrix3d::Identity(), Eigen::Vector3d(10, 8, 8));
  JointSceneOptions o = Options("calc_y.obj", "talus_y.obj");
  o.superior = Eigen::Vector3d(0, 2, 0);  // any length
  const Expected<JointScene> js = MakeJointScene(o, &MeasurePressV0);
  ASSERT_TRUE(js.ok()) << js.error().ToString();
  EXPECT_LT((js->spec.anatomy.superior_W - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((js->spec.anatomy.anterior_W - Eigen::Vector3d::UnitX()).norm(), 1e-6);
  EXPECT_LT((js->spec.anatomy.medial_W - Eigen::Vector3d(0, 0, -1)).norm(), 1e-6);  // y × x = −z
  EXPECT_LT((js->spec.frame.vertical - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((js->spec.frame.horizontal - Eigen::Vector3d::UnitZ()).norm(), 1e-12);  // the positive axis nearest medial
  // The talus box's bottom (y = 12) is 4 mm above the calcaneus's top (y = 8): pressed along −y.
  EXPECT_GT(js->press.first_overlap_mm, 3.0);
  EXPECT_LT(js->press.first_overlap_mm, 4.5);
  EXPECT_NE(js->toml.find("--superior 0,2,0"), std::string::npos);
}

TEST_F(JointSceneTest, LeftFootIsTheMirroredRightFoot) {
  JointSceneOptions r = Options();
  r.frame = FrameChoice::kAnatomy;
  const Expected<JointScene> right = MakeJointScene(r, &MeasurePressV0);
  JointSceneOptions o = Options("calc_left.obj", "talus_left.obj");
  o.side = FootSide::kLeft;
  o.frame = FrameChoice::kAnatomy;
  const Expected<JointScene> left = MakeJointScene(o, &MeasurePressV0);
  ASSERT_TRUE(right.ok()) << right.error().ToString();
  ASSERT_TRUE(left.ok()) << left.error().ToString();
  const Eigen::Vector3d P(-1, 1, 1);  // the mirror x → −x
  EXPECT_LT((left->spec.anatomy.anterior_W - P.cwiseProduct(right->spec.anatomy.anterior_W)).norm(), 1e-3);
  EXPECT_LT((left->spec.anatomy.medial_W - P.cwiseProduct(right->spec.anatomy.medial_W)).norm(), 1e-3);
  // Medial points the other way in the world, but is medial for each foot: towards the talus's
  // medial side, which for these boxes is the same side of the long axis mirrored.
  EXPECT_LT(left->spec.anatomy.medial_W.dot(right->spec.anatomy.medial_W), 0.0);
  EXPECT_LT((left->spec.frame.horizontal - left->spec.anatomy.medial_W).norm(), 1e-12);
  // --frame anatomy: depth = horizontal × vertical is anterior for the right foot, posterior for the
  // left, so that a positive yaw is the same anatomical rotation on both sides (mirror images).
  EXPECT_GT(right->spec.R_WN().col(2).dot(right->spec.anatomy.anterior_W), 0.999);
  EXPECT_LT(left->spec.R_WN().col(2).dot(left->spec.anatomy.anterior_W), -0.999);
  // The press is a property of the shapes, which are mirror images (the voxel lattice is not
  // mirrored exactly: the 1 mm voxels sample the two boxes differently, hence 0.15 voxel).
  EXPECT_NEAR(left->press.first_overlap_mm, right->press.first_overlap_mm, 0.15);
  EXPECT_NEAR(left->press.volume_mm3, right->press.volume_mm3, 0.1 * right->press.volume_mm3);
}

TEST_F(JointSceneTest, PressRuleMatchesABruteForcePress) {
  for (const Method method : {Method::kRobust, Method::kThesis}) {
    SCOPED_TRACE(method == Method::kRobust ? "robust" : "thesis");
    JointSceneOptions o = Options();
    o.method = method;
    const Expected<JointScene> js = MakeJointScene(o, &MeasurePressV0);
    ASSERT_TRUE(js.ok()) << js.error().ToString();
    Expected<Scene> scene = BuildScene(js->spec);
    ASSERT_TRUE(scene.ok()) << scene.error().ToString();
    const ContactModel model(*scene);
    ContactEvaluator evaluator(model);
    const auto V = [&](double press_mm) {
      PoseVector pose = PoseVector::Zero();
      pose[1] = -press_mm;
      return evaluator.Overlap_mm3(pose);
    };
    // Brute force: lower the talus in 0.01 mm steps until it first overlaps.
    const double step = 0.01;
    double d_lo = 0;
    ASSERT_EQ(V(0), 0.0);
    int k = 1;
    for (; k < 2000 && V(k * step) == 0; ++k) d_lo = k * step;
    ASSERT_LT(k, 2000);
    const double d_hi = k * step;
    EXPECT_GE(js->press.first_overlap_mm, d_lo - 1e-3);
    EXPECT_LE(js->press.first_overlap_mm, d_hi + 1e-3);
    // V is non-decreasing in the press, so V at d₀ + 1 lies between its values at the bracket + 1.
    EXPECT_GE(js->press.volume_mm3, V(d_lo + 1.0 - 1e-3) - 1e-9);
    EXPECT_LE(js->press.volume_mm3, V(d_hi + 1.0 + 1e-3) + 1e-9);
    EXPECT_GT(js->press.volume_mm3, 0.0);
    // The scene's V0 is that volume to 3 significant digits.
    EXPECT_NEAR(js->spec.contact_volume.v0_mm3, js->press.volume_mm3, 0.005 * js->press.volume_mm3);
    EXPECT_EQ(js->spec.method, method);
  }
}

TEST_F(JointSceneTest, WrittenFileLoadsReproducesItsV0AndPrintsToAFixedPoint) {
  JointSceneOptions o = Options();
  o.data_dir = dir_;
  const Expected<JointScene> js = MakeJointScene(o, &MeasurePressV0);
  ASSERT_TRUE(js.ok()) << js.error().ToString();
  // Portable paths and the command in the header.
  EXPECT_NE(js->toml.find("mesh = { file = \"${JOINTSYNTH_DATA}/calc.obj\" }"), std::string::npos) << js->toml;
  EXPECT_NE(js->toml.find("# Made by jointsynth joint-scene"), std::string::npos);
  EXPECT_NE(js->toml.find("jointsynth joint-scene --fixed '${JOINTSYNTH_DATA}/calc.obj' --moving "
                          "'${JOINTSYNTH_DATA}/talus.obj' --side right --voxel-mm 1 --criterion hamilton --out scene.toml"),
            std::string::npos)
      << js->toml;
  // Deterministic: the same inputs give the same text.
  const Expected<JointScene> again = MakeJointScene(o, &MeasurePressV0);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->toml, js->toml);

  const fs::path file = dir_ / "scene.toml";
  std::ofstream(file) << js->toml;
  SceneLoadOptions load;
  load.data_dir = dir_;
  Expected<Scene> scene = LoadScene(file, load);
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const SceneSpec& s = scene->spec;
  EXPECT_EQ(s.method, Method::kRobust);
  EXPECT_EQ(s.contact_volume.v0_mm3, js->spec.contact_volume.v0_mm3);
  EXPECT_LT((s.anatomy.anterior_W - js->axes.anatomy.anterior_W).norm(), 1e-6);
  EXPECT_LT((s.anatomy.medial_W - js->axes.anatomy.medial_W).norm(), 1e-6);
  EXPECT_LT((s.frame.horizontal - js->axes.frame.horizontal).norm(), 1e-6);
  EXPECT_EQ(s.motion.step, Dof::kYaw);
  EXPECT_DOUBLE_EQ(s.motion.by, js->spec.motion.by);
  EXPECT_EQ(s.motion.initial, js->spec.motion.initial);
  EXPECT_EQ(std::get<MeshSource>(s.MovingBody().source).file, dir_ / "talus.obj");
  EXPECT_FALSE(s.MovingBody().origin_mm.has_value());
  // The loaded scene reproduces the press that set its V0.
  const Expected<PressMeasurement> press = MeasurePressV0(*scene, 1.0);
  ASSERT_TRUE(press.ok());
  EXPECT_NEAR(press->first_overlap_mm, js->press.first_overlap_mm, 1e-6);
  EXPECT_NEAR(press->volume_mm3, js->press.volume_mm3, 1e-6 * js->press.volume_mm3);
  // Print → parse → print is a fixed point, and the keys left out took their defaults.
  const std::string printed = PrintSceneToml(s);
  const Expected<SceneSpec> reparsed = ParseSceneString(printed, file);
  ASSERT_TRUE(reparsed.ok()) << reparsed.error().ToString();
  EXPECT_EQ(PrintSceneToml(*reparsed), printed);
  EXPECT_EQ(s.contact_volume.maximum_mm, ContactVolumeSpec{}.maximum_mm);
}

TEST_F(JointSceneTest, PrintOptionsDefaultToTheResolvedPrint) {
  Expected<SceneSpec> spec = LoadSceneFile(fs::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "two_cubes.toml");
  ASSERT_TRUE(spec.ok()) << spec.error().ToString();
  spec->contact_volume.v0_mm3 = 2.5;
  EXPECT_EQ(PrintSceneToml(*spec, ScenePrintOptions{}), PrintSceneToml(*spec));
  ScenePrintOptions only;
  only.keys = {"version", "contact_volume.v0_mm3"};
  only.comments = {{"contact_volume.v0_mm3", "why"}, {"contact_volume", "a section"}};
  only.header = {"top"};
  EXPECT_EQ(PrintSceneToml(*spec, only),
            "# top\nversion = 1\n\n# a section\n[contact_volume]\nv0_mm3 = 2.5  # why\n")
      << PrintSceneToml(*spec, only);
}

TEST_F(JointSceneTest, LabelMapBonesGiveTheAxesOfTheirVoxels) {
  // Two axis-aligned boxes of labels 2 (calcaneus, long along y) and 5 (talus above, at −y).
  LabelImage image;
  image.geometry.dims = Eigen::Vector3i(30, 70, 50);
  image.geometry.spacing_mm = Eigen::Vector3d::Ones();
  image.geometry.origin_mm = Eigen::Vector3d(-15, -35, -20);
  image.data.assign(image.geometry.size(), 0);
  for (int k = 0; k < 50; ++k)
    for (int j = 0; j < 70; ++j)
      for (int i = 0; i < 30; ++i) {
        if (i >= 5 && i < 25 && j >= 5 && j < 65 && k >= 5 && k < 20) image.at(i, j, k) = 2;
        if (i >= 8 && i < 22 && j >= 10 && j < 30 && k >= 23 && k < 35) image.at(i, j, k) = 5;
      }
  const fs::path map = dir_ / "bones.nii.gz";
  ASSERT_TRUE(WriteLabelImage(image, map.string()).ok());
  const Expected<BoneInput> fixed = ParseBoneArgument(map.string() + ":2", "--fixed", std::nullopt);
  const Expected<BoneInput> moving = ParseBoneArgument(map.string() + ":5", "--moving", std::nullopt);
  ASSERT_TRUE(fixed.ok() && moving.ok());
  EXPECT_EQ(fixed->labels, std::vector<int>{2});
  JointSceneOptions o;
  o.fixed = *fixed;
  o.moving = *moving;
  o.voxel_mm = 1.0;
  o.side = FootSide::kLeft;
  o.criterion = Criterion::kHamilton;  // the labels lie 3 mm apart
  const Expected<JointScene> js = MakeJointScene(o, &MeasurePressV0);
  ASSERT_TRUE(js.ok()) << js.error().ToString();
  // Long axis y, the talus at lower j = −y: anterior −y; left foot: medial = anterior × superior = −x.
  EXPECT_LT((js->spec.anatomy.anterior_W - Eigen::Vector3d(0, -1, 0)).norm(), 1e-6);
  EXPECT_LT((js->spec.anatomy.medial_W - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-6);
  // The gap is 3 voxel layers (k = 20, 21, 22): the thesis kernel touches once centres are within a
  // voxel, the smooth V once the talus reaches half a voxel outside the calcaneus's smooth surface.
  EXPECT_GT(js->press.first_overlap_mm, 1.0);
  EXPECT_LT(js->press.first_overlap_mm, 3.5);
  EXPECT_NE(js->toml.find("labels = { file = \"" + map.string() + "\", label = [5] }"), std::string::npos) << js->toml;
  // A label the map does not hold.
  o.moving.labels = {7};
  const Expected<JointScene> absent = MakeJointScene(o, &MeasurePressV0);
  ASSERT_FALSE(absent.ok());
  EXPECT_EQ(absent.error().field, "--moving");
  EXPECT_NE(absent.error().message.find("7"), std::string::npos) << absent.error().ToString();
}

// The default criterion on a joint with a 1 mm gap: an axis-aligned "calcaneus" slab under the talus box
// (its footprint inside the slab's top). The talus samples within facet_gap_mm = 2 mm of the slab are its
// bottom face (outward normal −z) and the lowest 2 mm of its four sides, whose normals cancel in opposite
// pairs: the area-weighted mean normal is −z, towards the calcaneus. The written scene has [congruence] and
// [load], no V0, and loads.
TEST_F(JointSceneTest, CongruenceLoadsAlongTheFacetNormal) {
  // The slab's long edge is x and the talus sits 8 mm along it (anterior = +x).
  WriteBoxObj(dir_ / "slab.obj", Eigen::Vector3d(0, -8, 24), Eigen::Matrix3d::Identity(), Eigen::Vector3d(30, 25, 7));
  WriteBoxObj(dir_ / "talus_near.obj", Eigen::Vector3d(8, -8, 40), Eigen::Matrix3d::Identity(), kTalusHalf);
  // The slab's top is z = 31, the talus's bottom z = 32.
  JointSceneOptions o = Options("slab.obj", "talus_near.obj");
  o.criterion = Criterion::kCongruence;
  const Expected<JointScene> js = MakeJointScene(o, &MeasurePressV0);
  ASSERT_TRUE(js.ok()) << js.error().ToString();
  EXPECT_GT(js->load_direction_W.dot(-Eigen::Vector3d::UnitZ()), std::cos(1.0 * M_PI / 180))
      << js->load_direction_W.transpose();
  // The bottom face's 24 x 20 mm = 480 mm2 plus at most the sides' lowest 2 mm (4 x 2 x 22 mm on average),
  // give or take the voxel surface's staircase.
  EXPECT_GT(js->facet_area_mm2, 0.8 * 480);
  EXPECT_LT(js->facet_area_mm2, 1.25 * (480 + 2 * 2 * (24 + 20)));
  EXPECT_EQ(js->spec.motion.criterion, Criterion::kCongruence);
  EXPECT_EQ(js->toml.find("v0_mm3"), std::string::npos) << js->toml;
  EXPECT_NE(js->toml.find("[load]"), std::string::npos) << js->toml;
  EXPECT_NE(js->toml.find("[congruence]"), std::string::npos) << js->toml;
  const fs::path file = dir_ / "congruence.toml";
  std::ofstream(file) << js->toml;
  SceneLoadOptions load;
  load.data_dir = dir_;
  const Expected<Scene> scene = LoadScene(file, load);
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  EXPECT_EQ(scene->spec.motion.criterion, Criterion::kCongruence);
}

TEST_F(JointSceneTest, BadInputIsOneErrorNamingTheFlag) {
  WriteBoxObj(dir_ / "nan.obj", kTalusCentre, Eigen::Matrix3d::Identity(), kTalusHalf, false, true);
  const auto error_of = [&](const JointSceneOptions& o) {
    const Expected<JointScene> js = MakeJointScene(o, &MeasurePressV0);
    EXPECT_FALSE(js.ok());
    return js.ok() ? Error{} : js.error();
  };
  EXPECT_EQ(error_of(Options("missing.obj")).field, "--fixed");
  const Error nan = error_of(Options("calc.obj", "nan.obj"));
  EXPECT_EQ(nan.field, "--moving");
  EXPECT_NE(nan.message.find("nan.obj"), std::string::npos) << nan.ToString();
  JointSceneOptions o = Options();
  o.superior = Eigen::Vector3d::Zero();
  EXPECT_EQ(error_of(o).field, "--superior");
  o = Options();
  o.superior = CalcRotation().col(0);  // superior along the long axis: anterior is undefined
  EXPECT_EQ(error_of(o).field, "--fixed");
  o = Options();
  o.by = -1 * M_PI / 180;
  EXPECT_EQ(error_of(o).field, "--by");
  o = Options();
  o.step = Dof::kX;
  EXPECT_EQ(error_of(o).field, "--step");  // a translation needs its range
  for (const Error& e : {error_of(Options("missing.obj")), nan})
    EXPECT_EQ(e.ToString().find('\n'), std::string::npos) << e.ToString();
  EXPECT_FALSE(ParseBoneArgument("", "--fixed", std::nullopt).ok());
  EXPECT_FALSE(ParseBoneArgument("a.nii.gz:0", "--fixed", std::nullopt).ok());
  EXPECT_FALSE(ParseBoneArgument("a.nii.gz:3,3", "--fixed", std::nullopt).ok());
  const Expected<BoneInput> two = ParseBoneArgument("a.nii.gz:3,4", "--fixed", std::nullopt);
  ASSERT_TRUE(two.ok());
  EXPECT_EQ(two->labels, (std::vector<int>{3, 4}));
  const Expected<BoneInput> windows = ParseBoneArgument("C:mesh.stl", "--fixed", std::nullopt);
  ASSERT_TRUE(windows.ok());
  EXPECT_TRUE(windows->labels.empty());
  // A label map whose labels are missing or not labels is named as one, never read as a mesh with
  // the extension ".gz:talus" ("unknown mesh extension").
  const auto message_of = [](const std::string& text) {
    const Expected<BoneInput> b = ParseBoneArgument(text, "--moving", std::nullopt);
    EXPECT_FALSE(b.ok()) << text;
    if (b.ok()) return std::string();
    EXPECT_EQ(b.error().field, "--moving");
    return b.error().message;
  };
  EXPECT_EQ(message_of("a.nii.gz:talus"), "expected label values from 1 to 65535 after ':' in 'a.nii.gz:talus', got 'talus'");
  EXPECT_EQ(message_of("a.nii.gz:"), "expected label values from 1 to 65535 after ':' in 'a.nii.gz:', got nothing");
  EXPECT_EQ(message_of("maps/A.NRRD:-1"), "expected label values from 1 to 65535 after ':' in 'maps/A.NRRD:-1', got '-1'");
  EXPECT_EQ(message_of("a.mha: 3"), "expected label values from 1 to 65535 after ':' in 'a.mha: 3', got ' 3'");
  EXPECT_EQ(message_of("bones.nii.gz"),
            "'bones.nii.gz' is a volume; a label map needs the bone's labels: FILE:LABEL[,LABEL] (e.g. 'bones.nii.gz:3')");
  for (const std::string& text : {std::string("a.nii.gz:talus"), std::string("a.nii"), std::string("a.nhdr:x,y")})
    EXPECT_EQ(message_of(text).find("mesh extension"), std::string::npos) << text;
  // A 309-digit label is shown by its first digits and its length, not echoed whole.
  const std::string digits = "1" + std::string(308, '0');
  const std::string long_label = message_of("a.nii.gz:" + digits);
  EXPECT_NE(long_label.find("(309 characters)"), std::string::npos) << long_label;
  EXPECT_EQ(long_label.find(digits), std::string::npos);
  EXPECT_LT(long_label.size(), 250u) << long_label;
  // Meshes keep their extension check (a path with a colon in it, too).
  const Expected<BoneInput> mesh = ParseBoneArgument("dir:x/talus.stl", "--moving", std::nullopt);
  ASSERT_TRUE(mesh.ok());
  EXPECT_TRUE(mesh->labels.empty());
}

// ---- the committed real scenes are what joint-scene makes ------------------------------------

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct RealCase {
  const char* scene;
  const char* fixed;
  const char* moving;
  FootSide side;
  Criterion criterion = Criterion::kCongruence;
};
constexpr const char* kNorm01Calc = "jma-subtalar-walk/Norm_01/Norm_01_Calcaneus_Right.stl";
constexpr const char* kNorm01Talus = "jma-subtalar-walk/Norm_01/Norm_01_Talus.stl";
constexpr const char* kNorm03Calc = "jma-subtalar-walk/Norm_03/Norm_03_Calcaneus_Right.stl";
constexpr const char* kNorm03Talus = "jma-subtalar-walk/Norm_03/Norm_03_Talus.stl";
constexpr const char* kNonTar04Calc = "jma-subtalar-walk/NonTAR_04/NonTAR_04_Calcaneus_Right.stl";
constexpr const char* kNonTar04Talus = "jma-subtalar-walk/NonTAR_04/NonTAR_04_Talus.stl";
constexpr const char* kLenzCalc = "lenz-subtalar-static-ksbl05/KSBL_Left_05_Calcaneus_groomed.vtk";
constexpr const char* kLenzTalus = "lenz-subtalar-static-ksbl05/KSBL_Left_05_Talus_groomed.vtk";
const RealCase kRealCases[] = {
    {"jma_norm01.toml", kNorm01Calc, kNorm01Talus, FootSide::kRight},
    {"jma_norm03.toml", kNorm03Calc, kNorm03Talus, FootSide::kRight},
    {"jma_nontar04.toml", kNonTar04Calc, kNonTar04Talus, FootSide::kRight},
    {"lenz_ksbl05.toml", kLenzCalc, kLenzTalus, FootSide::kLeft},
    {"jma_norm01_hamilton.toml", kNorm01Calc, kNorm01Talus, FootSide::kRight, Criterion::kHamilton},
    {"jma_norm03_hamilton.toml", kNorm03Calc, kNorm03Talus, FootSide::kRight, Criterion::kHamilton},
    {"jma_nontar04_hamilton.toml", kNonTar04Calc, kNonTar04Talus, FootSide::kRight, Criterion::kHamilton},
    {"lenz_ksbl05_hamilton.toml", kLenzCalc, kLenzTalus, FootSide::kLeft, Criterion::kHamilton},
};

class RealJointScene : public ::testing::TestWithParam<RealCase> {};

// Each scene's header holds the command that made it; these are those commands' options.
TEST_P(RealJointScene, GeneratedSceneEqualsTheCommittedOne) {
  JOINTSYNTH_ALLOW_WARNINGS(Warning::kDFloor);  // the press rule's first touch (see the fixture above)
  const char* data = std::getenv("JOINTSYNTH_DATA");
  if (data == nullptr || *data == '\0') GTEST_SKIP() << "JOINTSYNTH_DATA is not set: skipping real-data test";
  const RealCase& c = GetParam();
  JointSceneOptions o;
  o.data_dir = fs::path(data);
  o.fixed = {fs::absolute(fs::path(data) / c.fixed).lexically_normal(), {}};
  o.moving = {fs::absolute(fs::path(data) / c.moving).lexically_normal(), {}};
  o.side = c.side;
  o.criterion = c.criterion;
  o.out_name = c.scene;
  const Expected<JointScene> js = MakeJointScene(o, &MeasurePressV0);
  ASSERT_TRUE(js.ok()) << js.error().ToString();
  const fs::path committed = fs::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "real" / c.scene;
  EXPECT_EQ(js->toml, ReadText(committed)) << "regenerate with the command in " << committed << "'s header";
}

INSTANTIATE_TEST_SUITE_P(Scenes, RealJointScene, ::testing::ValuesIn(kRealCases),
                         [](const ::testing::TestParamInfo<RealCase>& param_info) {
                           std::string name = param_info.param.scene;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace jointsynth
