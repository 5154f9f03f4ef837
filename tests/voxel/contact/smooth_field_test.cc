// Tests voxel/contact/smooth_field.h against a brute-force Gaussian: the blurred field at every
// lattice point equals the direct 3-D sum over occupied voxels of the normalised, 3σ-truncated
// Gaussian (the separable passes are only a faster way to compute it), the blur keeps the body's
// mass, and Sample interpolates trilinearly between lattice values.
#include "voxel/contact/smooth_field.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "voxel/base/grid.h"

namespace jointsynth {
namespace {

// A small irregular body: a few voxels of a 7×6×5 grid.
VoxelGrid Speckle(double h) {
  VoxelGrid grid(Eigen::Vector3i(7, 6, 5), h);
  std::mt19937 rng(15);
  std::bernoulli_distribution on(0.3);
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 7; ++i)
        if (on(rng)) grid.Set({i, j, k}, true);
  return grid;
}

// The brute-force value at lattice point p (padded coordinates): Σ over occupied voxels v of
// Π_axis g(p_a − pad − v_a) / Σ_{|r|≤R} g(r), g(r) = exp(−r²/(2σ²)) for |r| ≤ R = ⌈3σ⌉, else 0.
double BruteForce(const VoxelGrid& grid, double sigma, int pad, const Eigen::Vector3i& p) {
  const int R = static_cast<int>(std::ceil(3 * sigma));
  double norm = 0;
  for (int r = -R; r <= R; ++r) norm += std::exp(-0.5 * r * r / (sigma * sigma));
  const auto g = [&](int r) { return std::abs(r) > R ? 0.0 : std::exp(-0.5 * r * r / (sigma * sigma)) / norm; };
  double sum = 0;
  for (int k = 0; k < grid.dims().z(); ++k)
    for (int j = 0; j < grid.dims().y(); ++j)
      for (int i = 0; i < grid.dims().x(); ++i)
        if (grid.occupied(i, j, k)) sum += g(p.x() - pad - i) * g(p.y() - pad - j) * g(p.z() - pad - k);
  return sum;
}

TEST(SmoothField, LatticeValuesMatchTheBruteForceGaussian) {
  for (const double sigma : {0.5, 0.8, 1.3}) {
    const VoxelGrid grid = Speckle(0.7);
    const SmoothField field(grid, sigma);
    const int R = static_cast<int>(std::ceil(3 * sigma));
    ASSERT_EQ(field.pad(), R + 1);
    ASSERT_EQ(field.dims(), grid.dims() + Eigen::Vector3i::Constant(2 * field.pad()));
    const Eigen::Vector3i& d = field.dims();
    double worst = 0;
    for (int k = 0; k < d.z(); ++k)
      for (int j = 0; j < d.y(); ++j)
        for (int i = 0; i < d.x(); ++i) {
          const double v = field.values()[i + d.x() * (j + static_cast<int64_t>(d.y()) * k)];
          worst = std::max(worst, std::abs(v - BruteForce(grid, sigma, field.pad(), {i, j, k})));
        }
    EXPECT_LT(worst, 1e-6) << "sigma " << sigma;  // float storage
  }
}

// The separable passes in their plainest form: for every lattice point, the taps r = −R … R of one
// axis added in that order in double (a tap outside the lattice skipped), x then y then z. The
// field's row-at-a-time passes must give these values bit for bit, whatever they do for speed.
std::vector<float> PlainSeparableBlur(const VoxelGrid& grid, double sigma, int pad) {
  const int R = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> kernel(2 * R + 1);
  double norm = 0;
  for (int r = -R; r <= R; ++r) norm += kernel[r + R] = std::exp(-0.5 * r * r / (sigma * sigma));
  for (double& w : kernel) w /= norm;
  const Eigen::Vector3i n = grid.dims() + Eigen::Vector3i::Constant(2 * pad);
  const auto at = [&](int i, int j, int k) { return i + n.x() * (j + static_cast<int64_t>(n.y()) * k); };
  std::vector<float> a(static_cast<size_t>(n.prod()), 0.0f), b(a.size());
  for (int k = 0; k < grid.dims().z(); ++k)
    for (int j = 0; j < grid.dims().y(); ++j)
      for (int i = 0; i < grid.dims().x(); ++i)
        if (grid.occupied(i, j, k)) a[at(i + pad, j + pad, k + pad)] = 1.0f;
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          Eigen::Vector3i p(i, j, k);
          double v = 0;
          for (int r = -R; r <= R; ++r) {
            Eigen::Vector3i q = p;
            q[axis] += r;
            if (q[axis] < 0 || q[axis] >= n[axis]) continue;
            v += kernel[r + R] * a[at(q.x(), q.y(), q.z())];
          }
          b[at(i, j, k)] = static_cast<float>(v);
        }
    std::swap(a, b);
  }
  return a;
}

