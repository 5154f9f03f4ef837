// Tests sim/search/fletcher_reeves.h on functions whose maxima are known analytically: a concave quadratic
// (CG terminates in n exact line searches), the negated Rosenbrock valley, a flat-topped function, a
// half-space of infeasible points, badly scaled variables, and exact evaluation counting.
#include "sim/search/fletcher_reeves.h"

#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <Eigen/QR>
#include <gtest/gtest.h>

namespace jointsynth {
namespace {

using PointFunction = std::function<std::optional<double>(const Eigen::VectorXd&)>;

// Wraps a point function as a BatchObjective and records what the optimiser asked for.
struct Recorder {
  explicit Recorder(PointFunction function) : f(std::move(function)) {}
  PointFunction f;
  std::vector<int> batch_sizes;
  int points = 0;  // all points passed, duplicates included
  std::set<std::vector<double>> distinct;

  // The result must be a point the objective saw, bit for bit (callers look its measures up).
  bool Saw(const Eigen::VectorXd& x) const {
    return distinct.count(std::vector<double>(x.data(), x.data() + x.size())) > 0;
  }

  BatchObjective Batch() {
    return [this](const std::vector<Eigen::VectorXd>& xs) {
      batch_sizes.push_back(static_cast<int>(xs.size()));
      std::vector<std::optional<double>> values;
      for (const Eigen::VectorXd& x : xs) {
        ++points;
        distinct.insert(std::vector<double>(x.data(), x.data() + x.size()));
        values.push_back(f(x));
      }
      return values;
    };
  }
};

void ExpectFiniteResult(const FletcherReevesResult& r) {
  EXPECT_TRUE(r.x.allFinite());
  ASSERT_TRUE(r.f.has_value());
  EXPECT_TRUE(std::isfinite(*r.f));
  EXPECT_TRUE(std::isfinite(r.gradient_norm));
}

TEST(FletcherReeves, StopReasonNames) {
  EXPECT_EQ(StopReasonName(StopReason::kConverged), "converged");
  EXPECT_EQ(StopReasonName(StopReason::kMaxIterations), "max_iterations");
  EXPECT_EQ(StopReasonName(StopReason::kLineSearchStalled), "line_search_stalled");
  EXPECT_EQ(StopReasonName(StopReason::kInfeasible), "infeasible");
}

// f = 3 − ½ (x − x*)ᵀ H (x − x*) with H SPD (eigenvalues 1, 2, 4, 8 in a random basis). Central
// differences and the three-point parabola are exact on a quadratic, so this is CG with exact line
// searches: it terminates in n = 4 line searches up to round-off (one more allowed as slack).
struct Quadratic {
  Eigen::MatrixXd H;
  Eigen::VectorXd x_star;
  Quadratic() {
    std::mt19937 rng(7);
    std::normal_distribution<double> normal;
    Eigen::MatrixXd A(4, 4);
    for (int i = 0; i < 16; ++i) A(i) = normal(rng);
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
    H = Q * Eigen::Vector4d(1, 2, 4, 8).asDiagonal() * Q.transpose();
    x_star = Eigen::Vector4d(1.5, -2.0, 0.75, 3.0);
  }
  double operator()(const Eigen::VectorXd& x) const {
    return 3.0 - 0.5 * (x - x_star).dot(H * (x - x_star));
  }
};

TEST(FletcherReeves, ConcaveQuadraticInAboutNLineSearches) {
  const Quadratic q;
  for (const bool scaled : {true, false}) {
    SCOPED_TRACE(scaled ? "scaled" : "raw");
    Recorder rec{[&](const Eigen::VectorXd& x) { return std::optional<double>(q(x)); }};
    FletcherReevesOptions options;
    options.gradient_step = Eigen::Vector4d(0.5, 0.1, 1.0, 0.25);
    options.gradient_tol = 1e-8;
    options.scaled = scaled;
    const FletcherReevesResult r = MaximizeFletcherReeves(rec.Batch(), Eigen::VectorXd::Zero(4), options);
    ExpectFiniteResult(r);
    EXPECT_EQ(r.stop_reason, StopReason::kConverged);
    EXPECT_LE(r.iterations, 4 + 1);
    EXPECT_GE(r.iterations, 2);  // the start is not on an eigenvector: one line search cannot do it
    // |∇f| < 1e-8 in u units; with |s| ≤ 1 and λ_min(H) = 1 that bounds |x − x*| by 1e-8/0.1 in x.
    EXPECT_LT((r.x - q.x_star).norm(), 1e-6);
    EXPECT_NEAR(*r.f, 3.0, 1e-10);
    // Each point reaches the objective once, and evaluations counts them.
    EXPECT_EQ(r.evaluations, static_cast<int>(rec.distinct.size()));
    EXPECT_EQ(rec.points, r.evaluations);
    EXPECT_EQ(r.batches, static_cast<int>(rec.batch_sizes.size()));
    // The start alone, then the 2n gradient points in one batch, then the line search's first pair.
    ASSERT_GE(rec.batch_sizes.size(), 3u);
    EXPECT_EQ(rec.batch_sizes[0], 1);
    EXPECT_EQ(rec.batch_sizes[1], 8);
    EXPECT_EQ(rec.batch_sizes[2], 2);
    EXPECT_TRUE(rec.Saw(r.x));
  }
}

TEST(FletcherReeves, Deterministic) {
  const Quadratic q;
  auto run = [&] {
    Recorder rec{[&](const Eigen::VectorXd& x) { return std::optional<double>(q(x)); }};
    FletcherReevesOptions options;
    options.gradient_step = Eigen::Vector4d(0.3, 0.3, 0.3, 0.3);
    return MaximizeFletcherReeves(rec.Batch(), Eigen::Vector4d(0.1, 0.2, -0.3, 0.4), options);
  };
  const FletcherReevesResult a = run(), b = run();
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(*a.f, *b.f);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.iterations, b.iterations);
}

// The negated Rosenbrock function: a curved narrow ridge with its maximum 0 at (1, 1).
double NegRosenbrock(const Eigen::VectorXd& x) {
  return -(100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2));
}

