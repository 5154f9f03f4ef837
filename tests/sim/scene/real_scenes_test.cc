// Tests the real subtalar scenes (scenes/real/*.toml) on the data in $JOINTSYNTH_DATA, and the
// `jointsynth voxelize` command (tools/voxelize_command.cc) on a synthetic box.
//  - RealMeshVolumes: each bone's mesh volume (SignedVolume_mm3) against the volume its data set's
//    SOURCE.md states (an independent measurement, to its printed 0.1 cm³), and the 0.5 mm voxel
//    volume against the mesh volume to 0.5 % (the centre-inside rule is unbiased; its error is a
//    boundary-noise term far below that at these sizes).
//  - RealScenes: every scene loads, both bodies are voxelised, the bones do not overlap in the
//    scanned (zero) pose, and the two bodies' voxel volumes match their meshes.
//  - RealSimulation: a three-step sweep of jma_norm01's stepped DOF (yaw since the scene is made by
//    `jointsynth joint-scene`; both methods): every step feasible, its V0 search met, poses finite,
//    and a finite fitted axis.
//  - VoxelizeCommand: the CLI on a box with known voxel count and LPS/RAS placement.
// The Real* suites skip when JOINTSYNTH_DATA is unset.
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "sim/search/axis_fit.h"
#include "sim/search/contact_evaluator.h"
#include "sim/search/path_search.h"
#include "sim/run/run_files.h"
#include "sim/scene/scene.h"
#include "tests/support/warning_guard.h"
#include "tests/real_data.h"
#include "voxel/geometry/mesh_io.h"
#include "voxel/geometry/mesh_voxelize.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth {
namespace {

constexpr double kOpenSimScale = 1.0082668143607483;  // the .osim <scale_factors> (SOURCE.md)

std::optional<std::filesystem::path> DataDir() {
  const char* d = std::getenv("JOINTSYNTH_DATA");
  if (d == nullptr || *d == '\0') return std::nullopt;
  return std::filesystem::path(d);
}

std::filesystem::path SceneDir() { return std::filesystem::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "real"; }

#define REQUIRE_DATA()  /* skips without JOINTSYNTH_DATA; fails under CI=true (tests/real_data.h) */ \
  JOINTSYNTH_REQUIRE_DATA();                                                   \
  const std::optional<std::filesystem::path> data = DataDir()

struct BoneCase {
  const char* file;         // relative to the data folder
  double file_to_mm;        // metres → mm for OpenSim (without the body scale factor)
  double source_volume_cm3; // as SOURCE.md states it (0.1 cm³ resolution)
};

const BoneCase kBones[] = {
    {"jma-subtalar-walk/Norm_01/Norm_01_Talus.stl", 1.0, 35.7},
    {"jma-subtalar-walk/Norm_01/Norm_01_Calcaneus_Right.stl", 1.0, 68.5},
    {"jma-subtalar-walk/Norm_03/Norm_03_Talus.stl", 1.0, 50.8},
    {"jma-subtalar-walk/Norm_03/Norm_03_Calcaneus_Right.stl", 1.0, 92.4},
    {"lenz-subtalar-static-ksbl05/KSBL_Left_05_Talus_groomed.vtk", 1.0, 38.8},
    {"lenz-subtalar-static-ksbl05/KSBL_Left_05_Calcaneus_groomed.vtk", 1.0, 67.8},
    {"opensim-lenhart2015-foot/talus_rv.vtp", 1000.0, 13.8},
    {"opensim-lenhart2015-foot/calcaneous_rv.vtp", 1000.0, 61.3},
};

Eigen::Matrix4d Scale(double s) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  X.topLeftCorner<3, 3>() *= s;
  return X;
}

TEST(RealMeshVolumes, MeshAndVoxelVolumesMatchSourceFigures) {
  REQUIRE_DATA();
  for (const BoneCase& bone : kBones) {
    SCOPED_TRACE(bone.file);
    Expected<TriangleMesh> mesh = ReadMesh(*data / bone.file);
    ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
    EXPECT_TRUE(AnalyzeMeshTopology(*mesh).closed());
    const TriangleMesh mesh_mm = TransformMesh(*mesh, Scale(bone.file_to_mm));
    const double mesh_mm3 = SignedVolume_mm3(mesh_mm);
    EXPECT_NEAR(mesh_mm3 / 1000.0, bone.source_volume_cm3, 0.05 + 1e-9);
    Expected<VoxelGrid> grid = VoxelizeMesh(mesh_mm, 0.5);
    ASSERT_TRUE(grid.ok()) << grid.error().ToString();
    EXPECT_NEAR(grid->OccupiedVolume_mm3(), mesh_mm3, 0.005 * mesh_mm3);
  }
}

const char* const kScenes[] = {"jma_norm01.toml", "jma_norm03.toml", "lenz_ksbl05.toml",
                               "opensim_lenhart2015.toml"};

