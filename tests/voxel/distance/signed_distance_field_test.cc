// SignedDistanceField (voxel/distance/signed_distance_field.h): the field against exact distances on
// an icosphere (brute force with the winding-number sign, and the analytic sphere within its
// tessellation), on a box (closed form), on a voxel body's surface and on a real calcaneus; its
// derivatives against central differences of the interpolant itself; its per-cell lower bound against
// a dense sampling of the cell; determinism; errors.
#include "voxel/distance/signed_distance_field.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/real_data.h"
#include "tests/voxel/distance/distance_reference.h"
#include "voxel/base/demand.h"
#include "voxel/distance/closed_mesh.h"
#include "voxel/distance/triangle_bvh.h"
#include "voxel/geometry/mesh_io.h"

namespace jointsynth {
namespace {

using distance_test::BoxMesh;
using distance_test::BoxSignedDistance;
using distance_test::BruteSignedDistance;
using distance_test::IcoSphere;
using distance_test::IcoSphereTessellation;

const Eigen::Vector3d kSphereCentre(1.3, -2.1, 0.7);
constexpr double kSphereRadius = 10.0;

const SignedDistanceField& SphereField() {
  static const SignedDistanceField field = [] {
    Expected<SignedDistanceField> f =
        SignedDistanceField::FromMesh(IcoSphere(4, kSphereRadius, kSphereCentre), SignedDistanceFieldOptions{}, 2);
    JOINTSYNTH_DEMAND(f.ok());
    return std::move(f).value();
  }();
  return field;
}

// A random point whose distance from the sphere's centre is uniform in [r0, r1].
Eigen::Vector3d RandomAroundSphere(std::mt19937_64& rng, double r0, double r1) {
  std::normal_distribution<double> n;
  std::uniform_real_distribution<double> u(r0, r1);
  return kSphereCentre + u(rng) * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

struct ErrorStats {
  double max = 0, sum2 = 0;
  int n = 0;
  void Add(double e) {
    max = std::max(max, std::abs(e));
    sum2 += e * e;
    ++n;
  }
  double rms() const { return n > 0 ? std::sqrt(sum2 / n) : 0; }
};

TEST(SignedDistanceField, DefaultOptions) {
  const SignedDistanceFieldOptions o;
  EXPECT_EQ(o.spacing_mm, 0.5);
  EXPECT_EQ(o.band_inside_mm, 2.0);
  EXPECT_EQ(o.band_outside_mm, 3.0);
}

// The field against the mesh's exact signed distance (a loop over all 5120 triangles, the sign by the
// winding number) at random points of the band, and the mesh against the analytic sphere.
TEST(SignedDistanceField, SphereAgainstBruteForceAndAnalytic) {
  const TriangleMesh mesh = IcoSphere(4, kSphereRadius, kSphereCentre);
  const SignedDistanceField& field = SphereField();
  const double tessellation = IcoSphereTessellation(mesh, kSphereRadius, kSphereCentre);
  ASSERT_GT(tessellation, 0.0);
  ASSERT_LT(tessellation, 0.012);  // level 4 at 10 mm: triangles within 0.0114 mm of the sphere
  std::mt19937_64 rng(11);
  ErrorStats to_mesh, to_sphere;
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector3d p = RandomAroundSphere(rng, kSphereRadius - 1.95, kSphereRadius + 2.95);
    const double exact = BruteSignedDistance(mesh, p);
    const double analytic = (p - kSphereCentre).norm() - kSphereRadius;
    ASSERT_LE(std::abs(exact - analytic), tessellation + 1e-12) << p.transpose();
    const DistanceSample s = field.Evaluate(p, false);
    ASSERT_TRUE(s.in_band) << p.transpose() << " exact " << exact;
    to_mesh.Add(s.distance_mm - exact);
    to_sphere.Add(s.distance_mm - analytic);
  }
  // Measured: max 0.0065 mm, RMS 0.0019 mm against the mesh (h = 0.5 mm). The sphere's distance is
  // smooth in the band (no medial axis within 2 mm inside); the mesh's is piecewise: flat over each
  // face, cylindrical and spherical in the narrow wedges over its edges and vertices (3.8° apart),
  // whose jumps of curvature the interpolant averages.
  std::printf("sphere, h = 0.5 mm: field - mesh max %.4f rms %.5f; field - sphere max %.4f (tessellation %.4f)\n",
              to_mesh.max, to_mesh.rms(), to_sphere.max, tessellation);
  EXPECT_LE(to_mesh.max, 0.05);
  EXPECT_LE(to_mesh.max, 0.01);
  EXPECT_LE(to_sphere.max, 0.01 + tessellation);
}

// The box's exact signed distance in closed form. Inside it has kinks on the planes that bisect each
// edge (the medial axis, where the nearest face changes); outside it is C¹ but turns by 90° around
// each edge within a radius that shrinks to 0 at the edge, so at the lattice's scale the edges are
// kinks too. No C¹ interpolant can follow a kink: it rounds it off by up to ~0.19·h·|Δ∇s| (the
// worst case of Catmull-Rom on |x|), |Δ∇s| = √2 for a 90° turn.
TEST(SignedDistanceField, BoxAgainstClosedForm) {
  const Eigen::Vector3d centre(0.3, -0.2, 0.45), half(6.0, 5.0, 4.0);
  const TriangleMesh mesh = BoxMesh(centre, half);
  Expected<SignedDistanceField> field = SignedDistanceField::FromMesh(mesh, SignedDistanceFieldOptions{}, 2);
  ASSERT_TRUE(field.ok()) << field.error().ToString();
  const double h = field->spacing_mm();
  const double support = 2 * std::sqrt(3.0) * h;  // the interpolant reads nodes this far from the point
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ErrorStats smooth, near_medial;
  int brute_checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p = centre + (half + Eigen::Vector3d::Constant(3.0)).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const double exact = BoxSignedDistance(p, centre, half);
    if (exact < -1.95 || exact > 2.95) continue;
    if (brute_checked < 200) {  // the closed form against brute force with the winding-number sign
      EXPECT_NEAR(BruteSignedDistance(mesh, p), exact, 1e-12);
      ++brute_checked;
    }
    const DistanceSample s = field->Evaluate(p, false);
    ASSERT_TRUE(s.in_band) << p.transpose();
    // How far p is from a kink: inside, from the medial planes (the gap between the distances to
    // the two nearest faces, over √2); outside, from the nearest of the 12 edges.
    double kink = std::numeric_limits<double>::infinity();
    if (exact < 0) {
      Eigen::Vector3d d = half - (p - centre).cwiseAbs();
      std::sort(d.data(), d.data() + 3);
      kink = (d[1] - d[0]) / std::sqrt(2.0);
    } else {
      for (const auto& t : mesh.triangles) {
        for (int e = 0; e < 3; ++e) {
          const Eigen::Vector3d a = mesh.vertices[t[e]], b = mesh.vertices[t[(e + 1) % 3]];
          if (((a - b).array() != 0).count() != 1) continue;  // a face diagonal, not a box edge
          kink = std::min(kink, distance_test::SegmentDistance(p, a, b));
        }
      }
    }
    (kink > support ? smooth : near_medial).Add(s.distance_mm - exact);
  }
  std::printf("box, h = 0.5 mm: farther than %.2f mm from a kink max %.4f rms %.5f (%d points); nearer max %.4f "
              "rms %.5f (%d points)\n",
              support,
              smooth.max, smooth.rms(), smooth.n, near_medial.max, near_medial.rms(), near_medial.n);
  // Measured at h = 0.5 mm: max 0.0062, RMS 0.0008 mm farther than the support (1.73 mm) from a
  // kink; max 0.101, RMS 0.013 mm nearer.
  EXPECT_GT(smooth.n, 2000);
  EXPECT_GT(near_medial.n, 300);
  EXPECT_LE(smooth.max, 0.05);
  EXPECT_LE(near_medial.max, 0.2 * h * std::sqrt(2.0));
}

// Near the band's edges the interpolant still reads exact nodes (those one and two cells beyond).
TEST(SignedDistanceField, ExactUpToTheBandEdges) {
  const SignedDistanceField& field = SphereField();
  const TriangleBvh bvh(IcoSphere(4, kSphereRadius, kSphereCentre));
  std::mt19937_64 rng(13);
  for (const double s : {-1.985, -1.97, 2.95, 2.985}) {
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d p = RandomAroundSphere(rng, kSphereRadius + s, kSphereRadius + s);
      const double exact = bvh.SignedDistance_mm(p);  // within the tessellation (0.0114 mm) of s
      const DistanceSample sample = field.Evaluate(p, true);
      ASSERT_TRUE(sample.in_band) << s;
      EXPECT_NEAR(sample.distance_mm, exact, 0.01) << p.transpose();
      EXPECT_TRUE(sample.gradient_F.allFinite() && sample.hessian_F.allFinite());
    }
  }
}

