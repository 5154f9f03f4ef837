#include "sim/search/fletcher_reeves.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "voxel/base/demand.h"

namespace jointsynth {

std::string_view StopReasonName(StopReason reason) {
  switch (reason) {
    case StopReason::kConverged: return "converged";
    case StopReason::kMaxIterations: return "max_iterations";
    case StopReason::kLineSearchStalled: return "line_search_stalled";
    case StopReason::kInfeasible: return "infeasible";
  }
  return "?";
}

namespace {

// An extrapolating jump beyond the far end of the line is at most this many times the last span,
// and at least this fraction of it (so that a vertex just past the end cannot stall the expansion).
constexpr double kMaxExpansion = 8.0;
constexpr double kMinExpansion = 0.1;
// When the start stays the best point, the next trial lies within these fractions of the nearest one.
constexpr double kMinShrink = 0.1;
constexpr double kMaxShrink = 0.5;

// Evaluates points through the caller's batch objective, at most once per distinct point.
class CachedObjective {
 public:
  explicit CachedObjective(const BatchObjective& f) : f_(f) {}

  std::vector<std::optional<double>> Evaluate(const std::vector<Eigen::VectorXd>& xs) {
    std::vector<std::optional<double>> values(xs.size());
    std::vector<Eigen::VectorXd> missing;
    std::map<std::vector<double>, size_t> pending;  // key -> index in `missing`
    std::vector<std::pair<size_t, size_t>> wait;    // (index in xs, index in missing)
    for (size_t i = 0; i < xs.size(); ++i) {
      std::vector<double> key(xs[i].data(), xs[i].data() + xs[i].size());
      if (auto it = cache_.find(key); it != cache_.end()) {
        values[i] = it->second;
        continue;
      }
      auto [it, inserted] = pending.emplace(std::move(key), missing.size());
      if (inserted) missing.push_back(xs[i]);
      wait.emplace_back(i, it->second);
    }
    if (missing.empty()) return values;
    std::vector<std::optional<double>> fresh = f_(missing);
    JOINTSYNTH_DEMAND(fresh.size() == missing.size());
    ++batches_;
    evaluations_ += static_cast<int>(missing.size());
    for (auto& v : fresh) {
      if (v && !std::isfinite(*v)) v.reset();  // a NaN or inf is treated as infeasible, never propagated
    }
    for (const auto& [key, index] : pending) cache_.emplace(key, fresh[index]);
    for (const auto& [i, index] : wait) values[i] = fresh[index];
    return values;
  }

  std::optional<double> EvaluateOne(const Eigen::VectorXd& x) { return Evaluate(std::vector{x})[0]; }

  int evaluations() const { return evaluations_; }
  int batches() const { return batches_; }

 private:
  const BatchObjective& f_;
  std::map<std::vector<double>, std::optional<double>> cache_;
  int evaluations_ = 0;
  int batches_ = 0;
};

struct LinePoint {
  double t = 0;
  std::optional<double> f;
  Eigen::VectorXd x;  // the point exactly as evaluated (the result must be one of them, bit for bit)
};

// The vertex of the parabola through three points with t1 < t2 < t3, if the parabola is concave.
std::optional<double> ConcaveVertex(double t1, double f1, double t2, double f2, double t3, double f3) {
  const double curvature = ((f3 - f2) / (t3 - t2) - (f2 - f1) / (t2 - t1)) / (t3 - t1);
  if (!(curvature < 0) || !std::isfinite(curvature)) return std::nullopt;
  const double num = (t2 - t1) * (t2 - t1) * (f2 - f3) - (t2 - t3) * (t2 - t3) * (f2 - f1);
  const double den = (t2 - t1) * (f2 - f3) - (t2 - t3) * (f2 - f1);
  if (den == 0) return std::nullopt;
  const double vertex = t2 - 0.5 * num / den;
  if (!std::isfinite(vertex)) return std::nullopt;
  return vertex;
}

class Search {
 public:
  Search(const BatchObjective& f, const FletcherReevesOptions& options, int n)
      : objective_(f), options_(options), n_(n) {
    sigma_ = options.scaled ? options.gradient_step : Eigen::VectorXd::Ones(n);
  }

  CachedObjective& objective() { return objective_; }

