#include "sim/search/load_solve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "tests/voxel/contact/winkler_fixtures.h"

namespace jointsynth {
namespace {

using winkler_test::MakeSphereBody;
using winkler_test::PlaneField;

// A sphere of radius R above a layer of thickness h on the plane z = 0, its centre at `height` at
// τ = 0, pressed along d = −z: the load solve's evaluations are the layer's own.
struct SphereOnPlane {
  double R = 10, h = 1.5;
  winkler_test::SphereBody s = MakeSphereBody(R, 5, 0.5);
  PlaneField plane{Eigen::Vector3d::UnitZ(), 0.0};
  Eigen::Vector3d d = -Eigen::Vector3d::UnitZ();
  int calls = 0;

  WinklerResult At(double height, double tau, std::vector<LayerSampleAlong>* along) const {
    const Eigen::Vector3d centre_G = s.body.grid().X_WG().inverse() * Eigen::Vector3d::Zero();
    const Eigen::Vector3d centre_F = Eigen::Vector3d(0, 0, height) + tau * d;
    WinklerQuery q;
    q.X_FM = Eigen::Isometry3d(Eigen::Translation3d(centre_F - centre_G));
    q.origin_F_mm = centre_F;
    q.load_direction_F = d;
    q.along = along;
    q.along_reach_mm = 1.0;
    return EvaluateWinklerLayer(plane, s.samples, WinklerLayer{h, 0.0}, q);
  }
  LoadFunction Function(double height) {
    return [this, height](double tau) {
      ++calls;
      LoadEvaluation e;
      const WinklerResult r = At(height, tau, &e.along);
      e.load_mm3 = r.load_mm3;
      e.slope_mm2 = r.load_slope_mm2;
      e.min_gap_mm = r.min_gap_mm;
      return e;
    };
  }
};

// At load W the sphere sinks by δ = √(W/(πR)) from first touch (F = πRδ²: tests/voxel/contact/
// winkler_layer_test.cc). The solve must balance the discrete layer to its tolerance, and the
// approach must match δ within the icosphere quadrature's 1%.
TEST(LoadSolve, SphereOnAPlaneSinksBySqrtOfLoadOverPiR) {
  for (double start_height : {13.0, 11.4, 10.0}) {  // 1.5 mm clear of the layer, just in it, deep in it
    SphereOnPlane p;
    const double W = 5.0;
    LoadSolveOptions o;
    o.load_mm3 = W;
    o.layer = WinklerLayer{p.h, 0.0};
    const LoadSolveResult r = SolveLoad(p.Function(start_height), o);
    ASSERT_TRUE(r.feasible) << r.reason;
    const WinklerResult at = p.At(start_height, r.tau_mm, nullptr);
    EXPECT_NEAR(at.load_mm3, W, 1e-7 * W);
    EXPECT_NEAR(r.residual_mm3, at.load_mm3 - W, 1e-15 * W);
    const double delta = std::sqrt(W / (M_PI * p.R));
    EXPECT_NEAR(r.approach_mm, delta, 0.01 * delta) << start_height;
    // First touch: the sphere's lowest point at z = h (the icosphere's lowest vertex is a pole).
    EXPECT_NEAR(start_height - r.touch_tau_mm - p.R, p.h, 1e-6) << start_height;
    EXPECT_LE(r.evaluations, 8) << start_height;
  }
}

TEST(LoadSolve, WarmStartNearTheBalanceTakesTwoEvaluations) {
  SphereOnPlane p;
  LoadSolveOptions o;
  o.load_mm3 = 5.0;
  o.layer = WinklerLayer{p.h, 0.0};
  const LoadSolveResult first = SolveLoad(p.Function(12.0), o);
  ASSERT_TRUE(first.feasible);
  // Restart 0.05 mm from the balance: one evaluation there, one at the model's root.
  const double height = 12.0 - first.tau_mm + 0.05;
  const LoadSolveResult again = SolveLoad(p.Function(height), o);
  ASSERT_TRUE(again.feasible);
  EXPECT_LE(again.evaluations, 3);
  EXPECT_NEAR(again.tau_mm, 0.05, 1e-6);
}

TEST(LoadSolve, ALoadBeyondTheBracketIsNotCarried) {
  SphereOnPlane p;
  LoadSolveOptions o;
  o.load_mm3 = 1e4;  // needs δ ≈ 17.8 mm
  o.layer = WinklerLayer{p.h, 0.0};
  o.maximum_mm = 1.0;
  const LoadSolveResult r = SolveLoad(p.Function(12.0), o);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.reason, "load_not_carried");
}

TEST(LoadSolve, NoContactAlongTheLoadDirection) {
  SphereOnPlane p;
  p.d = Eigen::Vector3d::UnitZ();  // pushing away from the layer
  LoadSolveOptions o;
  o.load_mm3 = 5.0;
  o.layer = WinklerLayer{p.h, 0.0};
  const LoadSolveResult r = SolveLoad(p.Function(13.0), o);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.reason, "no_contact_along_load");
}