TEST(SignedDistanceField, ClampedBeyondTheBand) {
  const SignedDistanceField& field = SphereField();
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(kSphereCentre), Eigen::Vector3d(kSphereCentre + Eigen::Vector3d(0, 0, 5)),
                                   Eigen::Vector3d(kSphereCentre + Eigen::Vector3d(7.5, 0, 0))}) {
    const DistanceSample s = field.Evaluate(p, true);
    EXPECT_FALSE(s.in_band);
    EXPECT_EQ(s.distance_mm, -2.0);
    EXPECT_EQ(s.gradient_F, Eigen::Vector3d::Zero());
    EXPECT_EQ(s.hessian_F, Eigen::Matrix3d::Zero());
    EXPECT_EQ(field.Distance_mm(p), -2.0);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(kSphereCentre + Eigen::Vector3d(0, 13.5, 0)),
                                   Eigen::Vector3d(kSphereCentre + Eigen::Vector3d(0, 0, 50)), Eigen::Vector3d(1e9, 0, 0),
                                   Eigen::Vector3d(nan, 0, 0)}) {
    const DistanceSample s = field.Evaluate(p, false);
    EXPECT_FALSE(s.in_band);
    EXPECT_EQ(s.distance_mm, 3.0);
    EXPECT_EQ(s.gradient_F, Eigen::Vector3d::Zero());
    EXPECT_EQ(field.Distance_mm(p), 3.0);
  }
}

