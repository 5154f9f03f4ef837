// Tests sim/search/axis_fit.h: finite helical axes of known screws, the axis fitted to a synthetic path about
// a known axis (exact, and with seeded pose noise against a predicted error), the anatomical angle
// convention of the screw phantoms, and degenerate paths.
#include "sim/search/axis_fit.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The angle between two lines (directions of either sign), radians.
double LineAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.normalized().cross(b.normalized()).norm(), std::abs(a.normalized().dot(b.normalized())));
}

// Distance from p to the line through c with unit direction n.
double DistanceToLine(const Eigen::Vector3d& p, const Eigen::Vector3d& c, const Eigen::Vector3d& n) {
  return (p - c).cross(n).norm();
}

// A screw: rotation by angle about the line (c, n), then a slide along n.
Eigen::Isometry3d Screw(const Eigen::Vector3d& n, const Eigen::Vector3d& c, double angle_rad, double slide_mm) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle_rad, n).toRotationMatrix();
  X.translation() = c - X.linear() * c + slide_mm * n;
  return X;
}

Eigen::Vector3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

TEST(HelicalAxis, KnownScrew) {
  // 90° about +z through (1, 0, 0), sliding 2 mm: the axis is x = 1, y = 0.
  const Eigen::Isometry3d from = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d to = Screw(Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1, 0, 0), M_PI / 2, 2.0);
  const HelicalAxis axis = FiniteHelicalAxis(from, to, Eigen::Vector3d(5, 5, 7));
  ASSERT_TRUE(axis.valid);
  EXPECT_NEAR(axis.angle_rad, M_PI / 2, 1e-15);
  EXPECT_NEAR(axis.translation_mm, 2.0, 1e-14);
  EXPECT_LT((axis.direction_W - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((axis.point_W_mm - Eigen::Vector3d(1, 0, 7)).norm(), 1e-14);  // closest to the reference

  // The same motion taken the other way round is −90° about +z, reported as +90° about −z.
  const HelicalAxis back = FiniteHelicalAxis(to, from, Eigen::Vector3d(5, 5, 7));
  EXPECT_NEAR(back.angle_rad, M_PI / 2, 1e-15);
  EXPECT_LT((back.direction_W + Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_NEAR(back.translation_mm, 2.0, 1e-14);  // −2 mm along +z is +2 mm along −z
  EXPECT_LT((back.point_W_mm - Eigen::Vector3d(1, 0, 7)).norm(), 1e-14);

  // 270° is 90° the other way; 180° (cot(θ/2) = 0) still finds the axis.
  const HelicalAxis big = FiniteHelicalAxis(from, Screw(Eigen::Vector3d::UnitX(), Eigen::Vector3d(0, 2, 3), 1.5 * M_PI, 0),
                                            Eigen::Vector3d::Zero());
  EXPECT_NEAR(big.angle_rad, M_PI / 2, 1e-14);
  EXPECT_LT((big.direction_W + Eigen::Vector3d::UnitX()).norm(), 1e-14);
  EXPECT_LT((big.point_W_mm - Eigen::Vector3d(0, 2, 3)).norm(), 1e-13);
  const HelicalAxis half = FiniteHelicalAxis(from, Screw(Eigen::Vector3d::UnitY(), Eigen::Vector3d(4, 0, -1), M_PI, 0.5),
                                             Eigen::Vector3d::Zero());
  EXPECT_NEAR(half.angle_rad, M_PI, 1e-14);
  EXPECT_NEAR(std::abs(half.translation_mm), 0.5, 1e-14);
  EXPECT_LT((half.point_W_mm - Eigen::Vector3d(4, 0, -1)).norm(), 1e-13);
}

TEST(HelicalAxis, RelativeToAMovedStartAndTinyRotations) {
  // The helical axis of from→to does not depend on where "from" itself was: compose with any X_0.
  std::mt19937 rng(3);
  const Eigen::Vector3d n = RandomUnit(rng), c(3, -4, 12);
  const Eigen::Isometry3d X0 = Screw(RandomUnit(rng), Eigen::Vector3d(-7, 1, 2), 0.7, 1.0);
  const Eigen::Isometry3d step = Screw(n, c, 2.5 * kDeg, 0.3);
  const HelicalAxis axis = FiniteHelicalAxis(X0, step * X0, Eigen::Vector3d::Zero());
  ASSERT_TRUE(axis.valid);
  EXPECT_NEAR(axis.angle_rad, 2.5 * kDeg, 1e-14);
  EXPECT_LT((axis.direction_W - n).norm(), 1e-12);
  EXPECT_NEAR(axis.translation_mm, 0.3, 1e-12);
  EXPECT_LT(DistanceToLine(axis.point_W_mm, c, n), 1e-11);
  EXPECT_NEAR(axis.point_W_mm.dot(n), 0.0, 1e-11);  // closest to the reference (the origin)

  // A rotation below the threshold is flagged, with no NaN: the identity and a pure translation.
  for (const Eigen::Isometry3d& X : {Eigen::Isometry3d::Identity(),
                                     Eigen::Isometry3d(Eigen::Translation3d(1, 2, 3)),
                                     Screw(n, c, 1e-9, 0.1)}) {
    const HelicalAxis tiny = FiniteHelicalAxis(Eigen::Isometry3d::Identity(), X, Eigen::Vector3d(1, 1, 1));
    EXPECT_FALSE(tiny.valid);
    EXPECT_TRUE(tiny.direction_W.allFinite() && tiny.point_W_mm.allFinite());
    EXPECT_TRUE(std::isfinite(tiny.angle_rad) && std::isfinite(tiny.translation_mm));
    EXPECT_EQ(tiny.direction_W, Eigen::Vector3d::Zero());
    EXPECT_EQ(tiny.point_W_mm, Eigen::Vector3d(1, 1, 1));
  }
}

// the screw phantoms' convention: superior +y, anterior +z, medial +x, and the axis
// (cos A·sin B, sin A, cos A·cos B) has inclination A and deviation B.
TEST(AxisAngles, PhantomConvention) {
  const AnatomicalFrame frame{Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()};
  for (const double A : {-42.0, -10.0, 0.0, 16.0, 42.0, 65.0, 89.0}) {
    for (const double B : {-36.0, -16.0, 0.0, 8.0, 16.0, 23.0, 33.0, 80.0}) {
      const Eigen::Vector3d d(std::cos(A * kDeg) * std::sin(B * kDeg), std::sin(A * kDeg),
                              std::cos(A * kDeg) * std::cos(B * kDeg));
      for (const double sign : {1.0, -1.0}) {  // either sense of the same axis
        double inclination = 0, deviation = 0;
        InclinationDeviation(sign * d, frame, &inclination, &deviation);
        EXPECT_NEAR(inclination, A, 1e-12) << A << " " << B;
        EXPECT_NEAR(deviation, B, 1e-12) << A << " " << B;
      }
    }
  }
  // A frame turned by any rotation, with the direction turned with it, reports the same angles;
  // a left-side frame (medial = −x) mirrors the deviation.
  std::mt19937 rng(11);
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(1.1, RandomUnit(rng)).toRotationMatrix();
  const AnatomicalFrame turned{Q * frame.superior_W, Q * frame.anterior_W, Q * frame.medial_W};
  const Eigen::Vector3d d(std::cos(42 * kDeg) * std::sin(16 * kDeg), std::sin(42 * kDeg),
                          std::cos(42 * kDeg) * std::cos(16 * kDeg));
  double inclination = 0, deviation = 0;
  InclinationDeviation(Q * d, turned, &inclination, &deviation);
  EXPECT_NEAR(inclination, 42.0, 1e-12);
  EXPECT_NEAR(deviation, 16.0, 1e-12);
  const AnatomicalFrame left{Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitX()};
  InclinationDeviation(d, left, &inclination, &deviation);
  EXPECT_NEAR(inclination, 42.0, 1e-12);
  EXPECT_NEAR(deviation, -16.0, 1e-12);
  // Orientation rule: anterior first; an exactly transverse-lateral axis points superior, then medial.
  EXPECT_EQ(OrientAnatomically(Eigen::Vector3d(0.3, 0.2, -0.9), frame), Eigen::Vector3d(-0.3, -0.2, 0.9));
  EXPECT_EQ(OrientAnatomically(Eigen::Vector3d(0.6, -0.8, 0), frame), Eigen::Vector3d(-0.6, 0.8, 0));
  EXPECT_EQ(OrientAnatomically(Eigen::Vector3d(-1, 0, 0), frame), Eigen::Vector3d(1, 0, 0));
}

struct SyntheticPath {
  Eigen::Vector3d n, c, origin;
  std::vector<double> angles_rad;
  std::vector<Eigen::Isometry3d> motions;
};

// Rotation about (c, n) from −10° to +10° by 2.5° (the phantoms' roll range, docs/method.md#why-the-thesis-method-fails), sliding 0.02 mm/°.
SyntheticPath MakePath(std::mt19937& rng, const Eigen::Vector3d& n) {
  SyntheticPath path;
  std::uniform_real_distribution<double> uniform(-30, 30);
  path.n = n;
  path.c = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
  path.origin = path.c + 20.0 * n.unitOrthogonal() + 5.0 * n;  // the body's origin, 20 mm off the axis
  for (int k = 0; k <= 8; ++k) {
    const double angle = (-10.0 + 2.5 * k) * kDeg;
    path.angles_rad.push_back(angle);
    path.motions.push_back(Screw(n, path.c, angle, 0.02 * angle / kDeg));
  }
  return path;
}

TEST(AxisFit, ExactPathIsRecovered) {
  std::mt19937 rng(2024);
  const AnatomicalFrame frame{Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()};
  for (int trial = 0; trial < 5; ++trial) {
    const SyntheticPath path = MakePath(rng, RandomUnit(rng));
    const AxisFit fit = FitAxis(path.motions, path.origin, frame);
    ASSERT_TRUE(fit.valid);
    EXPECT_EQ(fit.valid_steps, 8);
    ASSERT_EQ(fit.per_step.size(), 8u);
    EXPECT_LT(LineAngle(fit.direction_W, path.n), 1e-9);
    EXPECT_LT(DistanceToLine(fit.point_W_mm, path.c, path.n), 1e-9);
    const Eigen::Vector3d closest = path.c + path.n.dot(path.origin - path.c) * path.n;
    EXPECT_LT((fit.point_W_mm - closest).norm(), 1e-9);
    EXPECT_LT(fit.dispersion_deg, 1e-7);
    EXPECT_NEAR(fit.total_rotation_deg, 20.0, 1e-9);
    EXPECT_GE(fit.direction_W.dot(frame.anterior_W), 0.0);
    // The reported angles, computed here from the true axis by the definition.
    const Eigen::Vector3d d = path.n.z() >= 0 ? path.n : Eigen::Vector3d(-path.n);
    EXPECT_NEAR(fit.inclination_deg, std::asin(d.y()) / kDeg, 1e-7);
    EXPECT_NEAR(fit.deviation_deg, std::atan2(d.x(), d.z()) / kDeg, 1e-7);
    for (const HelicalAxis& step : fit.per_step) {
      ASSERT_TRUE(step.valid);
      EXPECT_NEAR(step.angle_rad, 2.5 * kDeg, 1e-12);
      EXPECT_LT((step.direction_W - path.n).norm(), 1e-9);  // angles increase: the positive sense is +n
      EXPECT_NEAR(step.translation_mm, 0.05, 1e-9);
      EXPECT_LT((step.point_W_mm - closest).norm(), 1e-9);
    }
    ASSERT_TRUE(fit.mean_of_steps.valid);
    EXPECT_LT(LineAngle(fit.mean_of_steps.direction_W, path.n), 1e-9);
    EXPECT_LT((fit.mean_of_steps.point_W_mm - closest).norm(), 1e-9);
  }
}

TEST(AxisFit, DefaultFrameIsDesignSection15) {
  // One AnatomicalFrame for the scene, the axis fit and the renderer: superior +y, anterior +z,
  // medial −x (the default [anatomy] of docs/scenes.md). An axis tilted towards +x then deviates laterally.
  const AnatomicalFrame frame;
  EXPECT_EQ(frame.superior_W, Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(frame.anterior_W, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(frame.medial_W, Eigen::Vector3d(-1, 0, 0));
  double inclination = 0, deviation = 0;
  InclinationDeviation(Eigen::Vector3d(std::sin(16 * kDeg), 0, std::cos(16 * kDeg)), frame, &inclination, &deviation);
  EXPECT_NEAR(inclination, 0.0, 1e-12);
  EXPECT_NEAR(deviation, -16.0, 1e-12);
}

TEST(AxisFit, PhantomAxisReportsItsAngles) {
  // The screw joint of docs/method.md#why-the-thesis-method-fails: inclined 42°, deviating 16°, in the screw phantoms' frame.
  const AnatomicalFrame frame{Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()};
  const Eigen::Vector3d n(std::cos(42 * kDeg) * std::sin(16 * kDeg), std::sin(42 * kDeg),
                          std::cos(42 * kDeg) * std::cos(16 * kDeg));
  std::mt19937 rng(5);
  for (const double sign : {1.0, -1.0}) {  // the path's rotation sense does not change the report
    const SyntheticPath path = MakePath(rng, sign * n);
    const AxisFit fit = FitAxis(path.motions, path.origin, frame);
    ASSERT_TRUE(fit.valid);
    EXPECT_NEAR(fit.inclination_deg, 42.0, 1e-9);
    EXPECT_NEAR(fit.deviation_deg, 16.0, 1e-9);
    EXPECT_NEAR(fit.mean_of_steps.inclination_deg, 42.0, 1e-9);
    EXPECT_NEAR(fit.mean_of_steps.deviation_deg, 16.0, 1e-9);
  }
}

TEST(AxisFit, BackAndForthPathHasNoDispersion) {
  // Per-step axes flip sense when the motion reverses; as lines they still coincide.
  std::mt19937 rng(8);
  const Eigen::Vector3d n = RandomUnit(rng), c(1, 2, 3);
  std::vector<Eigen::Isometry3d> motions;
  for (const double a : {0.0, 5.0, 10.0, 5.0, -5.0, 0.0}) motions.push_back(Screw(n, c, a * kDeg, 0));
  const AxisFit fit = FitAxis(motions, Eigen::Vector3d::Zero(), AnatomicalFrame{});
  ASSERT_TRUE(fit.valid);
  EXPECT_LT(fit.dispersion_deg, 1e-7);
  EXPECT_LT(LineAngle(fit.direction_W, n), 1e-9);
  EXPECT_LT(DistanceToLine(fit.point_W_mm, c, n), 1e-9);
  EXPECT_NEAR(fit.total_rotation_deg, 15.0, 1e-9);
  EXPECT_LT(LineAngle(fit.mean_of_steps.direction_W, n), 1e-9);
}

// Each frame gets a random rotation about the body's current origin (each component N(0, σ_r)) and a
// random translation (each component N(0, σ_t)).
std::vector<Eigen::Isometry3d> AddNoise(const SyntheticPath& path, double sigma_r_rad, double sigma_t_mm,
                                        std::mt19937& rng) {
  std::normal_distribution<double> normal;
  std::vector<Eigen::Isometry3d> noisy;
  for (const Eigen::Isometry3d& X : path.motions) {
    const Eigen::Vector3d delta(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d p = X * path.origin;
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    D.linear() = Eigen::AngleAxisd(sigma_r_rad * delta.norm(), delta.normalized()).toRotationMatrix();
    D.translation() = p - D.linear() * p + sigma_t_mm * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    noisy.push_back(D * X);
  }
  return noisy;
}

// The fit's error, predicted to first order. The rotation vector of frame k is θ_k·n + δ_k, and a
// fixed axis tilted by ε predicts θ_k·(n + ε); the direction fit is the principal direction of the
// centred rotation vectors (Σ_{i<j} (2I − R_ij − R_ijᵀ) ≈ N·Σ_k (φ_k − φ̄)(φ_k − φ̄)ᵀ), so each
// component of ε ⟂ n is an ordinary least-squares slope: σ_ε = σ_r / sqrt(Σ_k (θ_k − θ̄)²).
// For −10°..10° by 2.5° that sum is 375 deg², so σ_ε = 0.1° / 19.36° rad = 0.296° per component and
// the RMS angle is √2 of that, 0.418°. A per-step axis over Δθ = 2.5° sees δ_{k+1} − δ_k, so its
// tilt is √2·σ_r/Δθ per component, and the dispersion (RMS angle) is 2·σ_r/Δθ = 4.58°. The mean of
// the per-step axes telescopes to (δ_last − δ_first)/20°: √2·0.1°/20° = 0.405° per component.
constexpr double kSigmaR = 0.1 * kDeg;
constexpr double kSigmaT = 0.05;

TEST(AxisFit, NoisyPathWithinThePredictedError) {
  std::mt19937 rng(99);
  const SyntheticPath path = MakePath(rng, RandomUnit(rng));
  const AxisFit fit = FitAxis(AddNoise(path, kSigmaR, kSigmaT, rng), path.origin, AnatomicalFrame{});
  ASSERT_TRUE(fit.valid);
  // 4σ per component of the 2-D tilt: |ε| > 4σ has probability e^{−8} ≈ 3e-4.
  EXPECT_LT(LineAngle(fit.direction_W, path.n), 4 * 0.296 * kDeg);
  // The axis's position: in-plane noise of σ_t plus σ_r × 20 mm (the origin's lever about the axis),
  // √(0.05² + 0.035²) = 0.061 mm, over the same 0.338 rad of rotation: 0.18 mm per component; 4σ.
  EXPECT_LT(DistanceToLine(fit.point_W_mm, path.c, path.n), 4 * 0.18);
  EXPECT_GT(fit.dispersion_deg, 0.5 * 4.58);
  EXPECT_LT(fit.dispersion_deg, 1.6 * 4.58);
}

TEST(AxisFit, NoisyPathErrorStatisticsMatchThePrediction) {
  std::mt19937 rng(12345);
  constexpr int kTrials = 200;
  double fit_sq = 0, mean_sq = 0, dispersion_sq = 0, point_sq = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const SyntheticPath path = MakePath(rng, RandomUnit(rng));
    const AxisFit fit = FitAxis(AddNoise(path, kSigmaR, kSigmaT, rng), path.origin, AnatomicalFrame{});
    ASSERT_TRUE(fit.valid);
    fit_sq += std::pow(LineAngle(fit.direction_W, path.n) / kDeg, 2);
    mean_sq += std::pow(LineAngle(fit.mean_of_steps.direction_W, path.n) / kDeg, 2);
    dispersion_sq += std::pow(fit.dispersion_deg, 2);
    point_sq += std::pow(DistanceToLine(fit.point_W_mm, path.c, path.n), 2);
  }
  const double fit_rms = std::sqrt(fit_sq / kTrials), mean_rms = std::sqrt(mean_sq / kTrials);
  const double dispersion_rms = std::sqrt(dispersion_sq / kTrials);
  const double point_rms = std::sqrt(point_sq / kTrials);
  // 200 trials of a 2-dof error: the RMS is known to ±5% (1σ); ±20% allows for the linearisation.
  EXPECT_NEAR(fit_rms, 0.418, 0.2 * 0.418);
  EXPECT_NEAR(mean_rms, std::sqrt(2.0) * 0.405, 0.2 * std::sqrt(2.0) * 0.405);
  EXPECT_NEAR(dispersion_rms, 4.58, 0.2 * 4.58);
  EXPECT_LT(point_rms, 1.5 * std::sqrt(2.0) * 0.18);
  // docs/method.md#one-fitted-axis: one axis fitted to all frames beats the average of per-step axes.
  EXPECT_LT(fit_rms, mean_rms);
}

TEST(AxisFit, PureTranslationIsInvalidNotNaN) {
  std::vector<Eigen::Isometry3d> motions;
  for (int k = 0; k < 6; ++k) motions.push_back(Eigen::Isometry3d(Eigen::Translation3d(0.5 * k, -0.2 * k, 0.1 * k)));
  const AxisFit fit = FitAxis(motions, Eigen::Vector3d(1, 2, 3), AnatomicalFrame{});
  EXPECT_FALSE(fit.valid);
  EXPECT_FALSE(fit.mean_of_steps.valid);
  EXPECT_EQ(fit.valid_steps, 0);
  EXPECT_EQ(fit.per_step.size(), 5u);
  EXPECT_TRUE(fit.direction_W.allFinite() && fit.point_W_mm.allFinite());
  EXPECT_TRUE(std::isfinite(fit.inclination_deg) && std::isfinite(fit.deviation_deg) &&
              std::isfinite(fit.dispersion_deg));
  for (const HelicalAxis& step : fit.per_step) {
    EXPECT_FALSE(step.valid);
    EXPECT_NEAR(step.translation_mm, std::sqrt(0.25 + 0.04 + 0.01), 1e-12);
  }
  // One motion, or none, has no axis either.
  EXPECT_FALSE(FitAxis({Eigen::Isometry3d::Identity()}, Eigen::Vector3d::Zero(), AnatomicalFrame{}).valid);
  EXPECT_FALSE(FitAxis({}, Eigen::Vector3d::Zero(), AnatomicalFrame{}).valid);
}

}  // namespace
}  // namespace jointsynth