TEST(FletcherReeves, RosenbrockRidgeReachesTheMaximiser) {
  Recorder rec{[](const Eigen::VectorXd& x) { return std::optional<double>(NegRosenbrock(x)); }};
  FletcherReevesOptions options;
  options.gradient_step = Eigen::Vector2d(1e-4, 1e-4);
  options.line_step = 10;        // 1e-3 in x
  options.line_accuracy = 0.01;  // 1e-6 in x
  options.gradient_tol = 1e-7;   // |∇f| < 1e-3 in x units
  options.max_iterations = 500;
  const FletcherReevesResult r = MaximizeFletcherReeves(rec.Batch(), Eigen::Vector2d(-1.2, 1.0), options);
  ExpectFiniteResult(r);
  // Near (1, 1) the Hessian's smallest eigenvalue is about 0.4, so |∇f| < 1e-3 puts x within about
  // 2.5e-3 of the maximiser; 1e-2 leaves room for a line-search-stalled stop just short of it.
  EXPECT_LT((r.x - Eigen::Vector2d(1, 1)).norm(), 1e-2) << StopReasonName(r.stop_reason);
  EXPECT_GT(*r.f, -1e-4);
  EXPECT_NE(r.stop_reason, StopReason::kMaxIterations);
  EXPECT_TRUE(rec.Saw(r.x));
  EXPECT_EQ(r.evaluations, static_cast<int>(rec.distinct.size()));
  EXPECT_EQ(rec.points, r.evaluations);
}

// A flat-topped hill: f = min(1 − |x − c|²/4, 0.5), a plateau of radius √2 around c.
TEST(FletcherReeves, FlatRegionStopsCleanly) {
  const Eigen::Vector3d c(1, 2, -1);
  Recorder rec{[&](const Eigen::VectorXd& x) {
    return std::optional<double>(std::min(1 - (x - c).squaredNorm() / 4, 0.5));
  }};
  FletcherReevesOptions options;
  options.gradient_step = Eigen::Vector3d(0.05, 0.05, 0.05);
  options.max_iterations = 100;
  const FletcherReevesResult r = MaximizeFletcherReeves(rec.Batch(), Eigen::Vector3d(4, 4, 2), options);
  ExpectFiniteResult(r);
  EXPECT_TRUE(r.stop_reason == StopReason::kConverged || r.stop_reason == StopReason::kLineSearchStalled)
      << StopReasonName(r.stop_reason);
  EXPECT_EQ(*r.f, 0.5);
  EXPECT_LE((r.x - c).norm(), std::sqrt(2.0) + 1e-12);
  // Bounded work: far fewer than max_iterations' worth of line searches.
  EXPECT_LT(r.evaluations, 200);
  EXPECT_EQ(r.evaluations, static_cast<int>(rec.distinct.size()));

  // Started on the plateau, the gradient is exactly 0: converged at once, 1 + 2n evaluations.
  Recorder flat{[](const Eigen::VectorXd&) { return std::optional<double>(0.5); }};
  const FletcherReevesResult r0 = MaximizeFletcherReeves(flat.Batch(), Eigen::Vector3d(1, 2, -1), options);
  EXPECT_EQ(r0.stop_reason, StopReason::kConverged);
  EXPECT_EQ(r0.evaluations, 7);
  EXPECT_EQ(r0.iterations, 0);
  EXPECT_EQ(r0.gradient_norm, 0.0);
}

