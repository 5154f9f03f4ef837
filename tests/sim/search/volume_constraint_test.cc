// Tests sim/search/volume_constraint.h on the analytic overlap model of two 2×2×2 unit cubes (the thesis's
// Table 2 kernel, docs/method.md#overlap-volume) and on the worked example of docs/method.md#volume-constraint.
#include "sim/search/volume_constraint.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "voxel/contact/kernel.h"
#include "voxel/contact/overlap_volume.h"
#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

// The exact kernel overlap of two 2×2×2 unit cubes at vertical centre distance t, derived by hand:
// each of the 4 moving voxels of the lower layer sits exactly above a fixed voxel of the upper
// layer at vertical distance d = t − 1 (for 1 ≤ t ≤ 2), every other corner is ≥ 1 away, so
// V = 4·p(t − 1); for 0 ≤ t ≤ 1 the lower layer is fully inside (4) and the upper layer adds 4·p(t).
double TwoCubeOverlap(double t) {
  if (t >= 2) return 0;
  if (t >= 1) return 4 * ParabolicKernel::Value(t - 1);
  return 4 + 4 * ParabolicKernel::Value(t);
}

TEST(VolumeConstraint, AnalyticModelMatchesThesisTable2) {
  // Guards the model used below against the published numbers (docs/method.md#overlap-volume).
  EXPECT_NEAR(TwoCubeOverlap(1.75), 1.124433, 1e-6);
  EXPECT_NEAR(TwoCubeOverlap(0.25), 7.124434, 1e-6);
}

TEST(VolumeConstraint, WorkedExampleOfDesignSection6) {
  VolumeConstraintOptions options;
  options.v0_mm3 = 2.165911;
  options.step_mm = -0.25;
  options.maximum_mm = 20;
  options.accuracy_mm = 1e-4;
  const VolumeConstraintResult r = SolveVolumeConstraint(TwoCubeOverlap, 3.0, options);
  ASSERT_TRUE(r.feasible) << r.reason;
  EXPECT_NEAR(r.y_contact_mm, 1.5, options.accuracy_mm);
  EXPECT_NEAR(r.y_noncontact_mm, 2.0, options.accuracy_mm);
  EXPECT_NEAR(r.D_mm, 0.5, 2 * options.accuracy_mm);
}

TEST(VolumeConstraint, MatchesTheAnalyticInverseForManyV0AndStarts) {
  for (double v0 : {0.1, 0.5, 1.0, 2.0, 3.9, 4.5, 6.0, 7.9}) {
    for (double start : {2.3, 5.0, 1.2, 0.4}) {  // the last two start overlapping: back off first
      for (double accuracy : {1e-2, 1e-3, 1e-5}) {
        VolumeConstraintOptions options;
        options.v0_mm3 = v0;
        options.step_mm = -0.3;
        options.accuracy_mm = accuracy;
        const VolumeConstraintResult r = SolveVolumeConstraint(TwoCubeOverlap, start, options);
        ASSERT_TRUE(r.feasible) << "v0 " << v0 << " start " << start;
        // Invert V analytically: V is strictly decreasing in t on (0, 2).
        double lo = 0, hi = 2;
        for (int i = 0; i < 200; ++i) {
          const double mid = 0.5 * (lo + hi);
          (TwoCubeOverlap(mid) > v0 ? lo : hi) = mid;
        }
        const double t_exact = 0.5 * (lo + hi);
        // The slope |dV/dt| ≥ 4·min|p'| = 4·0.50 on [0, 2], so the y tolerance implied by the
        // stopping rule is accuracy (successive estimates) or 1e-9·V0 / slope.
        EXPECT_NEAR(r.y_contact_mm, t_exact, accuracy) << "v0 " << v0 << " start " << start;
        EXPECT_NEAR(r.y_noncontact_mm, 2.0, accuracy);
        EXPECT_NEAR(r.D_mm, 2.0 - t_exact, 2 * accuracy);
        EXPECT_NEAR(r.volume_mm3, TwoCubeOverlap(r.y_contact_mm), 1e-12);
      }
    }
  }
}

