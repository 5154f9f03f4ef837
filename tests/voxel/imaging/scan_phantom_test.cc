// Tests voxel/imaging/scan_phantom.h against its documented geometry and intensity model, written out
// again here from the header comment (not by calling PhantomLabelAt).
#include "voxel/imaging/scan_phantom.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

constexpr double kPi = std::numbers::pi;

// Volume of the cap of height H cut from a ball of radius R.
double Cap(double R, double H) { return kPi * H * H * (3 * R - H) / 3; }

// The header's rules with the default anatomy: C = (0, 0, 4), radii 12, 14.5, 16.5, 19, talus
// cylinder 16 high, talus cartilage below z = C.z − 4, socket top at C.z − 7, block to C.z − 28,
// half-widths 24 × 20.
int DocumentedLabel(const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p - Eigen::Vector3d(0, 0, 4);
  const double r = q.norm(), rho = std::hypot(q.x(), q.y());
  if (r <= 12 || (rho <= 12 && q.z() >= 0 && q.z() <= 16)) return 3;
  if (r > 12 && r <= 14.5 && q.z() <= -4) return 4;
  if (r > 14.5 && r <= 16.5 && q.z() <= -7) return 5;
  const bool block = std::abs(q.x()) <= 24 && std::abs(q.y()) <= 20 && q.z() >= -28 && q.z() <= -7;
  if (block && r > 16.5 && r <= 19) return 2;
  if (block && r > 19) return 1;
  return 0;
}

TEST(ScanPhantom, GeometryIsTheDocumentedNonCubicLattice) {
  auto ph = MakeScanPhantom();
  ASSERT_TRUE(ph.ok());
  const ImageGeometry& g = ph->image.geometry;
  EXPECT_EQ(g.dims, Eigen::Vector3i(128, 128, 48));
  EXPECT_EQ(g.spacing_mm, Eigen::Vector3d(0.625, 0.625, 1.05));
  EXPECT_EQ(g.direction, Eigen::Matrix3d::Identity());
  EXPECT_LT((g.origin_mm - Eigen::Vector3d(-39.6875, -39.6875, -24.675)).norm(), 1e-12);
  EXPECT_EQ(ph->labels.geometry.dims, g.dims);
  EXPECT_EQ(ph->labels.geometry.origin_mm, g.origin_mm);
}

TEST(ScanPhantom, IsDeterministicPerSeed) {
  PhantomOptions o;
  o.dims = {48, 40, 24};
  o.seed = 5;
  auto a = MakeScanPhantom(o), b = MakeScanPhantom(o);
  o.seed = 6;
  auto c = MakeScanPhantom(o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->image.data, b->image.data);
  EXPECT_NE(a->image.data, c->image.data);
  EXPECT_EQ(a->labels.data, c->labels.data);  // the seed moves only the noise
}

TEST(ScanPhantom, LabelsAreTheSampledAnalyticShapes) {
  auto ph = MakeScanPhantom();
  ASSERT_TRUE(ph.ok());
  const ImageGeometry& g = ph->labels.geometry;
  double count[6] = {};
  int64_t mismatches = 0;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const int l = ph->labels.at(i, j, k);
        mismatches += l != DocumentedLabel(g.IndexToWorld_mm(Eigen::Vector3d(i, j, k)));
        count[l] += 1;
      }
  EXPECT_EQ(mismatches, 0);
  // Closed-form volumes of the documented shapes (mm³).
  const double v_block = 48.0 * 40.0 * 21.0;
  const double expected[6] = {
      0,
      v_block - Cap(19, 12),                // 1 calcaneus bone
      Cap(19, 12) - Cap(16.5, 9.5),         // 2 calcaneus cartilage (the socket's shell)
      2.0 / 3.0 * kPi * 1728 + kPi * 144 * 16,  // 3 talus bone: lower hemisphere + cylinder
      Cap(14.5, 10.5) - Cap(12, 8),         // 4 talus cartilage cap
      Cap(16.5, 9.5) - Cap(14.5, 7.5),      // 5 fluid
  };
  // Tolerance: sampling at voxel centres moves each face of a shape by less than one spacing, so
  // the volume error is a fraction of (surface area · spacing), and errors partly cancel. Measured
  // (they are deterministic): calcaneus bone −0.84 % (the block's x extent samples 76 centres,
  // 47.5 mm instead of 48), talus bone −0.03 %, the 2–2.5 mm layers −0.3 … −2.6 % (fluid, about
  // two 1.05 mm slices thick). Bones get 2 %, the thin layers 4 %.
  const double voxel_mm3 = g.spacing_mm.prod();
  const double tolerance[6] = {0, 0.02, 0.04, 0.02, 0.04, 0.04};
  for (int l = 1; l <= 5; ++l) {
    SCOPED_TRACE("label " + std::to_string(l));
    const double v = count[l] * voxel_mm3;
    EXPECT_NEAR(v, expected[l], tolerance[l] * expected[l])
        << count[l] << " voxels; " << 100 * (v / expected[l] - 1) << " %";
  }
}

TEST(ScanPhantom, IntensitiesFollowTheDocumentedModel) {
  auto ph = MakeScanPhantom();
  ASSERT_TRUE(ph.ok());
  const ImageGeometry& g = ph->image.geometry;
  const double means[6] = {300, 100, 550, 100, 550, 900};
  const Eigen::Vector3d half_fov = 0.5 * g.spacing_mm.cwiseProduct(g.dims.cast<double>());
  double n[6] = {}, sum[6] = {}, sum2[6] = {};
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const Eigen::Vector3d p = g.IndexToWorld_mm(Eigen::Vector3d(i, j, k));
        const double bias = 1 + 0.1 * (0.3 * p.x() / half_fov.x() + 0.2 * p.y() / half_fov.y() +
                                       0.5 * p.z() / half_fov.z());
        ASSERT_GE(bias, 0.9 - 1e-12);
        ASSERT_LE(bias, 1.1 + 1e-12);
        const int l = ph->labels.at(i, j, k);
        const double residual = ph->image.at(i, j, k) - means[l] * bias;
        n[l] += 1;
        sum[l] += residual;
        sum2[l] += residual * residual;
      }
  for (int l = 0; l <= 5; ++l) {
    SCOPED_TRACE("label " + std::to_string(l));
    ASSERT_GT(n[l], 1000);
    const double mean = sum[l] / n[l];
    const double sigma = std::sqrt(sum2[l] / n[l] - mean * mean);
    // The residual is N(0, 20²): its sample mean is within 5 standard errors of 0, and its sample
    // sigma within 5 standard errors (σ/√(2n)) of 20.
    EXPECT_NEAR(mean, 0, 5 * 20 / std::sqrt(n[l]));
    EXPECT_NEAR(sigma, 20, 5 * 20 / std::sqrt(2 * n[l]));
  }
}

TEST(ScanPhantom, RejectsBadOptions) {
  PhantomOptions o;
  o.dims = {0, 10, 10};
  EXPECT_EQ(MakeScanPhantom(o).error().field, "dims");
  o = {};
  o.spacing_mm = {0.5, -1, 0.5};
  EXPECT_EQ(MakeScanPhantom(o).error().field, "spacing_mm");
  o = {};
  o.bias_amplitude = 1.5;
  EXPECT_EQ(MakeScanPhantom(o).error().field, "bias_amplitude");
}

}  // namespace
}  // namespace jointsynth