// f = −|x − c|² with c = (1, 0.3, −0.2), but every point with x0 > 0.5 is infeasible: the feasible
// maximiser is (0.5, 0.3, −0.2) on the boundary. The search must never return an infeasible point.
TEST(FletcherReeves, InfeasibleRegionIsAvoided) {
  const Eigen::Vector3d c(1, 0.3, -0.2);
  int infeasible_asked = 0;
  Recorder rec{[&](const Eigen::VectorXd& x) -> std::optional<double> {
    if (x[0] > 0.5) {
      ++infeasible_asked;
      return std::nullopt;
    }
    return -(x - c).squaredNorm();
  }};
  FletcherReevesOptions options;
  options.gradient_step = Eigen::Vector3d(0.01, 0.01, 0.01);
  options.line_step = 5;
  options.max_iterations = 100;
  const FletcherReevesResult r = MaximizeFletcherReeves(rec.Batch(), Eigen::Vector3d(0, 0, 0), options);
  ExpectFiniteResult(r);
  EXPECT_GT(infeasible_asked, 0);  // the test does probe the region
  EXPECT_LE(r.x[0], 0.5);
  EXPECT_TRUE(rec.Saw(r.x));
  EXPECT_EQ(*r.f, -(r.x - c).squaredNorm());
  // Close to the constrained maximiser: within a few difference intervals (0.01) of it.
  EXPECT_LT((r.x - Eigen::Vector3d(0.5, 0.3, -0.2)).norm(), 0.05) << r.x.transpose();
  EXPECT_EQ(r.evaluations, static_cast<int>(rec.distinct.size()));
}

// docs/method.md#fletcher-reeves-search: a stalled line search along a conjugate direction is not the end. On the quadratic
// f = −(x0² + 10·x1²) the first line search (along ∇f) ends at x1; the second direction is
// d1 = ∇f(x1) + β·∇f(x0). A thin cone of infeasible points (half-angle 3°) with its apex at x1 around
// d1, ending halfway to the maximiser (which lies along d1), makes that line search stall; the
// search must retry along ∇f(x1) and still reach the maximum.
TEST(FletcherReeves, StalledConjugateDirectionRetriesAlongTheGradient) {
  auto quadratic = [](const Eigen::VectorXd& x) { return -(x[0] * x[0] + 10 * x[1] * x[1]); };
  auto gradient = [](const Eigen::Vector2d& x) { return Eigen::Vector2d(-2 * x[0], -20 * x[1]); };
  FletcherReevesOptions options;
  options.gradient_step = Eigen::Vector2d(0.1, 0.1);  // equal steps: u-directions are x-directions
  options.gradient_tol = 1e-9;
  options.max_iterations = 20;
  const Eigen::Vector2d x0(10, 1);

  // Where the first line search ends (central differences and parabolas are exact on a quadratic).
  options.max_iterations = 1;
  Recorder first{[&](const Eigen::VectorXd& x) { return std::optional<double>(quadratic(x)); }};
  const Eigen::Vector2d x1 = MaximizeFletcherReeves(first.Batch(), x0, options).x;
  options.max_iterations = 20;
  const Eigen::Vector2d g0 = gradient(x0), g1 = gradient(x1);
  const Eigen::Vector2d d1 = (g1 + (g1.squaredNorm() / g0.squaredNorm()) * g0).normalized();
  // The cone must leave the gradient directions, the first line and the trial points' reach free.
  ASSERT_GT(0.5 * x1.norm(), 2 * options.line_step * 0.1);
  ASSERT_GT(std::acos(d1.dot(g1.normalized())), 10 * M_PI / 180);
  ASSERT_GT(std::acos(std::abs(d1.dot(g0.normalized()))), 10 * M_PI / 180);

  Recorder rec{[&](const Eigen::VectorXd& x) -> std::optional<double> {
    const Eigen::Vector2d v = Eigen::Vector2d(x) - x1;
    const bool in_cone = v.norm() > 1e-9 && v.norm() < 0.5 * x1.norm() &&
                         v.normalized().dot(d1) > std::cos(3 * M_PI / 180);
    if (in_cone) return std::nullopt;
    return quadratic(x);
  }};
  const FletcherReevesResult r = MaximizeFletcherReeves(rec.Batch(), x0, options);
  ExpectFiniteResult(r);
  ASSERT_GE(r.trace.size(), 3u);
  EXPECT_FALSE(r.trace[1].restarted);
  EXPECT_TRUE(r.trace[1].stalled);
  EXPECT_TRUE(r.trace[2].restarted);
  EXPECT_FALSE(r.trace[2].stalled);
  EXPECT_EQ(r.stop_reason, StopReason::kConverged);
  EXPECT_LT(r.x.norm(), 1e-6);
  // Whenever a line search stalls and the search goes on, the next one is a restart along ∇f.
  for (size_t i = 0; i + 1 < r.trace.size(); ++i) {
    if (r.trace[i].stalled) {
      EXPECT_TRUE(r.trace[i + 1].restarted && !r.trace[i].restarted);
    }
  }
}