TEST(VolumeConstraint, UnreachableV0IsAFlaggedResult) {
  VolumeConstraintOptions options;
  options.v0_mm3 = 100;  // more than the 8 mm³ the cubes can ever overlap
  options.step_mm = -0.25;
  options.maximum_mm = 10;
  const VolumeConstraintResult r = SolveVolumeConstraint(TwoCubeOverlap, 3.0, options);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.reason.find("V0 is not reached"), std::string::npos) << r.reason;
  EXPECT_FALSE(std::isnan(r.D_mm));
}

TEST(VolumeConstraint, BodiesThatNeverTouchAreAFlaggedResult) {
  VolumeConstraintOptions options;
  options.step_mm = -0.5;
  options.maximum_mm = 5;
  const VolumeConstraintResult r = SolveVolumeConstraint(TwoCubeOverlap, 30.0, options);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.reason.find("never touch"), std::string::npos) << r.reason;
}

TEST(VolumeConstraint, OverlapThatNeverClearsIsAFlaggedResult) {
  VolumeConstraintOptions options;
  options.maximum_mm = 1;
  const VolumeConstraintResult r =
      SolveVolumeConstraint([](double) { return 5.0; }, 0.0, options);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.reason.find("still overlap"), std::string::npos) << r.reason;
}

TEST(VolumeConstraint, WorksOnTheRealKernelOverlap) {
  ShapeSpec box;
  box.size_vox = Eigen::Vector3d::Constant(2);
  const VoxelBody lower("lower", MakeShapeGrid(box, 1.0, {0, 0, 0}));
  const VoxelBody upper("upper", MakeShapeGrid(box, 1.0, {0, 0, 0}));
  const auto V = [&](double y) {
    Eigen::Isometry3d X_FM = Eigen::Isometry3d::Identity();
    X_FM.translation() = Eigen::Vector3d(0, y, 0);
    return ComputeOverlapVolume(lower, upper, X_FM).volume_mm3;
  };
  VolumeConstraintOptions options;
  options.v0_mm3 = 2.165911;
  options.step_mm = -0.25;
  options.accuracy_mm = 1e-6;
  const VolumeConstraintResult r = SolveVolumeConstraint(V, 3.0, options);
  ASSERT_TRUE(r.feasible);
  EXPECT_NEAR(r.y_contact_mm, 1.5, 1e-6);
  EXPECT_NEAR(r.D_mm, 0.5, 2e-6);
}

// The robust settings on a smooth model with a known inverse: V(y) = exp(−y) for all y (never 0, a
// long tail like a blurred field's). With ε = 0.1 the back-off from an overlapping start must stop
// below ε·V0 (V never clears), and with volume_tolerance τ both levels are met to τ: y_c = −ln V0,
// y_n = −ln(ε V0), D = ln(1/ε), whatever the start.
TEST(VolumeConstraint, RobustLevelsOnASmoothTailMeetTheVolumeTolerance) {
  const auto V = [](double y) { return std::exp(-y); };
  VolumeConstraintOptions options;
  options.v0_mm3 = 2.0;
  options.step_mm = -0.25;
  options.maximum_mm = 20;
  options.accuracy_mm = 0.05;  // coarse: the volume tolerance must govern
  options.noncontact_fraction = 0.1;
  options.volume_tolerance = 1e-6;
  for (double start : {-3.0, -0.4, 0.0, 2.7, 6.0}) {
    const VolumeConstraintResult r = SolveVolumeConstraint(V, start, options);
    ASSERT_TRUE(r.feasible) << r.reason << " start " << start;
    EXPECT_NEAR(V(r.y_contact_mm), 2.0, 1e-6 * 2.0) << start;
    EXPECT_NEAR(V(r.y_noncontact_mm), 0.2, 1e-6 * 0.2) << start;
    EXPECT_NEAR(r.D_mm, std::log(10.0), 1e-5) << start;
  }
  // Without the volume tolerance the same solve stops on accuracy_mm: D is only that good.
  options.volume_tolerance = 0;
  const VolumeConstraintResult coarse = SolveVolumeConstraint(V, 2.7, options);
  ASSERT_TRUE(coarse.feasible);
  EXPECT_NEAR(coarse.D_mm, std::log(10.0), 2 * options.accuracy_mm);
}