// A one-dimensional world where every sample's distance is exactly quadratic in τ, so the model is
// exact: F can rise above W, fall (a sample that passes through the layer and out again) and rise
// again. The solve must return the first root, from first touch.
LoadFunction QuadraticWorld(const std::vector<LayerSampleAlong>& at0, double h) {
  return [at0, h](double tau) {
    LoadEvaluation e;
    double min_s = std::numeric_limits<double>::infinity();
    for (const LayerSampleAlong& s : at0) {
      LayerSampleAlong m = s;
      m.distance_mm = s.distance_mm + tau * (s.slope + 0.5 * s.curvature_mm * tau);
      m.slope = s.slope + s.curvature_mm * tau;
      e.along.push_back(m);
      min_s = std::min(min_s, m.distance_mm);
    }
    const auto [F, dF] = ModelLoad(at0, WinklerLayer{h, 0.0}, tau);
    e.load_mm3 = F;
    e.slope_mm2 = dF;
    e.min_gap_mm = min_s - h;
    return e;
  };
}

TEST(LoadSolve, TakesTheFirstRootOfANonMonotoneLoad) {
  const double h = 1.0;
  // Sample A: s = 1.2 − 2τ + 2τ², inside the layer (s < h) for τ in (0.113, 0.887); its push along d,
  // −ds/dτ = 2 − 4τ, turns negative after τ = 0.5, so F rises, falls below zero and A leaves.
  // Sample B: s = 3 − τ, enters at τ = 2 and stays. W is half of A's peak: crossed on A's rise first.
  const std::vector<LayerSampleAlong> at0 = {{10.0, 1.0, 1.2, -2.0, 4.0}, {10.0, 1.0, 3.0, -1.0, 0.0}};
  const LoadFunction f = QuadraticWorld(at0, h);
  // A's peak, measured here rather than assumed:
  double peak = 0;
  for (double t = 0; t < 1; t += 1e-3) peak = std::max(peak, ModelLoad(at0, WinklerLayer{h, 0.0}, t).first);
  ASSERT_GT(peak, 0.5);
  LoadSolveOptions o;
  o.load_mm3 = 0.5 * peak;  // reached first on A's rise, again on B's
  o.layer = WinklerLayer{h, 0.0};
  o.maximum_mm = 5.0;
  const LoadSolveResult r = SolveLoad(f, o);
  ASSERT_TRUE(r.feasible) << r.reason;
  // A brute-force scan for the first crossing.
  double first = -1;
  for (double t = 0; t < 4; t += 1e-6)
    if (ModelLoad(at0, WinklerLayer{h, 0.0}, t).first >= o.load_mm3) {
      first = t;
      break;
    }
  EXPECT_NEAR(r.tau_mm, first, 2e-6);
  EXPECT_LT(r.tau_mm, 0.5);
}

// ModelLoad's sums against the two plain scalar sums written out here, bit for bit: 2,000 random
// samples (in the layer below and above its onset, and clear of it) at travels that compress none,
// some and most of them, with and without an onset.
TEST(LoadSolve, ModelLoadGivesThePlainScalarSumsBitForBit) {
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<LayerSampleAlong> along(2000);
  for (LayerSampleAlong& s : along) {
    s.area_mm2 = 0.05 + 0.2 * u(rng);
    s.thickness_mm = 1.0 + u(rng);
    s.distance_mm = s.thickness_mm - 0.5 + 2.0 * u(rng);
    s.slope = -1.2 + 1.5 * u(rng);
    s.curvature_mm = -0.5 + u(rng);
  }
  for (const double onset : {0.0, 0.1})
    for (const double delta : {-0.3, 0.0, 1e-3, 0.05, 0.4, 1.3}) {
      const WinklerLayer layer{1.5, onset};
      double F = 0, dF = 0;
      int compressed = 0, soft = 0;
      for (const LayerSampleAlong& s : along) {
        const double p = s.thickness_mm - (s.distance_mm + delta * (s.slope + 0.5 * s.curvature_mm * delta));
        if (!(p > 0)) continue;
        ++compressed;
        soft += p < onset;
        const double g = s.slope + s.curvature_mm * delta;
        const double pressure = p < onset ? p * p / (2 * onset) : p - 0.5 * onset;
        const double stiffness = p < onset ? p / onset : 1.0;
        F = F + s.area_mm2 * pressure * (-g);
        dF = dF + s.area_mm2 * (stiffness * g * g - pressure * s.curvature_mm);
      }
      const auto [model_F, model_dF] = ModelLoad(along, layer, delta);
      SCOPED_TRACE("onset " + std::to_string(onset) + ", delta " + std::to_string(delta) + ": " +
                   std::to_string(compressed) + " compressed, " + std::to_string(soft) + " below the onset");
      EXPECT_EQ(std::memcmp(&model_F, &F, sizeof F), 0) << model_F << " against " << F;
      EXPECT_EQ(std::memcmp(&model_dF, &dF, sizeof dF), 0) << model_dF << " against " << dF;
      if (delta >= 0.4) {
        EXPECT_GT(compressed, 500);
      }
      if (onset > 0 && delta >= 0) {
        EXPECT_GT(soft, 10);
      }
    }
}

}  // namespace
}  // namespace jointsynth
