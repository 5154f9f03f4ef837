#include "sim/run/simulation.h"

#include <utility>

#include "sim/run/output_folder.h"

namespace jointsynth {

Expected<Simulation> Simulate(const Scene& scene, const SimulationOptions& options) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = options.start.value_or(Clock::now());
  const auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  Simulation run;
  std::vector<StepRecord> done;
  if (options.resume && !options.out)
    return Error{"", 0, "resume", "a run can be resumed only from its run folder (give the folder)"};
  if (options.out) {
    const std::filesystem::path& dir = *options.out;
    // The folder's path, an earlier run (refused unless resumed or forced), a killed run's
    // temporaries and, with force, the earlier report: sim/run/output_folder.h.
    if (Expected<bool> open = OpenOutputFolder(dir, RunFolderRules(), options.resume, options.force); !open.ok())
      return open.error();
    if (options.resume) {
      Expected<std::vector<StepRecord>> earlier = ReadRunForResume(dir, scene);
      if (!earlier.ok()) return earlier.error();
      done = std::move(earlier).value();
      run.resumed_steps = done.size();
      if (options.on_resume) options.on_resume(done.size());
    }
  }

  const ContactModel model(scene, options.threads);
  RunInfo& info = run.info;
  info.command = options.kind == SearchKind::kFletcherReeves ? "simulate" : "exhaustive";
  info.kind = options.kind;
  info.version = JOINTSYNTH_VERSION;
  info.threads = options.threads;
  info.cull = options.cull;
  std::optional<Error> write_error;
  PathSearchOptions search;
  search.kind = options.kind;
  search.threads = options.threads;
  search.evaluator.cull = options.cull;
  search.max_new_steps = options.max_new_steps;
  search.on_sweep_step = options.on_sweep_step;
  search.stop_requested = [&] {
    // A failed write ends the run: every later step would fail to be saved too.
    if (write_error) return true;
    if (options.stop_requested && options.stop_requested()) run.stopped = true;
    return run.stopped;
  };
  search.on_step = [&](const std::vector<StepRecord>& steps, size_t total) {
    info.complete = steps.size() == total;
    info.total_seconds = seconds();
    if (options.out) {
      Expected<bool> ok = WriteRunFolder(*options.out, scene, steps, info);
      if (!ok.ok()) {
        write_error = ok.error();
        return;
      }
    }
    if (options.on_step) options.on_step(steps, total);
  };
  run.steps = RunPathSearch(model, search, std::move(done));
  if (write_error) return *write_error;
  const size_t total = StepValues(scene.spec.motion).size();
  info.complete = run.steps.size() == total;
  info.total_seconds = seconds();
  // A resumed run with nothing left still refreshes its files.
  if (options.out)
    if (Expected<bool> ok = WriteRunFolder(*options.out, scene, run.steps, info); !ok.ok()) return ok.error();
  return run;
}

}  // namespace jointsynth