TEST(RealScenes, EverySceneLoadsWithDisjointBonesAndMatchingVolumes) {
  REQUIRE_DATA();
  for (const char* name : kScenes) {
    SCOPED_TRACE(name);
    SceneLoadOptions options;
    options.data_dir = *data;
    Expected<Scene> scene = LoadScene(SceneDir() / name, options);
    ASSERT_TRUE(scene.ok()) << scene.error().ToString();
    const bool opensim = std::string(name).find("opensim") == 0;
    // The JMA and Lenz scenes are made by `jointsynth joint-scene` (yaw stepped); OpenSim's is hand-written.
    EXPECT_EQ(scene->spec.motion.step, opensim ? Dof::kRoll : Dof::kYaw);
    const double h3 = std::pow(0.5, 3);
    // The scene's bodies are the meshes, placed: their voxel volumes match the mesh volumes (the
    // OpenSim bones carry the body scale factor, s³ more than SOURCE.md's unscaled figure).
    const double s3 = opensim ? std::pow(kOpenSimScale, 3) : 1.0;
    const int first = opensim ? 6 : std::string(name).find("lenz") == 0 ? 4
                                  : std::string(name).find("norm03") != std::string::npos ? 2 : 0;
    EXPECT_NEAR(scene->moving.voxel_count() * h3 / 1000.0, kBones[first].source_volume_cm3 * s3,
                0.005 * kBones[first].source_volume_cm3 * s3 + 0.05);
    EXPECT_NEAR(scene->fixed.voxel_count() * h3 / 1000.0, kBones[first + 1].source_volume_cm3 * s3,
                0.005 * kBones[first + 1].source_volume_cm3 * s3 + 0.05);
    // SOURCE.md: in the scanned (or neutral) pose the bones do not overlap.
    const ContactModel model(*scene);
    ContactEvaluator evaluator(model);
    EXPECT_EQ(evaluator.Overlap_mm3(PoseVector::Zero()), 0.0);
    // Pressed 5 mm down (more than any gap SOURCE.md reports) they do.
    PoseVector pressed = PoseVector::Zero();
    pressed[1] = -5.0;
    EXPECT_GT(evaluator.Overlap_mm3(pressed), 0.0);
  }
}

class RealSimulation : public ::testing::TestWithParam<const char*> {};

TEST_P(RealSimulation, ThreeStepsOfNorm01AreFeasibleWithFiniteAxis) {
  // Real bones do warn: the robust polish probes past its region, and a shallow V0 can put D under
  // the search's accuracy.
  JOINTSYNTH_ALLOW_WARNINGS(Warning::kTrustRegion, Warning::kDFloor);
  REQUIRE_DATA();
  SceneLoadOptions options;
  options.data_dir = *data;
  Expected<SceneSpec> spec = LoadSceneFile(SceneDir() / "jma_norm01.toml", options);
  ASSERT_TRUE(spec.ok()) << spec.error().ToString();
  // Three steps of the stepped DOF, −2.5°, 0°, 2.5° (internal units are radians).
  ASSERT_TRUE(IsAngular(spec->motion.step));
  spec->motion.from = -2.5 * M_PI / 180.0;
  spec->motion.to = 2.5 * M_PI / 180.0;
  spec->motion.by = 2.5 * M_PI / 180.0;
  if (std::string(GetParam()) == "thesis") {
    spec->method = Method::kThesis;
    spec->ApplyMethodDefaults();
  }
  Expected<Scene> scene = BuildScene(*std::move(spec));
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const ContactModel model(*scene);
  PathSearchOptions search;
  search.threads = 2;
  const std::vector<StepRecord> steps = RunPathSearch(model, search);
  ASSERT_EQ(steps.size(), 3u);
  for (const StepRecord& s : steps) {
    ASSERT_TRUE(s.measures.feasible) << s.measures.reason;
    EXPECT_TRUE(s.measures.pose.allFinite());
    // The V0 search was met: V within a few per cent of V0 (accuracy_mm = 5 µm of y).
    EXPECT_NEAR(s.measures.volume_mm3, scene->spec.contact_volume.v0_mm3, 0.05 * scene->spec.contact_volume.v0_mm3);
    EXPECT_GT(s.measures.area_mm2, 0.0);
    EXPECT_GT(s.measures.D_mm, 0.0);
    // The stepped DOF is the step's value.
    EXPECT_NEAR(s.measures.pose[static_cast<int>(scene->spec.motion.step)], s.step_value, 1e-12);
  }
  // Pressed down from the scanned pose by about a millimetre (first contact 0.16 mm, then the 1 mm
  // of the V0 rule; scenes/real/README.md), not pushed through the calcaneus.
  EXPECT_LT(steps[1].measures.pose[1], 0.0);
  EXPECT_GT(steps[1].measures.pose[1], -3.0);
  const AxisFit axis = FitPathAxis(*scene, steps);
  ASSERT_TRUE(axis.valid);
  EXPECT_TRUE(axis.direction_W.allFinite());
  EXPECT_NEAR(axis.direction_W.norm(), 1.0, 1e-9);
  EXPECT_TRUE(std::isfinite(axis.inclination_deg));
  EXPECT_TRUE(std::isfinite(axis.deviation_deg));
}

INSTANTIATE_TEST_SUITE_P(Methods, RealSimulation, ::testing::Values("robust", "thesis"));

