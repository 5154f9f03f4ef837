// Tests voxel/imaging/resample.h against brute-force references that go through the index-to-world map of
// voxel/imaging/volume.h (WorldToIndex), not through the resampler's separable per-axis tables.
#include "voxel/imaging/resample.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

ImageGeometry Oblique() {
  ImageGeometry g;
  g.dims = {9, 8, 7};
  g.spacing_mm = {0.7, 0.9, 1.3};
  g.origin_mm = {-3.0, 5.5, 12.0};
  g.direction = Eigen::AngleAxisd(0.6, Eigen::Vector3d(-1, 2, 0.5).normalized()).toRotationMatrix();
  return g;
}

bool InsideLattice(const ImageGeometry& g, const Eigen::Vector3d& ijk) {
  for (int a = 0; a < 3; ++a)
    if (ijk[a] < -1e-9 || ijk[a] > g.dims[a] - 1 + 1e-9) return false;
  return true;
}

TEST(CubicGeometry, ThesisTable1KeepsTheFieldOfViewToWithinOneVoxel) {
  ImageGeometry g;
  g.dims = {256, 256, 60};
  g.spacing_mm = {160.0 / 256, 160.0 / 256, 63.0 / 60};  // 0.625, 0.625, 1.05 mm
  g.origin_mm = {-80, 20, -31};
  g.direction = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  auto c = CubicGeometry(g, 0);  // default edge: the smallest spacing, 0.625 mm
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->spacing_mm, Eigen::Vector3d::Constant(0.625));
  // 63 mm / 0.625 mm = 100.8 slices → 101 (the thesis reports 86; see voxel/imaging/resample.h).
  EXPECT_EQ(c->dims, Eigen::Vector3i(256, 256, 101));
  const Eigen::Vector3d fov_old(160, 160, 63);
  const Eigen::Vector3d fov_new = c->dims.cast<double>() * 0.625;
  for (int a = 0; a < 3; ++a) EXPECT_LE(std::abs(fov_new[a] - fov_old[a]), 0.625);
  // The centre of the field of view stays put.
  const Eigen::Vector3d centre_old = g.IndexToWorld_mm((g.dims.cast<double>() - Eigen::Vector3d::Ones()) / 2);
  const Eigen::Vector3d centre_new = c->IndexToWorld_mm((c->dims.cast<double>() - Eigen::Vector3d::Ones()) / 2);
  EXPECT_LT((centre_new - centre_old).norm(), 1e-9);
  EXPECT_EQ(c->direction, g.direction);
}

TEST(CubicGeometry, RejectsNegativeEdges) {
  auto c = CubicGeometry(Oblique(), -0.5);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().field, "voxel_mm");
}

TEST(ResampleToCubic, TrilinearIsExactOnAWorldLinearRamp) {
  ScalarImage img;
  img.geometry = Oblique();
  const auto ramp = [](const Eigen::Vector3d& p) { return 3 + 0.5 * p.x() - 0.25 * p.y() + 0.125 * p.z(); };
  img.data.resize(img.geometry.size());
  for (int k = 0; k < 7; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 9; ++i) img.at(i, j, k) = static_cast<float>(ramp(img.geometry.IndexToWorld_mm(Eigen::Vector3d(i, j, k))));
  ResampleOptions options;
  options.voxel_mm = 0.5;
  auto out = ResampleToCubic(img, options);
  ASSERT_TRUE(out.ok());
  int inside = 0;
  for (int k = 0; k < out->geometry.dims.z(); ++k)
    for (int j = 0; j < out->geometry.dims.y(); ++j)
      for (int i = 0; i < out->geometry.dims.x(); ++i) {
        const Eigen::Vector3d p = out->geometry.IndexToWorld_mm(Eigen::Vector3d(i, j, k));
        if (!InsideLattice(img.geometry, img.geometry.WorldToIndex(p))) continue;
        ++inside;
        // Values are ≤ ~20 and stored as float32: 1e-5 is a few float ulps.
        ASSERT_NEAR(out->at(i, j, k), ramp(p), 1e-5) << i << " " << j << " " << k;
      }
  EXPECT_GT(inside, out->geometry.size() / 2);
}

TEST(ResampleToCubic, NearestNeighbourPicksTheClosestOldVoxel) {
  LabelImage img;
  img.geometry = Oblique();
  std::mt19937 rng(3);
  img.data.resize(img.geometry.size());
  for (uint16_t& v : img.data) v = static_cast<uint16_t>(rng() % 9);
  ResampleOptions options;
  options.voxel_mm = 0.45;
  auto out = ResampleToCubic(img, options);
  ASSERT_TRUE(out.ok());
  int checked = 0;
  for (int k = 0; k < out->geometry.dims.z(); ++k)
    for (int j = 0; j < out->geometry.dims.y(); ++j)
      for (int i = 0; i < out->geometry.dims.x(); ++i) {
        const Eigen::Vector3d x = img.geometry.WorldToIndex(out->geometry.IndexToWorld_mm(Eigen::Vector3d(i, j, k)));
        Eigen::Vector3i o;
        bool tie = false;
        for (int a = 0; a < 3; ++a) {
          const double c = std::clamp(x[a], 0.0, img.geometry.dims[a] - 1.0);
          tie |= std::abs(c - std::floor(c) - 0.5) < 1e-9;
          o[a] = static_cast<int>(std::lround(c));
        }
        if (tie) continue;  // rounding of exact ties may differ by path; the header says "ties go up"
        ++checked;
        ASSERT_EQ(out->at(i, j, k), img.at(o.x(), o.y(), o.z())) << i << " " << j << " " << k;
      }
  EXPECT_GT(checked, out->geometry.size() * 9 / 10);
}

TEST(ResampleToCubic, ResultDoesNotDependOnTheThreadCount) {
  ImageGeometry g;
  g.dims = {40, 30, 12};
  g.spacing_mm = {0.625, 0.625, 1.05};
  ScalarImage img;
  img.geometry = g;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 1000);
  img.data.resize(g.size());
  for (float& v : img.data) v = u(rng);
  ResampleOptions one, many;
  one.threads = 1;
  many.threads = 5;
  auto a = ResampleToCubic(img, one);
  auto b = ResampleToCubic(img, many);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->data, b->data);
  EXPECT_EQ(a->geometry.dims, Eigen::Vector3i(40, 30, 20));  // 12·1.05/0.625 = 20.16 → 20
}

TEST(SampleTrilinear, InterpolatesBetweenTheEightCorners) {
  ScalarImage img;
  img.geometry.dims = {2, 2, 2};
  img.data = {0, 1, 2, 3, 4, 5, 6, 7};  // value = i + 2j + 4k
  EXPECT_DOUBLE_EQ(SampleTrilinear(img, {0.25, 0.5, 0.75}), 0.25 + 1.0 + 3.0);
  EXPECT_DOUBLE_EQ(SampleTrilinear(img, {-1, 3, 0.5}), 0 + 2 + 2);  // clamped to the lattice
}

}  // namespace
}  // namespace jointsynth