// The gradient and Hessian are the interpolant's own derivatives: central differences of
// Distance_mm (the value-only path) and of the gradient agree to their truncation and round-off.
TEST(SignedDistanceField, DerivativesMatchFiniteDifferences) {
  const SignedDistanceField& field = SphereField();
  const double h = field.spacing_mm();
  std::mt19937_64 rng(14);
  const double delta = 1e-5;
  int checked = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d p = RandomAroundSphere(rng, kSphereRadius - 1.8, kSphereRadius + 2.8);
    // Keep p ± delta inside one cell, where the Hessian is smooth.
    const Eigen::Vector3d t = p / h - (p / h).array().floor().matrix();
    if ((t.array() < 1e-3).any() || (t.array() > 1 - 1e-3).any()) continue;
    const DistanceSample s = field.Evaluate(p, true);
    ASSERT_TRUE(s.in_band);
    EXPECT_NEAR(s.distance_mm, field.Distance_mm(p), 1e-13);
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d e = delta * Eigen::Vector3d::Unit(a);
      const double fd = (field.Distance_mm(p + e) - field.Distance_mm(p - e)) / (2 * delta);
      EXPECT_NEAR(s.gradient_F[a], fd, 1e-7) << a;
      const Eigen::Vector3d gfd = (field.Evaluate(p + e, false).gradient_F - field.Evaluate(p - e, false).gradient_F) / (2 * delta);
      for (int b = 0; b < 3; ++b) EXPECT_NEAR(s.hessian_F(b, a), gfd[b], 1e-6) << a << b;
    }
    EXPECT_EQ(s.hessian_F, s.hessian_F.transpose());
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

// C¹ across cell faces: on a face the gradients from either side agree to round-off, and central
// differences across the face match them (a trilinear interpolant's gradient would jump by O(h·κ)).
TEST(SignedDistanceField, GradientContinuousAcrossCellFaces) {
  const SignedDistanceField& field = SphereField();
  const double h = field.spacing_mm();
  std::mt19937_64 rng(15);
  double worst_jump = 0, worst_hessian_jump = 0;
  for (int i = 0; i < 300; ++i) {
    Eigen::Vector3d p = RandomAroundSphere(rng, kSphereRadius - 1.8, kSphereRadius + 2.8);
    const int a = i % 3;
    p[a] = std::round(p[a] / h) * h;  // on a face normal to axis a
    const Eigen::Vector3d e = 1e-9 * Eigen::Vector3d::Unit(a);
    const DistanceSample below = field.Evaluate(p - e, true), above = field.Evaluate(p + e, true);
    ASSERT_TRUE(below.in_band && above.in_band);
    worst_jump = std::max(worst_jump, (below.gradient_F - above.gradient_F).cwiseAbs().maxCoeff());
    worst_hessian_jump = std::max(worst_hessian_jump, (below.hessian_F - above.hessian_F).cwiseAbs().maxCoeff());
    const double delta = 1e-5;
    const Eigen::Vector3d d = delta * Eigen::Vector3d::Unit(a);
    const double fd = (field.Distance_mm(p + d) - field.Distance_mm(p - d)) / (2 * delta);
    EXPECT_NEAR(field.Evaluate(p, false).gradient_F[a], fd, 1e-6);
  }
  // 2e-9 of travel changes the gradient by |H|·2e-9 < 1e-8; the rest is round-off.
  EXPECT_LT(worst_jump, 1e-8);
  // The second derivative is not continuous (Catmull-Rom is C¹, not C²): it does jump somewhere.
  EXPECT_GT(worst_hessian_jump, 1e-6);
}

TEST(SignedDistanceField, UnitGradientInTheBand) {
  const SignedDistanceField& field = SphereField();
  std::mt19937_64 rng(16);
  double worst = 0;
  for (int i = 0; i < 3000; ++i) {
    const DistanceSample s = field.Evaluate(RandomAroundSphere(rng, kSphereRadius - 1.9, kSphereRadius + 2.9), false);
    ASSERT_TRUE(s.in_band);
    worst = std::max(worst, std::abs(s.gradient_F.norm() - 1));
  }
  // Measured 0.017: the icosphere's own kinks (3.8° between neighbouring triangles) rounded off.
  std::printf("sphere, h = 0.5 mm: max | |grad s| - 1 | = %.4f\n", worst);
  EXPECT_LT(worst, 0.03);
}

