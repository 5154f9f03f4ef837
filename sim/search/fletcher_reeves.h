#pragma once
// A Fletcher–Reeves conjugate-gradient *maximiser* over a batch objective (docs/method.md#fletcher-reeves-search, thesis §4.3.1,
// Figure 21). It knows nothing about voxels: the step loop (docs/method.md#step-loop) wraps the contact evaluation
// in a BatchObjective, and the tests use functions whose maxima are known.
//
// Coordinates. With `scaled` (the default) the search runs in u_i = x_i / s_i, where s = gradient_step,
// so that mm and degrees are comparable: the difference interval is 1 in u, and line_step,
// line_accuracy and gradient_tol are in u units. With `scaled = false` (the thesis's raw behaviour)
// u = x: the same options are in the variables' own units.
//
// Gradient. Central differences in original units, g_i = (f(x + s_i e_i) − f(x − s_i e_i)) / (2 s_i);
// in scaled coordinates the gradient is g_i·s_i. The 2n points go to the objective in ONE batch call.
// If one side of a difference is infeasible the one-sided difference with the centre value is used;
// if both sides are, that component is 0. At a feasibility boundary, a component whose one-sided
// difference points uphill *into* the infeasible side is also set to 0: the variable is held there,
// as at an active bound, so that the search slides along an axis-aligned boundary instead of stalling
// against it. Everything below (directions, |∇f|, gradient_norm) uses this projected gradient. On an
// oblique boundary every variable may end up held: the search then stops there as converged, at a
// point that is stationary only with respect to the variables one at a time.
//
// Line search along d (in u, parameter t = distance along d/|d|): the start and two points line_step
// apart (t = line_step, 2·line_step, one batch). Then repeatedly take the best point and its two
// neighbours along the line and move to the vertex of the parabola through them, until successive
// estimates differ by less than line_accuracy (or the bracket around the best is narrower than that):
//   - best point interior, both neighbours feasible: the parabola's vertex (concave by construction);
//   - best point interior next to an infeasible point, or a degenerate fit: bisect the wider side;
//   - best point is the far end (f still rising): the vertex if the fit is concave and lies beyond,
//     otherwise double the span; the jump is bounded by 8× the last span;
//   - best point is the start (every trial worse): the vertex of the parabola through the start with
//     its directional derivative g·d/|d| and the nearest trial, kept within (0.1, 0.5) of that trial.
// The result is the best point evaluated. If no point beats the start, the line search has stalled.
//
// Direction: d = ∇f at the start; after each line search d = ∇f(x_next) + (|∇f(x_next)|²/|∇f(x)|²)·d;
// d = ∇f again every `restart_every` line searches (0 = n) and whenever d·∇f ≤ 0.
//
// Stopping: |∇f| < gradient_tol (kConverged), max_iterations line searches (kMaxIterations), or a
// stalled line search (kLineSearchStalled). docs/method.md#fletcher-reeves-search: a stall along a conjugate direction is not
// final: the search restarts along the plain gradient, and stops only if that stalls too. A stall
// along the plain gradient itself stops at once (retrying it would repeat the same search). An
// infeasible start returns kInfeasible with f = nullopt.
//
// Infeasible points (nullopt, and also any non-finite value the objective returns) count as the worst
// possible value: they are never accepted and never enter a parabola. The result never holds a NaN.
//
// Determinism and counting. Evaluated points are cached by their exact coordinates, so a point is
// passed to the objective at most once; `evaluations` is the number of distinct points evaluated.
// The search is deterministic and does not depend on the order in which the caller evaluates a batch.

#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace jointsynth {

/// Evaluates f at every point of `xs` (original units); result[i] belongs to xs[i]. nullopt marks an
/// infeasible point. The caller may evaluate the points in any order or in parallel.
using BatchObjective =
    std::function<std::vector<std::optional<double>>(const std::vector<Eigen::VectorXd>& xs)>;

struct FletcherReevesOptions {
  Eigen::VectorXd gradient_step;   // s_i > 0 per variable, original units (mm, rad); size n
  double line_step = 1.0;          // first trial distance along d; u units (see the file comment)
  double line_accuracy = 0.01;     // line-search tolerance on t; u units
  double gradient_tol = 1e-3;      // stop when |∇f| (u units) falls below this
  int max_iterations = 50;         // line searches
  int restart_every = 0;           // restart d = ∇f every this many line searches; 0 = n
  bool scaled = true;              // false: the thesis's raw behaviour (u = x)
  int max_line_iterations = 30;    // evaluations after the first two, per line search
};

enum class StopReason { kConverged, kMaxIterations, kLineSearchStalled, kInfeasible };

/// "converged", "max_iterations", "line_search_stalled", "infeasible" (the path.csv spelling).
std::string_view StopReasonName(StopReason reason);

/// One line search of the trace.
struct FletcherReevesStep {
  double f_before = 0;          // f at the line search's start
  double f_after = 0;           // f at its best point (== f_before when it stalled)
  double gradient_norm = 0;     // |∇f| at the start, u units
  double step_length = 0;       // distance moved, u units (0 when stalled)
  int evaluations = 0;          // new points this line search evaluated
  bool restarted = false;       // d was reset to ∇f before this line search
  bool stalled = false;         // no point beat the start
};

struct FletcherReevesResult {
  Eigen::VectorXd x;                     // the best point found, original units: x0 itself or,
                                         // bit for bit, one of the points passed to the objective
  std::optional<double> f;               // f(x); nullopt only for kInfeasible
  int iterations = 0;                    // line searches done (a restart retry counts as one)
  int evaluations = 0;                   // distinct points evaluated, the start included
  int batches = 0;                       // objective calls
  double gradient_norm = 0;              // |∇f| at x, u units (0 for kInfeasible)
  StopReason stop_reason = StopReason::kMaxIterations;
  std::vector<FletcherReevesStep> trace; // one entry per line search
};

/// Maximises f from x0. Preconditions (our bugs, JOINTSYNTH_DEMAND): x0 non-empty and finite,
/// gradient_step of the same size with every s_i > 0, line_step > 0, line_accuracy > 0,
/// max_iterations ≥ 0, max_line_iterations ≥ 1, and f returning one value per point.
FletcherReevesResult MaximizeFletcherReeves(const BatchObjective& f, const Eigen::VectorXd& x0,
                                            const FletcherReevesOptions& options);

}  // namespace jointsynth
