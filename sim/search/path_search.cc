#include "sim/search/path_search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "sim/search/fletcher_reeves.h"
#include "voxel/base/demand.h"
#include "voxel/support/parallel.h"

namespace jointsynth {

EvaluatorPool::EvaluatorPool(const ContactModel& model, int threads, const EvaluatorOptions& options) {
  JOINTSYNTH_DEMAND(threads >= 1);
  evaluators_.reserve(threads);
  for (int t = 0; t < threads; ++t) evaluators_.emplace_back(model, options);
  if (threads > 1) team_ = std::make_unique<WorkerTeam>(threads);
}

std::vector<PoseMeasures> EvaluatorPool::Evaluate(const std::vector<PoseVector>& poses) {
  std::vector<PoseMeasures> out(poses.size());
  if (!team_) {
    for (size_t i = 0; i < poses.size(); ++i) out[i] = evaluators_[0].Evaluate(poses[i]);
  } else {
    // Whole poses on the workers, as many as divide evenly among them (a worker out of poses lends
    // itself to the others' brick and bin loops: WorkerTeam::Run inside a job); the rest (a
    // line-search trial, the odd pose of a capture cross) one at a time with every worker on its
    // bricks and bins. An evaluation's result does not depend on its worker, its team or what that
    // worker evaluated before, so neither does `out`.
    const int64_t n = static_cast<int64_t>(poses.size());
    const int64_t whole = n - n % threads();
    for (ContactEvaluator& e : evaluators_) e.set_team(team_.get());
    team_->RunOnWorkers(whole, [&](int worker, int64_t i) { out[i] = evaluators_[worker].Evaluate(poses[i]); });
    for (int64_t i = whole; i < n; ++i) out[i] = evaluators_[0].Evaluate(poses[i]);
    for (ContactEvaluator& e : evaluators_) e.set_team(nullptr);
  }
  for (const PoseMeasures& m : out) {
    overlap_evaluations_ += m.overlap_evaluations;
    layer_passes_ += m.layer_passes;
    full_layer_passes_ += m.full_layer_passes;
  }
  return out;
}

WarningCounts EvaluatorPool::TakeWarnings() {
  WarningCounts sum;
  for (ContactEvaluator& e : evaluators_) sum += e.TakeWarnings();
  return sum;
}

std::vector<double> StepValues(const MotionSpec& motion) {
  JOINTSYNTH_DEMAND(motion.by != 0);
  std::vector<double> values;
  const double span = (motion.to - motion.from) / motion.by;
  const int n = static_cast<int>(std::floor(span + 0.5 + 1e-9));
  for (int k = 0; k <= std::max(0, n); ++k) values.push_back(motion.from + k * motion.by);
  return values;
}

std::vector<double> LeadInValues(const MotionSpec& motion) {
  std::vector<double> values;
  const std::vector<double> stepped = StepValues(motion);
  const double from = stepped.front(), initial = motion.initial[static_cast<int>(motion.step)];
  const double stride = std::abs(motion.by);
  const double direction = from > initial ? 1.0 : -1.0;
  for (int k = 1; std::abs(from - initial) > 0.5 * stride && k * stride < std::abs(from - initial) - 0.5 * stride; ++k)
    values.push_back(initial + direction * k * stride);
  return values;
}

std::vector<PoseVector> CaptureCross(const SceneSpec& spec, const PoseVector& prediction) {
  return CaptureCross(spec, FreeDofs(spec.motion), prediction);
}

std::vector<PoseVector> CaptureCross(const SceneSpec& spec, const std::vector<Dof>& free,
                                     const PoseVector& prediction) {
  const int samples = spec.optimizer.capture_samples;
  std::vector<PoseVector> poses = {prediction};
  for (size_t d = 0; d < free.size(); ++d)
    for (int i = 0; i < samples; ++i) {
      const double t = samples == 1 ? 0.0 : -1.0 + 2.0 * i / (samples - 1);  // in [−1, 1]
      if (t == 0.0) continue;
      PoseVector pose = prediction;
      pose[static_cast<int>(free[d])] += t * spec.optimizer.capture_scale * spec.optimizer.GradientStep(free[d]);
      poses.push_back(pose);
    }
  return poses;
}

namespace {

StepStop ToStepStop(StopReason reason) {
  switch (reason) {
    case StopReason::kConverged: return StepStop::kConverged;
    case StopReason::kMaxIterations: return StepStop::kMaxIterations;
    case StopReason::kLineSearchStalled: return StepStop::kLineSearchStalled;
    case StopReason::kInfeasible: return StepStop::kInfeasible;
  }
  JOINTSYNTH_DEMAND(false);
  return StepStop::kInfeasible;
}

using Clock = std::chrono::steady_clock;

PoseVector ComposePose(const PoseVector& base, const std::vector<Dof>& free, const Eigen::VectorXd& x) {
  PoseVector pose = base;
  for (size_t i = 0; i < free.size(); ++i) pose[static_cast<int>(free[i])] = x[static_cast<Eigen::Index>(i)];
  return pose;
}

FletcherReevesOptions OptimizerOptions(const SceneSpec& spec, const std::vector<Dof>& free) {
  FletcherReevesOptions options;
  options.gradient_step.resize(static_cast<Eigen::Index>(free.size()));
  for (size_t i = 0; i < free.size(); ++i)
    options.gradient_step[static_cast<Eigen::Index>(i)] = spec.optimizer.GradientStep(free[i]);
  options.line_step = spec.optimizer.line_step;
  options.line_accuracy = spec.optimizer.line_accuracy;
  options.gradient_tol = spec.optimizer.gradient_tol;
  options.max_iterations = spec.optimizer.max_iterations;
  options.scaled = spec.optimizer.scaled;
  return options;
}

// Fletcher–Reeves from `start`. With a trust region (tracking), points whose free DOFs leave
// centre ± half_width are treated as infeasible, so the polish stays within the capture region.
StepRecord RunFletcherReevesStep(const ContactModel& model, EvaluatorPool& pool, const std::vector<Dof>& free,
                                 const PoseVector& start, const PoseVector* trust_centre = nullptr,
                                 const Eigen::VectorXd* trust_half_width = nullptr) {
  const SceneSpec& spec = model.scene.spec;
  const Eigen::Index n = static_cast<Eigen::Index>(free.size());
  Eigen::VectorXd x0(n);
  for (Eigen::Index i = 0; i < n; ++i) x0[i] = start[static_cast<int>(free[i])];
  const FletcherReevesOptions options = OptimizerOptions(spec, free);

  // Every evaluated point's measures, so the best one needs no re-evaluation.
  std::map<std::vector<double>, PoseMeasures> seen;
  WarningCounts rejections;
  const BatchObjective objective = [&](const std::vector<Eigen::VectorXd>& xs) {
    std::vector<PoseVector> poses;
    poses.reserve(xs.size());
    for (const Eigen::VectorXd& x : xs) poses.push_back(ComposePose(start, free, x));
    std::vector<PoseMeasures> measures = pool.Evaluate(poses);
    std::vector<std::optional<double>> values(xs.size());
    for (size_t i = 0; i < xs.size(); ++i) {
      bool inside = true;
      if (trust_centre)
        for (Eigen::Index d = 0; d < n; ++d)
          inside = inside && std::abs(xs[i][d] - (*trust_centre)[static_cast<int>(free[d])]) <= (*trust_half_width)[d];
      if (!inside) {
        rejections.Add(Warning::kTrustRegion);
        measures[i].feasible = false;
        measures[i].reason = "outside the tracking region around the prediction";
      }
      if (measures[i].feasible) values[i] = measures[i].objective;
      seen[std::vector<double>(xs[i].data(), xs[i].data() + n)] = std::move(measures[i]);
    }
    return values;
  };
  const FletcherReevesResult r = MaximizeFletcherReeves(objective, x0, options);
  StepRecord record;
  record.iterations = r.iterations;
  record.evaluations = r.evaluations;
  record.warnings = rejections;
  record.stop_reason = ToStepStop(r.stop_reason);
  const auto it = seen.find(std::vector<double>(r.x.data(), r.x.data() + n));
  JOINTSYNTH_DEMAND(it != seen.end());
  record.measures = it->second;
  record.decision = StepDecision::kWarmStart;
  if (!record.measures.feasible) {
    record.stop_reason = StepStop::kInfeasible;
    record.decision = StepDecision::kNone;
  }
  return record;
}

// docs/method.md#tracking: predict, search a capture grid, polish, never worse than the prediction.
StepRecord RunTrackingStep(const ContactModel& model, EvaluatorPool& pool, const std::vector<Dof>& free,
                           const PoseVector& prediction) {
  const SceneSpec& spec = model.scene.spec;
  const FletcherReevesOptions fr = OptimizerOptions(spec, free);
  // The capture cross, one parallel batch.
  const std::vector<PoseVector> poses = CaptureCross(spec, free, prediction);
  const std::vector<PoseMeasures> measures = pool.Evaluate(poses);
  int best = -1;
  for (size_t i = 0; i < measures.size(); ++i)
    if (measures[i].feasible && (best < 0 || measures[i].objective > measures[best].objective)) best = static_cast<int>(i);
  StepRecord record;
  if (best < 0) {
    record.measures = measures.front();
    record.measures.pose = prediction;
    record.evaluations = static_cast<int>(poses.size());
    record.stop_reason = StepStop::kInfeasible;
    record.decision = StepDecision::kNone;
    return record;
  }
  // Polish from the best grid point; its V0 search starts at that point's solved y.
  PoseVector start = measures[best].pose;
  // The polish stays within twice the capture region around the prediction: a path of motion is
  // continuous, and a distant higher f (another contact, off the joint surface) is not this step.
  const Eigen::VectorXd half_width = 2.0 * spec.optimizer.capture_scale * fr.gradient_step;
  record = RunFletcherReevesStep(model, pool, free, start, &prediction, &half_width);
  record.evaluations += static_cast<int>(poses.size());
  const PoseMeasures& grid_best = measures[best];
  const PoseMeasures& predicted = measures[0];
  // A polish that ends infeasible keeps the cross's best, and says so.
  if (!record.measures.feasible) record.stop_reason = StepStop::kPolishFailed;
  if (!record.measures.feasible || record.measures.objective < grid_best.objective) {
    record.measures = grid_best;  // cannot happen with a monotone polisher; kept as a guard
  }
  record.decision = record.measures.objective > grid_best.objective ? StepDecision::kPolished : StepDecision::kCapture;
  if (predicted.feasible) record.predicted_f = predicted.objective;
  if (predicted.feasible && predicted.objective >= record.measures.objective) {
    record.measures = predicted;
    record.decision = StepDecision::kPredicted;
  }
  return record;
}

// The congruence criterion's step: from the prediction, Fletcher–Reeves on the total derivative of
// U/U₀ (U₀: U at the prediction, so that gradient_tol does not depend on the load's scale) minimises
// the layer's energy at the load over the free DOFs. Tracking applies as its prediction only: U is
// smooth in the pose, so there are no ridges for a capture cross to choose between and no trust
// region is needed; the step is never worse than the prediction (Fletcher–Reeves is monotone).
// Each trial pose's load solve starts from the balance predicted by the nearest earlier feasible
// evaluation of the step (its balance moved by ∂τ*/∂q times the change of pose, CongruenceMeasures::
// balance_gradient): the same balance to the load solve's tolerance, in fewer and cheaper layer
// passes than from the trial pose as composed (a line search's trial turns the talus, and its
// balance moves by tenths of a millimetre). The prediction depends only on the search's own
// sequence of evaluations, so the path stays the same whatever the thread count.
// Poses are compared in mm, a turn counting as the motion it gives at this distance from the origin.
constexpr double kTurnLengthMm = 25.0;
StepRecord RunCongruenceStep(const ContactModel& model, EvaluatorPool& pool, const std::vector<Dof>& free,
                             const PoseVector& start) {
  const SceneSpec& spec = model.scene.spec;
  const Eigen::Index n = static_cast<Eigen::Index>(free.size());
  const auto key_of = [n](const Eigen::VectorXd& x) { return std::vector<double>(x.data(), x.data() + n); };
  Eigen::VectorXd x0(n);
  for (Eigen::Index i = 0; i < n; ++i) x0[i] = start[static_cast<int>(free[i])];
  std::map<std::vector<double>, PoseMeasures> seen;
  const Eigen::Vector3d d_N = model.scene.R_WN.transpose() * model.scene.congruence->load_direction_W;
  // The feasible evaluations so far: the pose the search composed, and its measures.
  std::vector<std::pair<PoseVector, const PoseMeasures*>> references;
  // The composed pose moved along the load to the balance the nearest reference predicts for it; the
  // load travel is then counted from the composed pose, as without the prediction.
  const auto evaluate = [&](const std::vector<PoseVector>& composed) {
    std::vector<double> shift_mm(composed.size(), 0.0);
    std::vector<PoseVector> poses = composed;
    for (size_t i = 0; i < poses.size() && !references.empty(); ++i) {
      size_t best = 0;
      double best_distance = std::numeric_limits<double>::infinity();
      for (size_t r = 0; r < references.size(); ++r) {
        const PoseVector delta = composed[i] - references[r].first;
        const double distance = delta.head<3>().squaredNorm() + kTurnLengthMm * kTurnLengthMm * delta.tail<3>().squaredNorm();
        if (distance < best_distance) {
          best_distance = distance;
          best = r;
        }
      }
      const auto& [reference_pose, reference] = references[best];
      const double balance_mm = d_N.dot(reference->pose.head<3>() - reference_pose.head<3>());
      shift_mm[i] = balance_mm + reference->congruence->balance_gradient.dot(composed[i] - reference_pose);
      poses[i].head<3>() += shift_mm[i] * d_N;
    }
    std::vector<PoseMeasures> measures = pool.Evaluate(poses);
    for (size_t i = 0; i < measures.size(); ++i)
      if (measures[i].congruence) measures[i].congruence->load_travel_mm += shift_mm[i];
    return measures;
  };
  const PoseVector pose0 = ComposePose(start, free, x0);
  seen[key_of(x0)] = evaluate({pose0})[0];
  const PoseMeasures& predicted = seen[key_of(x0)];
  if (predicted.feasible) references.emplace_back(pose0, &predicted);
  StepRecord record;
  record.evaluations = 1;
  if (!predicted.feasible) {
    record.measures = predicted;
    record.stop_reason = StepStop::kInfeasible;
    record.decision = StepDecision::kNone;
    return record;
  }
  record.predicted_f = predicted.objective;
  const double U0 = predicted.congruence->energy_mm4;
  const GradientBatchObjective objective = [&](const std::vector<Eigen::VectorXd>& xs) {
    std::vector<PoseVector> poses;
    std::vector<size_t> fresh;
    for (size_t i = 0; i < xs.size(); ++i)
      if (!seen.count(key_of(xs[i]))) {
        poses.push_back(ComposePose(start, free, xs[i]));
        fresh.push_back(i);
      }
    std::vector<PoseMeasures> measures = evaluate(poses);
    for (size_t k = 0; k < fresh.size(); ++k) {
      PoseMeasures& m = seen[key_of(xs[fresh[k]])];
      m = std::move(measures[k]);
      if (m.feasible) references.emplace_back(poses[k], &m);  // std::map: the element stays where it is
    }
    std::vector<ValueAndGradient> out(xs.size());
    for (size_t i = 0; i < xs.size(); ++i) {
      const PoseMeasures& m = seen.at(key_of(xs[i]));
      if (!m.feasible) continue;
      out[i].f = -m.congruence->energy_mm4 / U0;
      out[i].gradient.resize(n);
      for (Eigen::Index d = 0; d < n; ++d) out[i].gradient[d] = -m.congruence->gradient[static_cast<int>(free[d])] / U0;
    }
    return out;
  };
  const FletcherReevesResult r = MaximizeFletcherReeves(objective, x0, OptimizerOptions(spec, free));
  record.iterations = r.iterations;
  record.evaluations = r.evaluations;  // x0 included (cached above, counted once)
  record.stop_reason = ToStepStop(r.stop_reason);
  record.measures = seen.at(key_of(r.x));
  record.decision = record.measures.objective > predicted.objective ? StepDecision::kPolished : StepDecision::kPredicted;
  return record;
}

StepRecord RunExhaustiveStep(const ContactModel& model, EvaluatorPool& pool, const std::vector<Dof>& free,
                             const PoseVector& base) {
  const SceneSpec& spec = model.scene.spec;
  // Sample lists per free DOF, in pose order; the last DOF varies fastest.
  std::vector<std::vector<double>> samples;
  for (Dof dof : free) {
    const auto it = spec.exhaustive.ranges.find(dof);
    std::vector<double> values;
    if (it == spec.exhaustive.ranges.end()) {
      values.push_back(base[static_cast<int>(dof)]);
    } else {
      const SampleRange& range = it->second;
      for (int s = 0; s < range.samples; ++s)
        values.push_back(range.samples == 1 ? range.min
                                            : range.min + (range.max - range.min) * s / (range.samples - 1));
    }
    samples.push_back(std::move(values));
  }
  std::vector<PoseVector> poses;
  std::vector<size_t> index(free.size(), 0);
  for (bool more = true; more;) {
    PoseVector pose = base;
    for (size_t d = 0; d < free.size(); ++d) pose[static_cast<int>(free[d])] = samples[d][index[d]];
    poses.push_back(pose);
    more = false;
    for (size_t d = free.size(); d-- > 0;) {
      if (++index[d] < samples[d].size()) {
        more = true;
        break;
      }
      index[d] = 0;
    }
  }
  std::vector<PoseMeasures> measures = pool.Evaluate(poses);
  StepRecord record;
  record.evaluations = static_cast<int>(poses.size());
  int best = -1;
  for (size_t i = 0; i < measures.size(); ++i)
    if (measures[i].feasible && (best < 0 || measures[i].objective > measures[best].objective)) best = static_cast<int>(i);
  if (best < 0) {
    record.measures = measures.empty() ? PoseMeasures{} : measures.front();
    record.measures.pose = base;
    record.stop_reason = StepStop::kInfeasible;
    record.decision = StepDecision::kNone;
  } else {
    record.measures = measures[best];
    record.stop_reason = StepStop::kGrid;
    record.decision = StepDecision::kGrid;
  }
  return record;
}

StepRecord RunStepSearch(const ContactModel& model, EvaluatorPool& pool, StepSearch search,
                         const std::vector<Dof>& free, const PoseVector& start) {
  switch (search) {
    case StepSearch::kExhaustive: return RunExhaustiveStep(model, pool, free, start);
    case StepSearch::kOutwardSweep: return RunCongruenceStep(model, pool, free, start);
    case StepSearch::kTracking: return RunTrackingStep(model, pool, free, start);
    case StepSearch::kWarmStart: return RunFletcherReevesStep(model, pool, free, start);
  }
  JOINTSYNTH_DEMAND(false);
  return {};
}

}  // namespace

StepRecord OptimizeStep(const ContactModel& model, EvaluatorPool& pool, SearchKind kind,
                        const std::vector<Dof>& free, const PoseVector& start) {
  return RunStepSearch(model, pool, ResolveMethod(model.scene.spec, kind).step_search, free, start);
}

namespace {

size_t NearestStepIndex(const std::vector<double>& values, double value) {
  size_t best = 0;
  for (size_t k = 1; k < values.size(); ++k)
    if (std::abs(values[k] - value) < std::abs(values[best] - value)) best = k;
  return best;
}

// The congruence criterion's path (path_search.h): outward from the scanned pose. The step nearest the
// scanned stepped value (`scanned`) and those towards `from` are one sweep, each predicted from the
// sweep's steps before it; the steps towards `to` are a second sweep that continues from the nearest
// step and its neighbour towards `from`. The path lists both in stepped order, so a step's pose
// depends on how far it lies from the scan, not on where the requested range starts. On --resume the
// first sweep (the path's prefix up to the nearest step) is recomputed whole unless it is done, which
// reproduces it bit for bit.
template <class RunStep>
std::vector<StepRecord> RunOutwardFromTheScan(const std::vector<double>& values, double scanned,
                                              std::vector<StepRecord> done, const PathSearchOptions& options,
                                              const RunStep& run_step) {
  if (values.empty()) return done;
  const size_t k0 = NearestStepIndex(values, scanned);
  int new_steps = 0;
  const auto timed = [&](const std::vector<StepRecord>& history, double value) {
    const auto t0 = Clock::now();
    StepRecord record = run_step(history, value);
    record.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return record;
  };
  const auto stop = [&] { return options.stop_requested && options.stop_requested(); };
  if (done.size() < k0 + 1) {
    // The sweep is one unit (its steps are predicted from each other and become the path's prefix
    // together), so a max_new_steps below its length still runs it whole.
    const int sweep_steps = static_cast<int>(k0 + 1 - done.size());  // new steps of the path's prefix
    std::vector<StepRecord> sweep;  // values[k0], values[k0 − 1], ..., values[0]
    for (size_t k = k0 + 1; k-- > 0;) {
      if (stop()) return done;  // the sweep is computed whole or not at all: a stop drops its steps
      sweep.push_back(timed(sweep, values[k]));
      if (options.on_sweep_step) options.on_sweep_step(sweep, k0 + 1);
    }
    done.assign(sweep.rbegin(), sweep.rend());
    new_steps += sweep_steps;
    if (options.on_step) options.on_step(done, values.size());
  }
  std::vector<StepRecord> history;
  if (k0 >= 1) history.push_back(done[k0 - 1]);
  history.insert(history.end(), done.begin() + static_cast<std::ptrdiff_t>(k0), done.end());
  for (size_t k = done.size(); k < values.size(); ++k) {
    if (options.max_new_steps >= 0 && new_steps >= options.max_new_steps) break;
    if (stop()) break;
    StepRecord record = timed(history, values[k]);
    history.push_back(record);
    done.push_back(std::move(record));
    ++new_steps;
    if (options.on_step) options.on_step(done, values.size());
  }
  return done;
}

}  // namespace

std::vector<StepRecord> RunPathSearch(const ContactModel& model, const PathSearchOptions& options,
                                      std::vector<StepRecord> done) {
  const SceneSpec& spec = model.scene.spec;
  const std::vector<double> values = StepValues(spec.motion);
  JOINTSYNTH_DEMAND(done.size() <= values.size());
  EvaluatorPool pool(model, options.threads, options.evaluator);
  const int step_dof = static_cast<int>(spec.motion.step);
  const ResolvedMethod method = ResolveMethod(spec, options.kind);
  const bool warm_started = method.step_search != StepSearch::kExhaustive;
  const std::vector<Dof>& free = method.free;

  // One step of the chosen search from the history `previous` (the steps before it, lead-in included).
  const auto run_step = [&](const std::vector<StepRecord>& previous, double value) {
    // Warm start: the last feasible step's pose (its y is where the V0 search starts). A linear
    // prediction extrapolates from the last two steps when both are feasible.
    PoseVector start = spec.motion.initial;
    const size_t k = previous.size();
    if (warm_started) {
      if (k >= 1 && previous[k - 1].measures.feasible) {
        start = previous[k - 1].measures.pose;
        // Linear in the stepped value, so that a reversal (the lead-in walks away from the first
        // stepped value's side, the path then comes back) extrapolates the right way.
        if (method.linear_prediction && k >= 2 && previous[k - 2].measures.feasible) {
          const double dv = previous[k - 1].step_value - previous[k - 2].step_value;
          if (dv != 0)
            start += (value - previous[k - 1].step_value) / dv *
                     (previous[k - 1].measures.pose - previous[k - 2].measures.pose);
        }
      } else {
        for (size_t j = k; j-- > 0;)
          if (previous[j].measures.feasible) {
            start = previous[j].measures.pose;
            break;
          }
      }
    }
    start[step_dof] = value;
    const int64_t overlaps_before = pool.overlap_evaluations(), passes_before = pool.layer_passes(),
                  full_before = pool.full_layer_passes();
    StepRecord record = RunStepSearch(model, pool, method.step_search, free, start);
    record.step_value = value;
    record.overlap_evaluations = pool.overlap_evaluations() - overlaps_before;
    record.layer_passes = pool.layer_passes() - passes_before;
    record.full_layer_passes = pool.full_layer_passes() - full_before;
    record.warnings += pool.TakeWarnings();
    return record;
  };

  if (method.step_search == StepSearch::kOutwardSweep) return RunOutwardFromTheScan(values, spec.motion.initial[step_dof], std::move(done), options, run_step);

  // Lead-in (tracking only): when the first stepped value is more than half a step from the stepped
  // DOF's initial value (the scanned pose), the tracker first walks there by |by|, so that it is
  // warm-started from the scanned pose rather than thrown a whole range away. The lead-in steps are
  // history for the predictor, not part of the path. They are recomputed on --resume too
  // (deterministically), so a resumed run predicts exactly as an uninterrupted one.
  std::vector<StepRecord> history;
  if (method.lead_in && !values.empty())
    for (const double value : LeadInValues(spec.motion)) history.push_back(run_step(history, value));
  history.insert(history.end(), done.begin(), done.end());

  int new_steps = 0;
  for (size_t k = done.size(); k < values.size(); ++k) {
    if (options.max_new_steps >= 0 && new_steps >= options.max_new_steps) break;
    if (options.stop_requested && options.stop_requested()) break;
    const auto t0 = Clock::now();
    StepRecord record = run_step(history, values[k]);
    record.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    history.push_back(record);
    done.push_back(std::move(record));
    ++new_steps;
    if (options.on_step) options.on_step(done, values.size());
  }
  return done;
}

std::vector<Eigen::Isometry3d> FeasibleWorldMotions(const Scene& scene,
                                                    const std::vector<StepRecord>& steps) {
  std::vector<Eigen::Isometry3d> motions;
  for (const StepRecord& s : steps)
    if (s.measures.feasible)
      motions.push_back(PoseToWorldMotion(s.measures.pose, scene.origin_W_mm, scene.R_WN));
  return motions;
}

}  // namespace jointsynth