// DistanceLowerBound_mm bounds the interpolant over the whole cell: checked against a dense brute-force
// sampling of Distance_mm over the cell (9³ points, corners included) on the sphere and on the box,
// whose edges and corners are kinks; and it is tight to the cell's extent.
TEST(SignedDistanceField, LowerBoundHoldsOverTheWholeCell) {
  const Eigen::Vector3d centre(0.3, -0.2, 0.45), half(6.0, 5.0, 4.0);
  Expected<SignedDistanceField> box = SignedDistanceField::FromMesh(BoxMesh(centre, half), SignedDistanceFieldOptions{}, 2);
  ASSERT_TRUE(box.ok()) << box.error().ToString();
  struct Case {
    const SignedDistanceField* field;
    Eigen::Vector3d lo, hi;  // where the cells are drawn
  };
  const Eigen::Vector3d reach = Eigen::Vector3d::Constant(kSphereRadius + 4.0);
  for (const Case& c : {Case{&SphereField(), kSphereCentre - reach, kSphereCentre + reach},
                        Case{&*box, centre - half - Eigen::Vector3d::Constant(4.0), centre + half + Eigen::Vector3d::Constant(4.0)}}) {
    const SignedDistanceField& f = *c.field;
    const double h = f.spacing_mm();
    std::mt19937_64 rng(29);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int in_band_cells = 0;
    double worst_gap = 0;  // the largest (cell minimum − bound) over cells inside the band
    for (int n = 0; n < 1500; ++n) {
      const Eigen::Vector3d p = c.lo + (c.hi - c.lo).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
      const Eigen::Vector3d corner = (p / h).array().floor().matrix() * h;  // the cell: nodes sit at ijk·h
      const double bound = f.DistanceLowerBound_mm(p);
      double cell_min = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 9; ++k)
        for (int j = 0; j < 9; ++j)
          for (int i = 0; i < 9; ++i) {
            // Strictly inside the cell (the faces belong to the neighbours' cells by the floor).
            const Eigen::Vector3d q = corner + h * (Eigen::Vector3d(i, j, k) * (0.999 / 8) + Eigen::Vector3d::Constant(0.0005));
            cell_min = std::min(cell_min, f.Distance_mm(q));
            ASSERT_EQ(f.DistanceLowerBound_mm(q), bound) << "one bound per cell";
          }
      ASSERT_LE(bound, cell_min) << p.transpose();
      if (cell_min > -f.band_inside_mm() + h && cell_min < f.band_outside_mm() - 2 * h) {
        ++in_band_cells;
        worst_gap = std::max(worst_gap, cell_min - bound);
      }
    }
    std::printf("lower bound: %d cells in the band, worst (cell minimum - bound) %.4f mm\n", in_band_cells, worst_gap);
    EXPECT_GT(in_band_cells, 50);
    // The control points of a linear function lie on it, so for a nearly linear distance the bound is
    // close to the cell's minimum; near a kink (the box's edges) the rounding lowers it a little more.
    EXPECT_LE(worst_gap, 0.25 * h);
  }
  // The load solve reads s from Evaluate where the layer would read Distance_mm: the same bits.
  std::mt19937_64 rng(31);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p = RandomAroundSphere(rng, kSphereRadius - 2.5, kSphereRadius + 3.5);
    ASSERT_EQ(SphereField().Evaluate(p, true).distance_mm, SphereField().Distance_mm(p));
    ASSERT_EQ(SphereField().Evaluate(p, false).distance_mm, SphereField().Distance_mm(p));
  }
}

// kGradientBound bounds |∇s| everywhere: its constant re-derived here by brute force over the
// Catmull-Rom weights (the largest absolute sum of the derivative's coefficients on the node
// differences, and of the weights), and checked against the gradient and the difference quotients
// of the sphere's and the box's fields (the box's edges and corners are kinks).
TEST(SignedDistanceField, GradientStaysWithinItsBound) {
  double derivative_sum = 0, weight_sum = 0;
  for (int i = 0; i <= 100000; ++i) {
    const double t = i / 100000.0, t2 = t * t, t3 = t2 * t;
    const double d[4] = {0.5 * (-3 * t2 + 4 * t - 1), 0.5 * (9 * t2 - 10 * t), 0.5 * (-9 * t2 + 8 * t + 1), 0.5 * (3 * t2 - 2 * t)};
    const double w[4] = {0.5 * (-t3 + 2 * t2 - t), 0.5 * (3 * t3 - 5 * t2 + 2), 0.5 * (-3 * t3 + 4 * t2 + t), 0.5 * (t3 - t2)};
    // Σₐ dₐvₐ = Σₖ (Σ_{a>k} dₐ)(v_{k+1} − v_k): the coefficients of the three differences.
    derivative_sum = std::max(derivative_sum, std::abs(d[1] + d[2] + d[3]) + std::abs(d[2] + d[3]) + std::abs(d[3]));
    weight_sum = std::max(weight_sum, std::abs(w[0]) + std::abs(w[1]) + std::abs(w[2]) + std::abs(w[3]));
  }
  EXPECT_NEAR(derivative_sum, 1.5, 1e-9);
  EXPECT_NEAR(weight_sum, 1.25, 1e-9);
  EXPECT_LE(std::sqrt(3.0) * derivative_sum * weight_sum * weight_sum, SignedDistanceField::kGradientBound);

  const Eigen::Vector3d centre(0.3, -0.2, 0.45), half(6.0, 5.0, 4.0);
  Expected<SignedDistanceField> box = SignedDistanceField::FromMesh(BoxMesh(centre, half), SignedDistanceFieldOptions{}, 2);
  ASSERT_TRUE(box.ok()) << box.error().ToString();
  const Eigen::Vector3d reach = Eigen::Vector3d::Constant(kSphereRadius + 4.0);
  const std::pair<const SignedDistanceField*, std::pair<Eigen::Vector3d, Eigen::Vector3d>> cases[] = {
      {&SphereField(), {kSphereCentre - reach, kSphereCentre + reach}},
      {&*box, {centre - half - Eigen::Vector3d::Constant(4.0), centre + half + Eigen::Vector3d::Constant(4.0)}}};
  for (const auto& [field, box_lo_hi] : cases) {
    const auto& [lo, hi] = box_lo_hi;
    std::mt19937_64 rng(37);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst_gradient = 0, worst_quotient = 0;
    for (int n = 0; n < 20000; ++n) {
      const Eigen::Vector3d p = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
      worst_gradient = std::max(worst_gradient, field->Evaluate(p, false).gradient_F.norm());
      const Eigen::Vector3d step = 0.05 * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
      worst_quotient = std::max(worst_quotient, std::abs(field->Distance_mm(p + step) - field->Distance_mm(p)) / step.norm());
    }
    std::printf("largest |grad s| %.4f, largest difference quotient %.4f (bound %.2f)\n", worst_gradient, worst_quotient,
                SignedDistanceField::kGradientBound);
    EXPECT_LE(worst_gradient, SignedDistanceField::kGradientBound);
    EXPECT_LE(worst_quotient, SignedDistanceField::kGradientBound);
    EXPECT_GT(worst_gradient, 0.9);  // the points did reach the band
  }
}