// The robust method's search options for the analytic models below: V0 = 39 mm³ pressed along −y in
// steps of 0.25 mm, ε = 0.1, τ = 1e-5.
VolumeConstraintOptions NewtonOptions() {
  VolumeConstraintOptions options;
  options.v0_mm3 = 39.0;
  options.step_mm = -0.25;
  options.maximum_mm = 20;
  options.noncontact_fraction = 0.1;
  options.volume_tolerance = 1e-5;
  return options;
}

// The Newton search (the robust method's) on models with known inverses, pressing along −y:
//  - a convex power law V = c·(y₀ − y)^p for y < y₀, exactly 0 above (a touch at y₀), p = 1.5 and 2.5;
//  - the smooth tail exp(−y) above (never 0).
// Both levels must meet the volume tolerance from every start (far above, near, pressed in deep),
// D must match the analytic value, and from a start near y_contact it must use fewer evaluations
// than the stepping search on the same function.
TEST(VolumeConstraintNewton, MeetsTheToleranceOnAnalyticModelsWithFewerEvaluations) {
  const VolumeConstraintOptions options = NewtonOptions();
  for (const double p : {1.5, 2.5}) {
    const double y0 = 1.3, c = 60.0;
    const auto V = [&](double y) { return y < y0 ? c * std::pow(y0 - y, p) : 0.0; };
    const auto dV = [&](double y) { return y < y0 ? -c * p * std::pow(y0 - y, p - 1) : 0.0; };
    const auto sample = [&](double y) { return VolumeSample{V(y), dV(y)}; };
    const double y_c = y0 - std::pow(39.0 / c, 1 / p), y_n = y0 - std::pow(3.9 / c, 1 / p);
    for (const double start : {9.0, 2.0, y_c + 0.05, y_c - 0.03, y_c - 1.5}) {
      const VolumeConstraintResult r = SolveVolumeConstraintNewton(sample, start, options);
      ASSERT_TRUE(r.feasible) << r.reason << " p " << p << " start " << start;
      EXPECT_NEAR(V(r.y_contact_mm), 39.0, 1e-5 * 39.0) << p << " " << start;
      EXPECT_NEAR(V(r.y_noncontact_mm), 3.9, 1e-5 * 3.9) << p << " " << start;
      EXPECT_NEAR(r.D_mm, y_n - y_c, 1e-5) << p << " " << start;
      EXPECT_EQ(r.volume_mm3, V(r.y_contact_mm));
    }
    const VolumeConstraintResult stepping = SolveVolumeConstraint(V, y_c + 0.05, options);
    const VolumeConstraintResult newton = SolveVolumeConstraintNewton(sample, y_c + 0.05, options);
    ASSERT_TRUE(stepping.feasible && newton.feasible);
    EXPECT_LT(newton.evaluations, stepping.evaluations) << "p " << p;
    // A clear travel (Bullet's sweep) from a far start jumps over the empty gap: fewer evaluations,
    // same levels. It promises V = 0 up to y0, never beyond.
    const auto clear = [&](double y) { return std::max(0.0, y - y0); };
    const VolumeConstraintResult far = SolveVolumeConstraintNewton(sample, 12.0, options);
    const VolumeConstraintResult swept = SolveVolumeConstraintNewton(sample, 12.0, options, clear);
    ASSERT_TRUE(far.feasible && swept.feasible);
    EXPECT_LT(swept.evaluations + 20, far.evaluations) << "p " << p;
    EXPECT_NEAR(swept.D_mm, y_n - y_c, 1e-5);
  }
  const auto tail = [](double y) { return VolumeSample{std::exp(-y), -std::exp(-y)}; };
  for (const double start : {-3.0, -0.4, 0.0, 2.7, 6.0}) {
    const VolumeConstraintResult r = SolveVolumeConstraintNewton(tail, start, options);
    ASSERT_TRUE(r.feasible) << r.reason << " start " << start;
    EXPECT_NEAR(std::exp(-r.y_contact_mm), 39.0, 1e-5 * 39.0) << start;
    EXPECT_NEAR(r.D_mm, std::log(10.0), 1e-5) << start;
  }
}