TEST(SmoothField, LatticeValuesEqualThePlainSeparableSumBitwise) {
  for (const double sigma : {0.5, 0.8, 1.3}) {
    const VoxelGrid grid = Speckle(0.5);
    const SmoothField field(grid, sigma);
    const std::vector<float> reference = PlainSeparableBlur(grid, sigma, field.pad());
    ASSERT_EQ(field.values().size(), reference.size());
    for (size_t i = 0; i < reference.size(); ++i) ASSERT_EQ(field.values()[i], reference[i]) << "sigma " << sigma << " point " << i;
  }
}

TEST(SmoothField, BlurKeepsTheMassAndZeroSigmaKeepsTheVoxels) {
  const VoxelGrid grid = Speckle(1.0);
  const SmoothField blurred(grid, 0.8);
  double mass = 0;
  for (float v : blurred.values()) mass += v;
  EXPECT_NEAR(mass, static_cast<double>(grid.CountOccupied()), 1e-4);
  const SmoothField sharp(grid, 0.0);
  EXPECT_EQ(sharp.pad(), 1);
  for (int k = 0; k < grid.dims().z(); ++k)
    for (int j = 0; j < grid.dims().y(); ++j)
      for (int i = 0; i < grid.dims().x(); ++i)
        EXPECT_EQ(sharp.Sample(Eigen::Vector3d(i, j, k)), grid.occupied(i, j, k) ? 1.0 : 0.0);
}

TEST(SmoothField, SampleIsTrilinearBetweenLatticePoints) {
  const double h = 0.7;
  const VoxelGrid grid = Speckle(h);
  const SmoothField field(grid, 0.8);
  const int pad = field.pad();
  const Eigen::Vector3i& d = field.dims();
  const auto lattice = [&](int i, int j, int k) {
    return static_cast<double>(field.values()[i + d.x() * (j + static_cast<int64_t>(d.y()) * k)]);
  };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    // A point inside the padded lattice (grid index −pad … dims − 1 + pad − 1).
    const Eigen::Vector3d q(u(rng) * (d.x() - 1.001), u(rng) * (d.y() - 1.001), u(rng) * (d.z() - 1.001));
    const Eigen::Vector3i c = q.array().floor().cast<int>();
    const Eigen::Vector3d t = q - c.cast<double>();
    double expected = 0;
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx)
          expected += (dx ? t.x() : 1 - t.x()) * (dy ? t.y() : 1 - t.y()) * (dz ? t.z() : 1 - t.z()) *
                      lattice(c.x() + dx, c.y() + dy, c.z() + dz);
    const Eigen::Vector3d p_G_mm = (q - Eigen::Vector3d::Constant(pad)) * h;
    EXPECT_NEAR(field.Sample(p_G_mm), expected, 1e-7) << q.transpose();  // Sample differences floats in float
  }
  EXPECT_EQ(field.Sample(Eigen::Vector3d(-(pad + 1) * h, 0, 0)), 0.0);  // outside the padded lattice
}

}  // namespace
}  // namespace jointsynth
