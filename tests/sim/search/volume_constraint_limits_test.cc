// Tests sim/search/volume_constraint.h at the limits of its options: a step count beyond an
// int was undefined behaviour (a feasible pose read "the bodies never touch"); a tiny accuracy_mm
// made the y_noncontact bisection loop for ever. Model: the two-cube kernel overlap of
// volume_constraint_test.cc (y_noncontact = 2 exactly, where V first becomes positive).
#include <cmath>

#include <gtest/gtest.h>

#include "sim/search/volume_constraint.h"
#include "voxel/contact/kernel.h"

namespace jointsynth {
namespace {

double TwoCubeOverlap(double t) {
  if (t >= 2) return 0;
  if (t >= 1) return 4 * ParabolicKernel::Value(t - 1);
  return 4 + 4 * ParabolicKernel::Value(t);
}

TEST(VolumeConstraintLimits, TooManyStepsIsAnInfeasibleResultNotOverflow) {
  VolumeConstraintOptions options;
  options.v0_mm3 = 2.165911;
  options.step_mm = -1e-9;
  options.maximum_mm = 20;  // 2e10 steps: more than an int holds
  int calls = 0;
  const VolumeConstraintResult r = SolveVolumeConstraint([&](double y) { ++calls; return TwoCubeOverlap(y); }, 3.0, options);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.reason, "maximum_mm / |step_mm| makes more than 1000000 search steps");
  EXPECT_EQ(calls, 0) << "refused before any evaluation";
  options.step_mm = -0.25;
  options.maximum_mm = 1e9;  // 4e9 steps
  EXPECT_FALSE(SolveVolumeConstraint(TwoCubeOverlap, 3.0, options).feasible);
  // Exactly at the cap: accepted, and the worked example's answer (docs/method.md#volume-constraint) comes out.
  options.maximum_mm = 0.25 * kMaxVolumeSearchSteps;
  const VolumeConstraintResult ok = SolveVolumeConstraint(TwoCubeOverlap, 3.0, options);
  ASSERT_TRUE(ok.feasible) << ok.reason;
  EXPECT_NEAR(ok.y_contact_mm, 1.5, 1e-3);
}

TEST(VolumeConstraintLimits, TinyAccuracyTerminates) {
  VolumeConstraintOptions options;
  options.v0_mm3 = 2.165911;
  options.step_mm = -0.25;
  options.maximum_mm = 20;
  options.accuracy_mm = 1e-300;  // below any double's spacing near y = 2
  int calls = 0;
  const VolumeConstraintResult r = SolveVolumeConstraint([&](double y) { ++calls; return TwoCubeOverlap(y); }, 3.0, options);
  ASSERT_TRUE(r.feasible) << r.reason;
  EXPECT_NEAR(r.y_contact_mm, 1.5, 1e-6);  // y_contact stops on |V - V0| <= 1e-9 V0, not on y
  EXPECT_NEAR(r.y_noncontact_mm, 2.0, 1e-12) << "bisected down to adjacent doubles";
  EXPECT_LT(calls, 1000);
}

}  // namespace
}  // namespace jointsynth