// The tricubic's value, gradient and Hessian are the scalar sums of the header bit for bit, with the
// wide instructions the processor offers and without them: recomputed here from the 4×4×4 node values
// (read back as the field's values at the nodes, where the weights are 0, 1, 0, 0), summed along x,
// then y, then z in the order written. Points on a 2⁻²⁰-cell grid: the cell coordinates are exact
// (in the field as here), the weights and their products are not, so a change of order would show.
TEST(SignedDistanceField, TricubicSumsAreTheScalarSumsBitForBit) {
  const SignedDistanceField& field = SphereField();
  const double h = field.spacing_mm();
  ASSERT_EQ(h, 0.5);
  const auto weights = [](double t, double* w, double* d, double* dd) {
    const double t2 = t * t, t3 = t2 * t;
    w[0] = 0.5 * (-t3 + 2 * t2 - t), w[1] = 0.5 * (3 * t3 - 5 * t2 + 2), w[2] = 0.5 * (-3 * t3 + 4 * t2 + t), w[3] = 0.5 * (t3 - t2);
    d[0] = 0.5 * (-3 * t2 + 4 * t - 1), d[1] = 0.5 * (9 * t2 - 10 * t), d[2] = 0.5 * (-9 * t2 + 8 * t + 1), d[3] = 0.5 * (3 * t2 - 2 * t);
    dd[0] = 2 - 3 * t, dd[1] = 9 * t - 5, dd[2] = 4 - 9 * t, dd[3] = 3 * t - 1;
  };
  const bool avx_before = internal::SetTricubicAvx(true);
  int compared = 0;
  for (const bool avx : {false, true}) {
    internal::SetTricubicAvx(avx);
    std::mt19937_64 rng(41);
    std::uniform_int_distribution<int> fraction(0, (1 << 20) - 1);
    for (int n = 0; n < 1500; ++n) {
      const Eigen::Vector3d near = RandomAroundSphere(rng, kSphereRadius - 0.8, kSphereRadius + 0.8);
      int cell[3], fine[3];
      Eigen::Vector3d p;
      double w[3][4], d[3][4], dd[3][4];
      for (int a = 0; a < 3; ++a) {
        cell[a] = static_cast<int>(std::floor(near[a] / h));
        fine[a] = fraction(rng);
        p[a] = h * (cell[a] + fine[a] / 1048576.0);
        weights(fine[a] / 1048576.0, w[a], d[a], dd[a]);
      }
      double node[4][4][4];  // [z][y][x], offsets −1..2
      bool in_band = true;  // a node read back beyond the band is clamped (the field stores it exact)
      for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 4; ++j)
          for (int i = 0; i < 4; ++i) {
            node[k][j][i] = field.Distance_mm(h * Eigen::Vector3d(cell[0] + i - 1, cell[1] + j - 1, cell[2] + k - 1));
            in_band = in_band && node[k][j][i] > -field.band_inside_mm() && node[k][j][i] < field.band_outside_mm();
          }
      if (!in_band) continue;
      ++compared;
      double v = 0, gx = 0, gy = 0, gz = 0, hxx = 0, hyy = 0, hzz = 0, hxy = 0, hxz = 0, hyz = 0;
      for (int k = 0; k < 4; ++k) {
        double pv = 0, px = 0, py = 0, pxx = 0, pyy = 0, pxy = 0;
        for (int j = 0; j < 4; ++j) {
          const double* r = node[k][j];
          const double rv = w[0][0] * r[0] + w[0][1] * r[1] + w[0][2] * r[2] + w[0][3] * r[3];
          const double rd = d[0][0] * r[0] + d[0][1] * r[1] + d[0][2] * r[2] + d[0][3] * r[3];
          const double rdd = dd[0][0] * r[0] + dd[0][1] * r[1] + dd[0][2] * r[2] + dd[0][3] * r[3];
          pv += w[1][j] * rv, px += w[1][j] * rd, py += d[1][j] * rv;
          pxx += w[1][j] * rdd, pyy += dd[1][j] * rv, pxy += d[1][j] * rd;
        }
        v += w[2][k] * pv, gx += w[2][k] * px, gy += w[2][k] * py, gz += d[2][k] * pv;
        hxx += w[2][k] * pxx, hyy += w[2][k] * pyy, hzz += dd[2][k] * pv;
        hxy += w[2][k] * pxy, hxz += d[2][k] * px, hyz += d[2][k] * py;
      }
      const double inverse = 1 / h, i2 = inverse * inverse;
      SCOPED_TRACE(::testing::Message() << "avx " << avx << " point " << p.transpose());
      const DistanceSample with = field.Evaluate(p, true), without = field.Evaluate(p, false);
      ASSERT_TRUE(with.in_band);
      ASSERT_EQ(field.Distance_mm(p), v);
      ASSERT_EQ(with.distance_mm, v);
      ASSERT_EQ(without.distance_mm, v);
      const Eigen::Vector3d gradient = Eigen::Vector3d(gx, gy, gz) * inverse;
      ASSERT_EQ(with.gradient_F, gradient);
      ASSERT_EQ(without.gradient_F, gradient);
      Eigen::Matrix3d hessian;
      hessian << hxx, hxy, hxz, hxy, hyy, hyz, hxz, hyz, hzz;
      hessian *= i2;
      ASSERT_EQ(with.hessian_F, hessian);
    }
  }
  internal::SetTricubicAvx(avx_before);
  EXPECT_GT(compared, 2 * 1200);
}

