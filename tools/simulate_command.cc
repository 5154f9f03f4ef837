// jointsynth simulate SCENE --out DIR   and   jointsynth exhaustive SCENE --out DIR
// Synthesises the path of motion (docs/method.md#step-loop) with stepped Fletcher–Reeves, or with the exhaustive
// baseline, and writes the run folder (sim/run/run_files.h).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sim/run/run_files.h"
#include "sim/run/run_report.h"
#include "sim/run/simulation.h"
#include "sim/run/stability.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/parallel.h"

namespace jointsynth::tools {
namespace {

struct SearchArgs {
  std::string scene_file, out_dir, data_dir;
  bool resume = false, force = false, no_cull = false, quiet = false, no_report = false, json = false;
  int threads = DefaultThreadCount(), max_steps = -1;
  bool stability = false;
};

// Parses the command line; nullopt and *exit_code set when the command ends here (--help, bad usage).
std::optional<SearchArgs> ParseSearchArgs(int argc, char** argv, SearchKind kind, int* exit_code) {
  const bool fr = kind == SearchKind::kFletcherReeves;
  SearchArgs a;
  auto& [scene_file, out_dir, data_dir, resume, force, no_cull, quiet, no_report, json, threads, max_steps, stability] = a;
  CLI::App app{fr ? "Synthesise the path of motion: step one DOF and optimise the others with "
                    "Fletcher–Reeves at each step (DESIGN §9)."
                  : "The exhaustive baseline: at each step, sample every free DOF on the scene's "
                    "[exhaustive] grid and keep the best f (thesis §5.1).",
               fr ? "jointsynth simulate" : "jointsynth exhaustive"};
  app.add_option("SCENE", scene_file, "scene file (TOML)")->required();
  app.add_option("--out", out_dir, "run folder for path.csv, transforms.csv, run.json, ...")->required();
  app.add_flag("--resume", resume, "continue an interrupted run in --out from its last finished step");
  app.add_flag("--force", force, "replace an earlier run in --out");
  app.add_option("--threads", threads, "worker threads (results do not depend on it)")
      ->default_val(threads)->check(Checked(ThreadsRule()));
  app.add_flag("--no-cull", no_cull, "run the plain narrow phase without FCL brick culling");
  app.add_option("--max-steps", max_steps, "stop after this many new steps (resumable; a congruence path's first sweep, from the scan to `from`, runs whole); -1: all")
      ->default_val(-1)->check(Checked(CountRule(kMaxCountOption, true, "steps")));
  app.add_option("--data", data_dir, "what ${JOINTSYNTH_DATA} expands to in the scene's paths");
  app.add_flag("--quiet", quiet, "no summary on stdout");
  app.add_flag("--json", json, "the summary as one JSON object on stdout (progress and warnings stay on stderr)");
  app.add_flag("--no-report", no_report, "skip the animation, plots and index.html (sim/run_report.h)");
  if (fr)
    app.add_flag("--stability", stability,
                 "after the path, rerun it with the model's uncertain inputs changed one at a time (congruence: "
                 "cartilage +-0.5 mm, load x2 and /2; volume criteria: V0 x2 and /2; every criterion: the start "
                 "pose +-0.3 mm / +-1 deg per free DOF): stability.json, stability.csv, plots/stability.svg; the "
                 "band is the largest roll, pitch or yaw difference from the path (deg)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    *exit_code = ExitForParse(app, e);
    return std::nullopt;
  }
  return a;
}

// The summary on stdout: steps, evaluations, the axis, and where the report is.
void PrintSummary(const Scene& scene, const std::vector<StepRecord>& steps, const RunInfo& info,
                  const std::filesystem::path& dir, const std::optional<RunReport>& report) {
  int feasible = 0, evaluations = 0;
  double seconds = 0;
  for (const StepRecord& s : steps) {
    feasible += s.measures.feasible;
    evaluations += s.evaluations;
    seconds += s.seconds;
  }
  std::printf("%s: %zu steps (%d feasible), %d evaluations, %.2f s in steps -> %s\n", info.command.c_str(),
              steps.size(), feasible, evaluations, seconds, dir.c_str());
  const AxisFit axis = FitPathAxis(scene, steps);
  if (axis.valid)
    std::printf("axis: direction (%.4f, %.4f, %.4f), inclination %.2f deg, deviation %.2f deg, "
                "dispersion %.2f deg\n",
                axis.direction_W.x(), axis.direction_W.y(), axis.direction_W.z(), axis.inclination_deg,
                axis.deviation_deg, axis.dispersion_deg);
  else
    std::printf("axis: undefined (fewer than two feasible steps with a measurable rotation)\n");
  if (!info.complete) std::printf("incomplete: continue with --resume\n");
  if (report)
    std::printf("report: %s (%d frames rendered in %.2f s, plots in %.2f s)\n", report->index_html.c_str(),
                report->frames, report->render_seconds, report->plot_seconds);
}

// The summary as one JSON object (--json): the counts, the axis (null fields when undefined), whether
// the run is complete, the warnings' total, and the files a script opens next.
void PrintSummaryJson(const Scene& scene, const std::vector<StepRecord>& steps, const RunInfo& info,
                      const std::filesystem::path& dir, const std::optional<RunReport>& report) {
  int feasible = 0, evaluations = 0, warnings = 0;
  double seconds = 0;
  for (const StepRecord& s : steps) {
    feasible += s.measures.feasible;
    evaluations += s.evaluations;
    seconds += s.seconds;
    warnings += s.warnings.total();
  }
  const AxisFit axis = FitPathAxis(scene, steps);
  nlohmann::ordered_json j;
  j["command"] = info.command;
  j["run_dir"] = dir.string();
  j["complete"] = info.complete;
  j["steps"] = steps.size();
  j["feasible_steps"] = feasible;
  j["evaluations"] = evaluations;
  j["seconds_in_steps"] = seconds;
  j["warnings"] = warnings;
  nlohmann::ordered_json a;
  a["valid"] = axis.valid;
  if (axis.valid) {
    a["direction"] = {axis.direction_W.x(), axis.direction_W.y(), axis.direction_W.z()};
    a["inclination_deg"] = axis.inclination_deg;
    a["deviation_deg"] = axis.deviation_deg;
    a["dispersion_deg"] = axis.dispersion_deg;
  }
  j["axis"] = a;
  j["path_csv"] = (dir / "path.csv").string();
  j["run_json"] = (dir / "run.json").string();
  j["index_html"] = report ? nlohmann::ordered_json(report->index_html.string()) : nlohmann::ordered_json();
  std::printf("%s\n", j.dump().c_str());
}

// The animation, plots and index.html, with a progress bar. A stop signal ends it after the frame
// being rendered (RunReport::stopped: no animation file, no temporary, nothing of this report).
Expected<RunReport> WriteReport(const Scene& scene, const std::filesystem::path& dir, int threads,
                                std::chrono::steady_clock::time_point invocation_start) {
  RunReportOptions report_options;
  report_options.frames.threads = threads;
  report_options.invocation_start = invocation_start;  // the page's wall time includes the report
  ProgressBar render_progress("report");
  report_options.on_frame = [&](size_t frames_done, size_t frames_total) {
    render_progress.Update(frames_done, frames_total, "rendering");
  };
  report_options.stop_requested = [] { return StopSignal() != 0; };
  Expected<RunReport> written = WriteRunReport(scene, dir, report_options);
  render_progress.Finish();
  return written;
}

int RunSearch(int argc, char** argv, SearchKind kind) {
  const bool fr = kind == SearchKind::kFletcherReeves;
  int exit_code = kExitOk;
  const std::optional<SearchArgs> args = ParseSearchArgs(argc, argv, kind, &exit_code);
  if (!args) return exit_code;
  const auto& [scene_file, out_dir, data_dir, resume, force, no_cull, quiet, no_report, json, threads, max_steps,
               stability] = *args;
  const auto t0 = std::chrono::steady_clock::now();
  SceneLoadOptions load;
  if (!data_dir.empty()) load.data_dir = data_dir;
  Expected<Scene> scene = LoadScene(scene_file, load);
  if (!scene.ok()) return ReportError(scene.error());

  const std::filesystem::path dir(out_dir);
  SimulationOptions options;
  options.kind = kind;
  options.threads = threads;
  options.cull = !no_cull;
  options.max_new_steps = max_steps;
  options.out = dir;
  options.resume = resume;
  options.force = force;
  options.start = t0;
  PathProgress progress(fr ? "simulate" : "exhaustive", *scene);
  options.on_resume = [&](size_t finished) { Note("resuming %s after %zu finished steps\n", dir.c_str(), finished); };
  options.on_sweep_step = [&](const std::vector<StepRecord>& sweep, size_t total) { progress.Sweep(sweep, total); };
  options.on_step = [&](const std::vector<StepRecord>& steps, size_t total) { progress.Step(steps, total); };
  InstallStopSignals();  // Ctrl-C / SIGTERM: stop after the step in progress is written
  options.stop_requested = [] { return StopSignal() != 0; };
  Expected<Simulation> run = Simulate(*scene, options);
  progress.Finish();
  if (!run.ok()) return ReportError(run.error());
  const std::vector<StepRecord>& steps = run->steps;
  const RunInfo& info = run->info;
  if (run->stopped && StopSignal())
    return ExitForStop("jointsynth " + info.command + " " + scene_file + " --out " + out_dir + " --resume");
  if (const std::string summary = WarningSummary(steps); !summary.empty()) Note("%s", summary.c_str());
  if (stability && info.complete) {
    ProgressBar variants_progress("simulate --stability");
    StabilityOptions stability_options;
    stability_options.search.threads = threads;
    stability_options.search.evaluator.cull = !no_cull;
    stability_options.on_variant = [&](size_t done_variants, size_t total, const std::string& name) {
      variants_progress.Update(done_variants, total, name);
    };
    stability_options.search.stop_requested = [] { return StopSignal() != 0; };
    Expected<StabilityResult> band = RunStability(*scene, steps, stability_options);
    variants_progress.Finish();
    if (!band.ok()) return ReportError(band.error());
    if (band->stopped)
      return ExitForStopSaying("the path is written in full, the stability variants are not; run them with: jointsynth " +
                               info.command + " " + scene_file + " --out " + out_dir + " --resume --stability");
    if (Expected<std::vector<std::filesystem::path>> ok = WriteStabilityFiles(dir, *scene, steps, *band); !ok.ok())
      return ReportError(ok.error());
    if (!quiet && !json) {
      const std::string above = UnstableVariantsText(band->variants);
      std::printf("stability: band %.2f deg over %zu variants (%s; threshold %.0f deg%s%s) -> %s\n", band->band_deg,
                  band->variants.size(), band->stable() ? "stable" : "UNSTABLE", kStableBandDeg,
                  above.empty() ? "" : "; above it: ", above.c_str(), (dir / "stability.json").c_str());
    }
  }

  std::optional<RunReport> report;
  if (!no_report) {
    // A stop signal after the path (during the stability variants' writes, or before the report) or
    // during the report: the path's files stay as they are; --resume makes the report (and continues
    // a path that --max-steps cut short).
    const std::string rebuild = std::string(info.complete ? "the path is complete" : "the path's finished steps are written") +
                                " (path.csv, transforms.csv, run.json); the report (animation, plots, index.html) is "
                                "not; make it with: jointsynth " +
                                info.command + " " + scene_file + " --out " + out_dir + " --resume";
    if (StopSignal()) return ExitForStopSaying(rebuild);
    Expected<RunReport> written = WriteReport(*scene, dir, threads, t0);
    if (!written.ok()) return ReportError(written.error());
    if (written->stopped) return ExitForStopSaying(rebuild);
    report = std::move(written).value();
  }
  // A signal while the report's last files (plots, page) were written: they are whole, the run complete.
  if (StopSignal()) return ExitForStopSaying("the path and its report are written in full: " + dir.string());

  if (json) PrintSummaryJson(*scene, steps, info, dir, report);
  else if (!quiet) PrintSummary(*scene, steps, info, dir, report);
  return kExitOk;
}

}  // namespace

int SimulateMain(int argc, char** argv) { return RunSearch(argc, argv, SearchKind::kFletcherReeves); }
int ExhaustiveMain(int argc, char** argv) { return RunSearch(argc, argv, SearchKind::kExhaustive); }

}  // namespace jointsynth::tools