TEST(FletcherReeves, InfeasibleStart) {
  Recorder rec{[](const Eigen::VectorXd&) -> std::optional<double> { return std::nullopt; }};
  FletcherReevesOptions options;
  options.gradient_step = Eigen::Vector2d(1, 1);
  const FletcherReevesResult r = MaximizeFletcherReeves(rec.Batch(), Eigen::Vector2d(3, 4), options);
  EXPECT_EQ(r.stop_reason, StopReason::kInfeasible);
  EXPECT_FALSE(r.f.has_value());
  EXPECT_EQ(r.x, Eigen::Vector2d(3, 4));
  EXPECT_EQ(r.evaluations, 1);
  EXPECT_EQ(r.iterations, 0);
}

TEST(FletcherReeves, NonFiniteValuesAreInfeasibleNotPropagated) {
  // NaN for x0 > 1; the maximum of −(x − 2)² restricted to x0 ≤ 1 is at the boundary.
  Recorder rec{[](const Eigen::VectorXd& x) {
    return std::optional<double>(x[0] > 1 ? std::nan("") : -std::pow(x[0] - 2, 2));
  }};
  FletcherReevesOptions options;
  options.gradient_step = Eigen::VectorXd::Constant(1, 0.01);
  const FletcherReevesResult r = MaximizeFletcherReeves(rec.Batch(), Eigen::VectorXd::Zero(1), options);
  ExpectFiniteResult(r);
  EXPECT_LE(r.x[0], 1.0);
  EXPECT_GT(r.x[0], 0.9);
}

// A Gaussian peak at (30, 0.02) whose widths are 10 and 0.01: with s = (10, 0.01)·0.1 the scaled
// search sees an isotropic peak and goes straight up it. The raw search (steps and tolerances in
// the variables' own units) sees a condition number of 1e6 and stops far from the peak.
TEST(FletcherReeves, ScaledBeatsRawOnBadlyScaledVariables) {
  auto peak = [](const Eigen::VectorXd& x) {
    return std::optional<double>(std::exp(-std::pow((x[0] - 30) / 10, 2) - std::pow((x[1] - 0.02) / 0.01, 2)));
  };
  auto scaled_error = [](const Eigen::VectorXd& x) {
    return std::hypot((x[0] - 30) / 10, (x[1] - 0.02) / 0.01);
  };
  FletcherReevesOptions options;
  options.gradient_step = Eigen::Vector2d(1.0, 0.001);
  options.max_iterations = 50;
  const Eigen::Vector2d x0(18, 0.005);  // 1.2 and 1.5 widths away

  Recorder scaled_rec{peak};
  const FletcherReevesResult scaled = MaximizeFletcherReeves(scaled_rec.Batch(), x0, options);
  ExpectFiniteResult(scaled);
  EXPECT_EQ(scaled.stop_reason, StopReason::kConverged);
  EXPECT_LE(scaled.iterations, 4);
  // |∇f| < 1e-3 in u units (0.1 widths): the peak's curvature is 2·0.01 per u², so within 0.05 u,
  // i.e. 0.005 widths.
  EXPECT_LT(scaled_error(scaled.x), 0.01) << scaled.x.transpose();

  options.scaled = false;
  Recorder raw_rec{peak};
  const FletcherReevesResult raw = MaximizeFletcherReeves(raw_rec.Batch(), x0, options);
  ExpectFiniteResult(raw);
  EXPECT_GT(scaled_error(raw.x), 10 * scaled_error(scaled.x)) << raw.x.transpose();
}

}  // namespace
}  // namespace jointsynth
