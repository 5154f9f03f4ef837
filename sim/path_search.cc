#include "sim/path_search.h"

#include <chrono>
#include <cmath>
#include <map>

#include "sim/fletcher_reeves.h"
#include "voxel/demand.h"
#include "voxel/parallel.h"

namespace jointsynth {

EvaluatorPool::EvaluatorPool(const ContactModel& model, int threads, const EvaluatorOptions& options) {
  JOINTSYNTH_DEMAND(threads >= 1);
  evaluators_.reserve(threads);
  for (int t = 0; t < threads; ++t) evaluators_.emplace_back(model, options);
}

std::vector<PoseMeasures> EvaluatorPool::Evaluate(const std::vector<PoseVector>& poses) {
  std::vector<PoseMeasures> out(poses.size());
  ParallelFor(static_cast<int64_t>(poses.size()), threads(),
              [&](int worker, int64_t i) { out[i] = evaluators_[worker].Evaluate(poses[i]); });
  return out;
}

std::vector<double> StepValues(const MotionSpec& motion) {
  JOINTSYNTH_DEMAND(motion.by != 0);
  std::vector<double> values;
  const double span = (motion.to - motion.from) / motion.by;
  const int n = static_cast<int>(std::floor(span + 0.5 + 1e-9));
  for (int k = 0; k <= std::max(0, n); ++k) values.push_back(motion.from + k * motion.by);
  return values;
}

std::vector<Dof> FreeDofs(const MotionSpec& motion) {
  std::vector<Dof> free;
  for (int d = 0; d < kNumDofs; ++d)
    if (Dof(d) != motion.step && Dof(d) != Dof::kY) free.push_back(Dof(d));
  return free;
}

namespace {

using Clock = std::chrono::steady_clock;

PoseVector ComposePose(const PoseVector& base, const std::vector<Dof>& free, const Eigen::VectorXd& x) {
  PoseVector pose = base;
  for (size_t i = 0; i < free.size(); ++i) pose[static_cast<int>(free[i])] = x[static_cast<Eigen::Index>(i)];
  return pose;
}

StepRecord RunFletcherReevesStep(const ContactModel& model, EvaluatorPool& pool, const PoseVector& start) {
  const SceneSpec& spec = model.scene.spec;
  const std::vector<Dof> free = FreeDofs(spec.motion);
  const Eigen::Index n = static_cast<Eigen::Index>(free.size());
  Eigen::VectorXd x0(n);
  FletcherReevesOptions options;
  options.gradient_step.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Dof dof = free[i];
    x0[i] = start[static_cast<int>(dof)];
    const auto it = spec.optimizer.gradient_step.find(dof);
    options.gradient_step[i] =
        it != spec.optimizer.gradient_step.end()
            ? it->second
            : DofFromFileUnit(dof, IsAngular(dof) ? OptimizerSpec::kDefaultGradientStepDeg
                                                  : OptimizerSpec::kDefaultGradientStepMm);
  }
  options.line_step = spec.optimizer.line_step;
  options.line_accuracy = spec.optimizer.line_accuracy;
  options.gradient_tol = spec.optimizer.gradient_tol;
  options.max_iterations = spec.optimizer.max_iterations;
  options.scaled = spec.optimizer.scaled;

  // Every evaluated point's measures, so the best one needs no re-evaluation.
  std::map<std::vector<double>, PoseMeasures> seen;
  const BatchObjective objective = [&](const std::vector<Eigen::VectorXd>& xs) {
    std::vector<PoseVector> poses;
    poses.reserve(xs.size());
    for (const Eigen::VectorXd& x : xs) poses.push_back(ComposePose(start, free, x));
    std::vector<PoseMeasures> measures = pool.Evaluate(poses);
    std::vector<std::optional<double>> values(xs.size());
    for (size_t i = 0; i < xs.size(); ++i) {
      if (measures[i].feasible) values[i] = measures[i].f;
      seen[std::vector<double>(xs[i].data(), xs[i].data() + n)] = std::move(measures[i]);
    }
    return values;
  };
  const FletcherReevesResult r = MaximizeFletcherReeves(objective, x0, options);
  StepRecord record;
  record.iterations = r.iterations;
  record.evaluations = r.evaluations;
  record.stop_reason = std::string(StopReasonName(r.stop_reason));
  const auto it = seen.find(std::vector<double>(r.x.data(), r.x.data() + n));
  JOINTSYNTH_DEMAND(it != seen.end());
  record.measures = it->second;
  if (!record.measures.feasible) record.stop_reason = "infeasible";
  return record;
}

StepRecord RunExhaustiveStep(const ContactModel& model, EvaluatorPool& pool, const PoseVector& base) {
  const SceneSpec& spec = model.scene.spec;
  const std::vector<Dof> free = FreeDofs(spec.motion);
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
    if (measures[i].feasible && (best < 0 || measures[i].f > measures[best].f)) best = static_cast<int>(i);
  if (best < 0) {
    record.measures = measures.empty() ? PoseMeasures{} : measures.front();
    record.measures.pose = base;
    record.stop_reason = "infeasible";
  } else {
    record.measures = measures[best];
    record.stop_reason = "grid";
  }
  return record;
}

}  // namespace

std::vector<StepRecord> RunPathSearch(const ContactModel& model, const PathSearchOptions& options,
                                      std::vector<StepRecord> done) {
  const SceneSpec& spec = model.scene.spec;
  const std::vector<double> values = StepValues(spec.motion);
  JOINTSYNTH_DEMAND(done.size() <= values.size());
  EvaluatorPool pool(model, options.threads, options.evaluator);
  const int step_dof = static_cast<int>(spec.motion.step);
  int new_steps = 0;
  for (size_t k = done.size(); k < values.size(); ++k) {
    if (options.max_new_steps >= 0 && new_steps >= options.max_new_steps) break;
    const auto t0 = Clock::now();
    // Warm start: the last feasible step's pose (its y is where the V0 search starts).
    PoseVector start = spec.motion.initial;
    if (options.kind == SearchKind::kFletcherReeves) {
      for (size_t j = k; j-- > 0;)
        if (done[j].measures.feasible) {
          start = done[j].measures.pose;
          break;
        }
    }
    start[step_dof] = values[k];
    StepRecord record = options.kind == SearchKind::kFletcherReeves ? RunFletcherReevesStep(model, pool, start)
                                                                     : RunExhaustiveStep(model, pool, start);
    record.step_value = values[k];
    record.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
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