TEST(SignedDistanceField, SameBitsWhateverTheThreadCount) {
  TriangleMesh blob = IcoSphere(3, 1.0, Eigen::Vector3d::Zero());
  for (Eigen::Vector3d& v : blob.vertices) {
    v = Eigen::Vector3d(9.0, 7.0, 5.0).cwiseProduct(v) * (1.0 + 0.3 * std::sin(4 * v.x()) * std::cos(3 * v.y()));
  }
  SignedDistanceFieldOptions o;
  o.spacing_mm = 0.5;
  const Expected<SignedDistanceField> one = SignedDistanceField::FromMesh(blob, o, 1);
  ASSERT_TRUE(one.ok()) << one.error().ToString();
  ASSERT_GT(one->stats().bricks_kept, 50);
  for (int threads : {2, 5}) {
    const Expected<SignedDistanceField> many = SignedDistanceField::FromMesh(blob, o, threads);
    ASSERT_TRUE(many.ok());
    EXPECT_EQ(many->stats().bricks_kept, one->stats().bricks_kept);
    EXPECT_EQ(many->stats().nodes_computed, one->stats().nodes_computed);
    EXPECT_EQ(many->MemoryBytes(), one->MemoryBytes());
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-14.0, 14.0);
    for (int i = 0; i < 3000; ++i) {
      const Eigen::Vector3d p(u(rng), u(rng), u(rng));
      const DistanceSample a = one->Evaluate(p, true), b = many->Evaluate(p, true);
      ASSERT_EQ(a.in_band, b.in_band);
      ASSERT_EQ(a.distance_mm, b.distance_mm);
      ASSERT_EQ(a.gradient_F, b.gradient_F);
      ASSERT_EQ(a.hessian_F, b.hessian_F);
      ASSERT_EQ(one->DistanceLowerBound_mm(p), many->DistanceLowerBound_mm(p));
    }
  }
}

