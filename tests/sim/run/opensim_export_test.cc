// Tests sim/run/opensim_export.h's parts against analytic values (the whole model is checked by an
// independent OpenSim reader in opensim_export_test.py):
//  - VoxelMassProperties of a voxelised box equals the solid box's mass and inertia exactly (a union
//    of voxel cubes is the box), for a rotated and translated grid too;
//  - BodyFixedXyzAngles inverts R_x(a)·R_y(b)·R_z(c), gimbal lock included;
//  - MakeOpenSimExport's errors: fewer than two feasible steps, bad names, a bad density.
#include "sim/run/opensim_export.h"

#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "sim/scene/scene.h"

namespace jointsynth {
namespace {

Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

TEST(OpenSimExport, VoxelBoxHasTheSolidBoxsMassAndInertia) {
  const int n[3] = {4, 6, 10};
  const double h = 0.5;  // mm: a 2 × 3 × 5 mm box
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.linear() = Rz(0.3) * Ry(-0.7) * Rx(1.1);
  X_WG.translation() = Eigen::Vector3d(10, -4, 2.5);
  VoxelGrid grid(Eigen::Vector3i(n[0], n[1], n[2]), h, X_WG);
  std::fill(grid.mutable_occupancy().begin(), grid.mutable_occupancy().end(), 1);
  const double density = 1400;
  const OpenSimMassProperties m = VoxelMassProperties(grid, density);
  const double a = n[0] * h * 1e-3, b = n[1] * h * 1e-3, c = n[2] * h * 1e-3;  // metres
  const double mass = density * a * b * c;
  EXPECT_NEAR(m.mass_kg, mass, 1e-15 * mass);
  // The centre: the grid's middle voxel centre, (n − 1)/2 · h in G, placed in world.
  const Eigen::Vector3d centre_G((n[0] - 1) * h / 2, (n[1] - 1) * h / 2, (n[2] - 1) * h / 2);
  EXPECT_LT((m.mass_center_m - X_WG * centre_G * 1e-3).norm(), 1e-15);
  // In the box's own axes I = m/12 · diag(b² + c², a² + c², a² + b²); in world R I Rᵀ.
  const Eigen::Matrix3d I_G = mass / 12 * Eigen::Vector3d(b * b + c * c, a * a + c * c, a * a + b * b).asDiagonal();
  const Eigen::Matrix3d I_W = X_WG.linear() * I_G * X_WG.linear().transpose();
  const Eigen::Matrix<double, 6, 1> expected(I_W(0, 0), I_W(1, 1), I_W(2, 2), I_W(0, 1), I_W(0, 2), I_W(1, 2));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(m.inertia_kg_m2[i], expected[i], 1e-12 * I_G.maxCoeff()) << i;
}

TEST(OpenSimExport, BodyFixedXyzAnglesInvertTheSequence) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), half(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d e(angle(rng), half(rng), angle(rng));
    const Eigen::Matrix3d R = Rx(e[0]) * Ry(e[1]) * Rz(e[2]);
    const Eigen::Vector3d got = BodyFixedXyzAngles(R);
    EXPECT_LT((Rx(got[0]) * Ry(got[1]) * Rz(got[2]) - R).norm(), 1e-12) << e.transpose();
    EXPECT_LT((got - e).norm(), 1e-9) << e.transpose();
  }
  // Gimbal lock (b = ±90°): some angles that give the same rotation.
  for (const double b : {M_PI / 2, -M_PI / 2}) {
    const Eigen::Matrix3d R = Rx(0.4) * Ry(b) * Rz(-0.9);
    const Eigen::Vector3d got = BodyFixedXyzAngles(R);
    EXPECT_LT((Rx(got[0]) * Ry(got[1]) * Rz(got[2]) - R).norm(), 1e-9);
  }
}

TEST(OpenSimExport, Errors) {
  Expected<Scene> scene = LoadScene(std::filesystem::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "two_cubes.toml");
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  StepRecord feasible;
  feasible.measures.feasible = true;
  StepRecord infeasible;
  std::vector<StepRecord> steps = {feasible, infeasible};
  Expected<OpenSimExport> one = MakeOpenSimExport(*scene, steps);
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.error().field, "steps");
  EXPECT_NE(one.error().message.find("1 feasible steps"), std::string::npos) << one.error().message;
  steps[1] = feasible;
  steps[1].step_value = 0.25;
  ASSERT_TRUE(MakeOpenSimExport(*scene, steps).ok());
  OpenSimExportOptions bad;
  bad.joint_name = "sub talar";
  EXPECT_EQ(MakeOpenSimExport(*scene, steps, bad).error().field, "joint_name");
  bad = {};
  bad.model_name = "";
  EXPECT_EQ(MakeOpenSimExport(*scene, steps, bad).error().field, "model_name");
  bad = {};
  bad.density_kg_m3 = 0;
  EXPECT_EQ(MakeOpenSimExport(*scene, steps, bad).error().field, "density_kg_m3");
  steps[1].step_value = 0;  // two steps at one stepped value
  EXPECT_EQ(MakeOpenSimExport(*scene, steps).error().field, "steps");
}

}  // namespace
}  // namespace jointsynth