  // ∇f in u units at x, whose value is f0 (feasible), projected at a feasibility boundary. One batch
  // of 2n points.
  Eigen::VectorXd Gradient(const Eigen::VectorXd& x, double f0) {
    std::vector<Eigen::VectorXd> xs;
    xs.reserve(2 * n_);
    for (int i = 0; i < n_; ++i) {
      Eigen::VectorXd plus = x, minus = x;
      plus[i] += options_.gradient_step[i];
      minus[i] -= options_.gradient_step[i];
      xs.push_back(std::move(plus));
      xs.push_back(std::move(minus));
    }
    const std::vector<std::optional<double>> fs = objective_.Evaluate(xs);
    Eigen::VectorXd g(n_);
    for (int i = 0; i < n_; ++i) {
      const std::optional<double>& fp = fs[2 * i];
      const std::optional<double>& fm = fs[2 * i + 1];
      const double s = options_.gradient_step[i];
      double gx = 0;  // both sides infeasible: no information along this variable
      if (fp && fm) {
        gx = (*fp - *fm) / (2 * s);
      } else if (fp) {
        gx = (*fp - f0) / s;
        if (gx < 0) gx = 0;  // uphill is the infeasible side: hold this variable (see the header)
      } else if (fm) {
        gx = (f0 - *fm) / s;
        if (gx > 0) gx = 0;
      }
      g[i] = gx * sigma_[i];  // d/du_i = s_i · d/dx_i when scaled
    }
    return g;
  }

  struct LineResult {
    Eigen::VectorXd x;
    double f = 0;
    double t = 0;
    bool stalled = true;
  };

  // Maximises f along the u-direction d from x (value f0); g·d/|d| is the directional derivative.
  LineResult LineSearch(const Eigen::VectorXd& x, double f0, const Eigen::VectorXd& g,
                        const Eigen::VectorXd& d) {
    const Eigen::VectorXd unit = d / d.norm();
    const Eigen::VectorXd dx = unit.cwiseProduct(sigma_);  // x(t) = x + t·dx
    const double slope0 = g.dot(unit);
    auto point_at = [&](double t) -> Eigen::VectorXd { return x + t * dx; };

    const double h = options_.line_step;
    const double accuracy = options_.line_accuracy;
    std::vector<LinePoint> line = {{0.0, f0, x}};
    {
      std::vector<Eigen::VectorXd> first = {point_at(h), point_at(2 * h)};
      const std::vector<std::optional<double>> fs = objective_.Evaluate(first);
      line.push_back({h, fs[0], std::move(first[0])});
      line.push_back({2 * h, fs[1], std::move(first[1])});
    }
    std::optional<double> previous_estimate;
    for (int iteration = 0; iteration < options_.max_line_iterations; ++iteration) {
      // The best point; ties go to the smaller t, so the start wins a tie.
      size_t b = 0;
      for (size_t i = 1; i < line.size(); ++i) {
        if (line[i].f && *line[i].f > *line[b].f) b = i;
      }
      std::optional<double> trial;
      if (b > 0 && b + 1 < line.size()) {
        // Bracketed: the best point has a neighbour on each side.
        const LinePoint& l = line[b - 1];
        const LinePoint& m = line[b];
        const LinePoint& r = line[b + 1];
        if (r.t - l.t < accuracy) break;
        if (l.f && r.f) trial = ConcaveVertex(l.t, *l.f, m.t, *m.f, r.t, *r.f);
        if (trial && !(*trial > l.t && *trial < r.t)) trial.reset();
        if (!trial) trial = (m.t - l.t > r.t - m.t) ? 0.5 * (l.t + m.t) : 0.5 * (m.t + r.t);
      } else if (b > 0) {
        // The far end is best: f still rises, so extrapolate.
        const LinePoint& l = line[b - 1];
        const LinePoint& m = line[b];
        const double span = m.t - l.t;
        if (b >= 2 && line[b - 2].f && l.f) {
          trial = ConcaveVertex(line[b - 2].t, *line[b - 2].f, l.t, *l.f, m.t, *m.f);
        }
        if (trial && *trial > m.t) {
          trial = std::clamp(*trial, m.t + std::max(kMinExpansion * span, accuracy), m.t + kMaxExpansion * span);
        } else {
          trial = m.t + 2 * span;
        }
      } else {
        // The start is best: the maximum lies between it and the nearest trial (slope0 > 0).
        const LinePoint& r = line[1];
        if (r.t < accuracy) break;
        double fraction = kMaxShrink;
        if (r.f && slope0 > 0) {
          // f ≈ f0 + slope0·t + c·t² through (r.t, r.f); c < 0 because r.f ≤ f0.
          const double c = (*r.f - f0 - slope0 * r.t) / (r.t * r.t);
          if (c < 0) fraction = std::clamp(-slope0 / (2 * c) / r.t, kMinShrink, kMaxShrink);
        }
        trial = fraction * r.t;
      }
      if (previous_estimate && std::abs(*trial - *previous_estimate) < accuracy) break;
      previous_estimate = trial;
      auto at = std::lower_bound(line.begin(), line.end(), *trial,
                                 [](const LinePoint& p, double t) { return p.t < t; });
      if (at != line.end() && at->t == *trial) break;  // nothing new to learn
      Eigen::VectorXd x_trial = point_at(*trial);
      const std::optional<double> f_trial = objective_.EvaluateOne(x_trial);
      line.insert(at, LinePoint{*trial, f_trial, std::move(x_trial)});
    }
    LineResult result;
    result.x = x;
    result.f = f0;
    size_t b = 0;
    for (size_t i = 1; i < line.size(); ++i) {
      if (line[i].f && *line[i].f > *line[b].f) b = i;
    }
    if (b != 0 && *line[b].f > f0) {
      result.x = line[b].x;
      result.f = *line[b].f;
      result.t = line[b].t;
      result.stalled = false;
    }
    return result;
  }