TEST(SignedDistanceField, Errors) {
  const TriangleMesh box = BoxMesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(2.0));
  auto error_of = [](const TriangleMesh& mesh, const SignedDistanceFieldOptions& o) {
    const Expected<SignedDistanceField> f = SignedDistanceField::FromMesh(mesh, o, 1);
    return f.ok() ? std::string("ok") : f.error().ToString();
  };
  const SignedDistanceFieldOptions fine;
  EXPECT_EQ(error_of(box, fine), "ok");
  EXPECT_EQ(error_of(TriangleMesh{}, fine), "mesh: has no triangles; a signed distance needs a closed surface");
  TriangleMesh open = box;
  open.triangles.pop_back();
  EXPECT_EQ(error_of(open, fine).rfind("mesh: is open: 3 edges belong to one triangle only", 0), 0u) << error_of(open, fine);
  TriangleMesh flipped = box;
  for (auto& t : flipped.triangles) std::swap(t[1], t[2]);
  EXPECT_EQ(error_of(flipped, fine).rfind("mesh: is inside out: its enclosed volume is -64 mm^3", 0), 0u)
      << error_of(flipped, fine);
  SignedDistanceFieldOptions o = fine;
  o.spacing_mm = 0;
  EXPECT_EQ(error_of(box, o), "spacing_mm: expected a positive number of mm, got 0");
  o.spacing_mm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of(box, o), "spacing_mm: expected a positive number of mm, got nan");
  o.spacing_mm = 1e-5;
  EXPECT_EQ(error_of(box, o).rfind("spacing_mm: 1e-05 mm is too fine for this mesh: its lattice would be a grid of", 0), 0u)
      << error_of(box, o);
  o = fine;
  o.band_inside_mm = -1;
  EXPECT_EQ(error_of(box, o), "band_inside_mm: expected a number of mm >= 0, got -1");
  o = fine;
  o.band_outside_mm = std::numeric_limits<double>::infinity();
  EXPECT_EQ(error_of(box, o), "band_outside_mm: expected a number of mm >= 0, got inf");
}

// A voxel body's surface (marching cubes at 0.5) is a closed manifold the field accepts, for shapes
// and for random occupancies (many components, diagonal contacts); the field's sign agrees with the
// occupancy at every voxel centre in the band, and its values with the surface's exact distance.
TEST(SignedDistanceField, VoxelBodySurface) {
  for (int trial = 0; trial < 16; ++trial) {
    std::mt19937_64 rng(100 + trial);
    VoxelGrid grid(Eigen::Vector3i(9, 8, 7), 0.5);
    const double fill = 0.15 + 0.7 * (trial % 8) / 7.0;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 7; ++k) {
      for (int j = 0; j < 8; ++j) {
        for (int i = 0; i < 9; ++i) grid.Set(Eigen::Vector3i(i, j, k), u(rng) < fill);
      }
    }
    if (grid.CountOccupied() == 0) continue;
    const TriangleMesh surface = OccupancySurface_G(grid);
    const Expected<ClosedMeshSummary> closed = CheckClosedMesh(surface);
    ASSERT_TRUE(closed.ok()) << "trial " << trial << ": " << closed.error().ToString();
    EXPECT_EQ(closed->zero_area_triangles, 0);
    SignedDistanceFieldOptions narrow;  // the sign is what is checked here; beyond the band it is the clamp's
    narrow.band_inside_mm = narrow.band_outside_mm = 1.0;
    const Expected<SignedDistanceField> field = SignedDistanceField::FromOccupancy(grid, narrow, 1);
    ASSERT_TRUE(field.ok()) << field.error().ToString();
    for (int k = -2; k < 9; ++k) {
      for (int j = -2; j < 10; ++j) {
        for (int i = -2; i < 11; ++i) {
          const Eigen::Vector3i ijk(i, j, k);
          const DistanceSample s = field->Evaluate(grid.VoxelCentre_G_mm(ijk), false);
          if (grid.occupied(ijk)) {
            EXPECT_LT(s.distance_mm, 0) << "trial " << trial << " voxel " << ijk.transpose();
          } else {
            EXPECT_GT(s.distance_mm, 0) << "trial " << trial << " voxel " << ijk.transpose();
          }
        }
      }
    }
  }
  // A voxelised ball of radius 6 voxels: the field against the surface's exact distance.
  VoxelGrid ball(Eigen::Vector3i(17, 17, 17), 0.5);
  for (int k = 0; k < 17; ++k) {
    for (int j = 0; j < 17; ++j) {
      for (int i = 0; i < 17; ++i) ball.Set(Eigen::Vector3i(i, j, k), (Eigen::Vector3d(i, j, k) - Eigen::Vector3d::Constant(8)).norm() <= 6.0);
    }
  }
  const TriangleMesh surface = OccupancySurface_G(ball);
  const TriangleBvh bvh(surface);
  // The largest turn between neighbouring triangles' normals, |Δ∇s| = 2 sin(turn / 2) at that edge.
  double max_jump = 0;
  {
    std::map<std::pair<int32_t, int32_t>, Eigen::Vector3d> first_normal;
    for (const auto& t : surface.triangles) {
      const Eigen::Vector3d n = (surface.vertices[t[1]] - surface.vertices[t[0]])
                                    .cross(surface.vertices[t[2]] - surface.vertices[t[0]])
                                    .normalized();
      for (int e = 0; e < 3; ++e) {
        const auto key = std::minmax(t[e], t[(e + 1) % 3]);
        const auto [it, fresh] = first_normal.emplace(key, n);
        if (!fresh) max_jump = std::max(max_jump, (it->second - n).norm());
      }
    }
  }
  const Expected<SignedDistanceField> field = SignedDistanceField::FromOccupancy(ball, SignedDistanceFieldOptions{}, 2);
  ASSERT_TRUE(field.ok());
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> u(-1.0, 12.0);
  ErrorStats err;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const double exact = bvh.SignedDistance_mm(p);
    if (exact < -1.95 || exact > 2.95) continue;
    err.Add(field->Evaluate(p, false).distance_mm - exact);
  }
  // The marching-cubes surface is faceted at the voxel scale: its distance has kinks along the
  // edges between facets, rounded off by up to ~0.19·h·|Δ∇s|.
  std::printf("voxel ball surface, h = 0.5 mm: max %.4f rms %.5f (%d points); largest |grad jump| %.3f\n", err.max,
              err.rms(), err.n, max_jump);
  EXPECT_GT(err.n, 1000);
  EXPECT_LE(err.max, 0.2 * 0.5 * max_jump);
}