// Backing off, a Newton step is taken whole (V is non-decreasing, so it cannot skip a level it has
// not bracketed): from 6 mm past contact on V = c·(y₀ − y)² the contact level is met in fewer than the
// 6 evaluations that steps of at most 4·|step_mm| = 1 mm would need to travel back, and the
// noncontact level 3 mm above it (more than 1 mm) by the quadratic estimate alone, at its first
// evaluation.
TEST(VolumeConstraintNewton, BacksOffByWholeNewtonStepsFromADeepStart) {
  const VolumeConstraintOptions options = NewtonOptions();
  const double y0 = 1.3, c = 2.0;
  const auto V = [&](double y) { return y < y0 ? c * (y0 - y) * (y0 - y) : 0.0; };
  std::vector<double> ys;
  const auto sample = [&](double y) {
    ys.push_back(y);
    return VolumeSample{V(y), y < y0 ? -2 * c * (y0 - y) : 0.0};
  };
  const double y_c = y0 - std::sqrt(39.0 / c), y_n = y0 - std::sqrt(3.9 / c);
  ASSERT_GT(y_n - y_c, 4 * std::abs(options.step_mm));
  const VolumeConstraintResult r = SolveVolumeConstraintNewton(sample, y_c - 6.0, options);
  ASSERT_TRUE(r.feasible) << r.reason;
  EXPECT_NEAR(r.D_mm, y_n - y_c, 1e-5);
  const auto contact = std::find_if(ys.begin(), ys.end(), [&](double y) { return std::abs(V(y) - 39.0) <= 39e-5; });
  ASSERT_NE(contact, ys.end());
  EXPECT_LT(contact - ys.begin() + 1, 6);
  ASSERT_NE(contact + 1, ys.end());
  EXPECT_NEAR(V(*(contact + 1)), 3.9, 3.9e-5);
  EXPECT_EQ(*(contact + 1), r.y_noncontact_mm);
}

TEST(VolumeConstraintNewton, InfeasibleCasesAreFlaggedResults) {
  VolumeConstraintOptions options;
  options.v0_mm3 = 5.0;
  options.step_mm = -0.5;
  options.maximum_mm = 6;
  options.noncontact_fraction = 0.1;
  options.volume_tolerance = 1e-5;
  const auto never = [](double) { return VolumeSample{}; };
  VolumeConstraintResult r = SolveVolumeConstraintNewton(never, 0.0, options);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.reason.find("never touch"), std::string::npos) << r.reason;
  // Touches, but saturates at 2 < V0.
  const auto shallow = [](double y) {
    return y < 0 ? VolumeSample{2 * (1 - std::exp(y)), -2 * std::exp(y)} : VolumeSample{};
  };
  r = SolveVolumeConstraintNewton(shallow, 1.0, options);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.reason.find("V0 is not reached"), std::string::npos) << r.reason;
  const auto stuck = [](double) { return VolumeSample{100.0, 0.0}; };
  r = SolveVolumeConstraintNewton(stuck, 0.0, options);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.reason.find("still overlap"), std::string::npos) << r.reason;
}

}  // namespace
}  // namespace jointsynth