// ---- jointsynth voxelize ---------------------------------------------------------------------

std::filesystem::path Exe() { return std::filesystem::path(JOINTSYNTH_BINARY_DIR) / "tools" / "jointsynth"; }

// An ASCII STL of the axis-aligned box [lo, hi], outward triangles.
void WriteBoxStl(const std::filesystem::path& file, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::ofstream out(file);
  out << "solid box\n";
  auto P = [&](int i) {
    return Eigen::Vector3d((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  };
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    for (const auto& t : {std::array<int, 3>{q[0], q[1], q[2]}, std::array<int, 3>{q[0], q[2], q[3]}}) {
      out << "facet normal 0 0 0\nouter loop\n";
      for (int v : t) out << "vertex " << P(v).x() << " " << P(v).y() << " " << P(v).z() << "\n";
      out << "endloop\nendfacet\n";
    }
  }
  out << "endsolid box\n";
}

class VoxelizeCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(Exe())) GTEST_SKIP() << Exe() << " is not built";
    dir_ = std::filesystem::temp_directory_path() / ("voxelize_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  int Run(const std::string& args) {
    const std::string cmd = Exe().string() + " voxelize " + args + " > " + (dir_ / "log").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::filesystem::path dir_;
};

// The box [1, 4] × [2, 5] × [−3, 1] mm at h = 0.5 holds exactly 6 × 6 × 8 voxel centres (the
// half-open rule of voxel/geometry/mesh_voxelize.h), and every label-1 centre, mapped through the image
// geometry, lies inside the box in LPS (default) or at (−x, −y, z) with --mesh-frame ras.
TEST_F(VoxelizeCommand, BoxHasExactCountAndOverlaysTheMesh) {
  const Eigen::Vector3d lo(1, 2, -3), hi(4, 5, 1);
  WriteBoxStl(dir_ / "box.stl", lo, hi);
  for (const std::string frame : {"lps", "ras"}) {
    SCOPED_TRACE(frame);
    const std::filesystem::path out = dir_ / ("box_" + frame + ".nii.gz");
    ASSERT_EQ(Run((dir_ / "box.stl").string() + " " + out.string() + " --voxel-mm 0.5 --mesh-frame " + frame), 0);
    Expected<LabelImage> image = ReadLabelImage(out.string());
    ASSERT_TRUE(image.ok()) << image.error().ToString();
    const ImageGeometry& g = image->geometry;
    EXPECT_NEAR(g.spacing_mm.x(), 0.5, 1e-6);
    int count = 0;
    const Eigen::Vector3d flip = frame == "ras" ? Eigen::Vector3d(-1, -1, 1) : Eigen::Vector3d(1, 1, 1);
    for (int k = 0; k < g.dims.z(); ++k)
      for (int j = 0; j < g.dims.y(); ++j)
        for (int i = 0; i < g.dims.x(); ++i) {
          const uint16_t v = image->at(i, j, k);
          ASSERT_TRUE(v == 0 || v == 1);
          if (v == 0) continue;
          ++count;
          const Eigen::Vector3d p_mesh = flip.cwiseProduct(g.IndexToWorld_mm(Eigen::Vector3d(i, j, k)));
          EXPECT_TRUE((p_mesh.array() >= lo.array() - 1e-4).all() && (p_mesh.array() < hi.array()).all())
              << p_mesh.transpose();
        }
    EXPECT_EQ(count, 6 * 6 * 8);
  }
  // Scaling: the same box given in metres with --scale 1000.
  WriteBoxStl(dir_ / "box_m.stl", lo / 1000.0, hi / 1000.0);
  ASSERT_EQ(Run((dir_ / "box_m.stl").string() + " " + (dir_ / "m.nii.gz").string() + " --voxel-mm 0.5 --scale 1000"), 0);
  Expected<LabelImage> scaled = ReadLabelImage((dir_ / "m.nii.gz").string());
  ASSERT_TRUE(scaled.ok());
  int count = 0;
  for (uint16_t v : scaled->data) count += v;
  EXPECT_EQ(count, 6 * 6 * 8);
}

TEST_F(VoxelizeCommand, RefusesToOverwriteAndRejectsBadInput) {
  WriteBoxStl(dir_ / "box.stl", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1));
  const std::string out = (dir_ / "o.nii.gz").string();
  ASSERT_EQ(Run((dir_ / "box.stl").string() + " " + out + " --voxel-mm 0.5"), 0);
  EXPECT_EQ(Run((dir_ / "box.stl").string() + " " + out + " --voxel-mm 0.5"), 1);  // exists
  EXPECT_EQ(Run((dir_ / "box.stl").string() + " " + out + " --voxel-mm 0.5 --force"), 0);
  EXPECT_EQ(Run((dir_ / "box.stl").string() + " " + out + " --voxel-mm -1 --force"), 1);
  EXPECT_EQ(Run((dir_ / "missing.stl").string() + " " + out + " --voxel-mm 0.5 --force"), 1);
  EXPECT_EQ(Run((dir_ / "box.stl").string() + " " + out), 2);  // --voxel-mm is required
}

}  // namespace
}  // namespace jointsynth