// The real calcaneus (58,334 triangles): the field at the default spacing against the exact distance
// (TriangleBvh, itself tested against brute force above) at random points near the surface. Where
// the exact gradient turns by more than 30° over the 4×4×4 nodes the interpolant reads (near the
// medial axis: grooves outside, thin walls inside), the error is the kink's rounding, stated apart.
TEST(RealSignedDistanceField, CalcaneusAgainstExactDistance) {
  JOINTSYNTH_REQUIRE_DATA();
  const std::filesystem::path file =
      std::filesystem::path(testing::RealDataDir()) / "jma-subtalar-walk/Norm_01/Norm_01_Calcaneus_Right.stl";
  const Expected<TriangleMesh> mesh = ReadMesh(file);
  ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
  const Expected<SignedDistanceField> field = SignedDistanceField::FromMesh(*mesh, SignedDistanceFieldOptions{}, 2);
  ASSERT_TRUE(field.ok()) << field.error().ToString();
  const TriangleBvh bvh(*mesh);
  const double h = field->spacing_mm();
  std::vector<double> area;
  for (const auto& t : mesh->triangles) {
    area.push_back((mesh->vertices[t[1]] - mesh->vertices[t[0]]).cross(mesh->vertices[t[2]] - mesh->vertices[t[0]]).norm());
  }
  std::mt19937_64 rng(19);
  std::discrete_distribution<size_t> pick(area.begin(), area.end());
  std::uniform_real_distribution<double> u(0.0, 1.0), offset(-2.0, 3.0), jitter(-0.5, 0.5);
  ErrorStats smooth, kinked;
  double worst_unit = 0;
  for (int i = 0; i < 4000; ++i) {
    const auto& t = mesh->triangles[pick(rng)];
    const Eigen::Vector3d a = mesh->vertices[t[0]], b = mesh->vertices[t[1]], c = mesh->vertices[t[2]];
    double x = u(rng), y = u(rng);
    if (x + y > 1) {
      x = 1 - x;
      y = 1 - y;
    }
    const Eigen::Vector3d p = a + x * (b - a) + y * (c - a) + offset(rng) * (b - a).cross(c - a).normalized() +
                              Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    const double exact = bvh.SignedDistance_mm(p);
    if (exact < -1.95 || exact > 2.95) continue;
    const DistanceSample s = field->Evaluate(p, false);
    ASSERT_TRUE(s.in_band) << p.transpose();
    // The largest angle between the exact gradients at the interpolant's 64 nodes.
    const Eigen::Vector3d base = (p / h).array().floor().matrix() * h;
    std::vector<Eigen::Vector3d> g;
    for (int dz = -1; dz <= 2; ++dz) {
      for (int dy = -1; dy <= 2; ++dy) {
        for (int dx = -1; dx <= 2; ++dx) {
          const Eigen::Vector3d q = base + h * Eigen::Vector3d(dx, dy, dz);
          const Closest cq = bvh.ClosestPoint(q);
          g.push_back((q - cq.point) / cq.signed_distance_mm);
        }
      }
    }
    double min_cos = 1;
    for (const auto& g1 : g) {
      for (const auto& g2 : g) min_cos = std::min(min_cos, g1.dot(g2));
    }
    const bool is_smooth = min_cos > std::cos(30.0 / 180.0 * 3.141592653589793);
    (is_smooth ? smooth : kinked).Add(s.distance_mm - exact);
    if (is_smooth) worst_unit = std::max(worst_unit, std::abs(s.gradient_F.norm() - 1));
  }
  std::printf("calcaneus, h = %.2f mm: %d smooth points max %.4f rms %.5f, max | |grad| - 1 | %.3f; %d near a kink "
              "max %.4f rms %.5f; %lld bricks, %.1f MB\n",
              h, smooth.n, smooth.max, smooth.rms(), worst_unit, kinked.n, kinked.max, kinked.rms(),
              static_cast<long long>(field->stats().bricks_kept), field->MemoryBytes() / 1e6);
  EXPECT_GT(smooth.n, 2500);
  EXPECT_LE(smooth.max, 0.05);
  EXPECT_LE(smooth.rms(), 0.005);
  EXPECT_LE(kinked.max, 0.2 * h * 2);  // a kink's rounding: ≤ 0.19·h·|Δ∇s|, |Δ∇s| ≤ 2
  EXPECT_LT(worst_unit, 0.1);
}

}  // namespace
}  // namespace jointsynth