 private:
  CachedObjective objective_;
  const FletcherReevesOptions& options_;
  int n_;
  Eigen::VectorXd sigma_;  // x-step per unit of u: s when scaled, 1 when raw
};

}  // namespace

FletcherReevesResult MaximizeFletcherReeves(const BatchObjective& f, const Eigen::VectorXd& x0,
                                            const FletcherReevesOptions& options) {
  const int n = static_cast<int>(x0.size());
  JOINTSYNTH_DEMAND(n > 0);
  JOINTSYNTH_DEMAND(x0.allFinite());
  JOINTSYNTH_DEMAND(options.gradient_step.size() == n);
  JOINTSYNTH_DEMAND((options.gradient_step.array() > 0).all() && options.gradient_step.allFinite());
  JOINTSYNTH_DEMAND(options.line_step > 0 && options.line_accuracy > 0);
  JOINTSYNTH_DEMAND(options.max_iterations >= 0 && options.max_line_iterations >= 1);
  JOINTSYNTH_DEMAND(options.restart_every >= 0);
  const int restart_every = options.restart_every == 0 ? n : options.restart_every;

  Search search(f, options, n);
  FletcherReevesResult result;
  result.x = x0;
  auto finish = [&](StopReason reason) {
    result.stop_reason = reason;
    result.evaluations = search.objective().evaluations();
    result.batches = search.objective().batches();
    return result;
  };

  const std::optional<double> f_start = search.objective().EvaluateOne(x0);
  if (!f_start) return finish(StopReason::kInfeasible);
  Eigen::VectorXd x = x0;
  double fx = *f_start;
  result.f = fx;
  Eigen::VectorXd g = search.Gradient(x, fx);
  Eigen::VectorXd d = g;
  bool d_is_gradient = true;
  int since_restart = 0;
  for (;;) {
    result.gradient_norm = g.norm();
    if (result.gradient_norm < options.gradient_tol || result.gradient_norm == 0) {
      return finish(StopReason::kConverged);
    }
    if (result.iterations >= options.max_iterations) return finish(StopReason::kMaxIterations);
    FletcherReevesStep step;
    if (since_restart >= restart_every || !(d.dot(g) > 0)) {
      d = g;
      d_is_gradient = true;
      since_restart = 0;
    }
    step.restarted = d_is_gradient;
    step.f_before = fx;
    step.gradient_norm = result.gradient_norm;
    const int evaluations_before = search.objective().evaluations();
    const auto line = search.LineSearch(x, fx, g, d);
    ++result.iterations;
    step.evaluations = search.objective().evaluations() - evaluations_before;
    step.stalled = line.stalled;
    step.f_after = line.f;
    step.step_length = line.t;
    if (line.stalled) {
      result.trace.push_back(step);
      if (d_is_gradient) return finish(StopReason::kLineSearchStalled);
      // docs/method.md#fletcher-reeves-search: not final along a conjugate direction; retry once along the plain gradient.
      d = g;
      d_is_gradient = true;
      since_restart = 0;
      continue;
    }
    x = line.x;
    fx = line.f;
    result.x = x;
    result.f = fx;
    const Eigen::VectorXd g_next = search.Gradient(x, fx);
    const double beta = g_next.squaredNorm() / g.squaredNorm();
    d = g_next + beta * d;
    d_is_gradient = false;
    g = g_next;
    ++since_restart;
    step.evaluations = search.objective().evaluations() - evaluations_before;
    result.trace.push_back(step);
  }
}

}  // namespace jointsynth
