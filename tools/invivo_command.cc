// jointsynth invivo SCENE --fixed-kinematics F --moving-kinematics M --out DIR
// In-vivo validation: synthesise the path over the measured range of the scene's stepped
// DOF and score it frame by frame against measured motion, beside the no-coupling and fixed-axis
// baselines (sim/invivo/invivo.h).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/invivo/invivo.h"
#include "sim/run/run_files.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/parallel.h"

namespace jointsynth::tools {

constexpr const char* kInvivoDescription =
      "In-vivo validation: synthesise the path over the measured range of the scene's stepped DOF "
      "(rounded outwards to multiples of the scene's `by`, anchored at 0, starting from the scanned pose "
      "as simulate does) and compare it frame by frame, at the same stepped value, with measured bone "
      "kinematics: rotation error (the angle of R_predicted^T R_measured), the moving origin's error (mm) "
      "and each DOF's, beside two baselines: (a) no coupling (every other DOF at its scanned value) and "
      "(b) a rotation about Manter's fixed cadaver-average axis. Kinematics files: the JMA text format "
      "(16 comma-separated numbers a line, a row-major 4x4, mm) or a CSV with the header frame,m00,...,m33; "
      "each 4x4 maps the bone's mesh file coordinates to the lab. Writes DIR/invivo.json, invivo.csv, "
      "invivo.md, dofs.svg, f.svg and the path's run folder DIR/run, and prints the table and the verdict "
      "(whether the model beats both baselines by min(0.5 deg, 25%)).";

namespace {

// The result into `dir`, replacing an earlier one (--force: removed only now that the new one is
// ready), then the table or invivo.json on stdout.
int WriteAndPrint(const std::filesystem::path& dir, const Scene& scene, const InvivoResult& result,
                  const InvivoRunInfo& info, bool force, bool json) {
  if (Expected<bool> open = OpenOutputFolder(dir, InvivoFolderRules(), false, force); !open.ok())
    return ReportError(open.error());
  Expected<std::vector<std::filesystem::path>> written = WriteInvivoFolder(dir, scene, result, info);
  if (!written.ok()) return ReportError(written.error());
  // A signal during the writes: they are finished (each file is written whole), the result is complete.
  if (StopSignal()) return ExitForStopSaying("the result is written in full: " + dir.string());
  if (json) {
    std::printf("%s", InvivoJson(scene, result, info).c_str());
    return kExitOk;
  }
  std::printf("%s", InvivoMarkdown(scene, result, info).substr(std::string("# In-vivo validation\n\n").size()).c_str());
  std::printf("wrote %s (index.html, invivo.json, invivo.csv, invivo.md, dofs.svg/png, f.svg/png, run/) in %.1f s\n",
              dir.c_str(), info.total_seconds);
  return kExitOk;
}

}  // namespace

int InvivoMain(int argc, char** argv) {
  CLI::App app{kInvivoDescription, "jointsynth invivo"};
  std::string scene_file, fixed_file, moving_file, out_dir, data_dir;
  bool force = false, no_cull = false, stability = false, allow_far = false, json = false;
  int threads = DefaultThreadCount();
  app.add_option("SCENE", scene_file, "scene file (TOML); its [motion] step, by and method are used")->required();
  app.add_option("--fixed-kinematics", fixed_file, "pose series of the fixed body (calcaneus)")->required();
  app.add_option("--moving-kinematics", moving_file, "pose series of the moving body (talus), frame for frame")
      ->required();
  app.add_option("--out", out_dir, "output folder")->required();
  app.add_option("--data", data_dir, "what ${JOINTSYNTH_DATA} expands to in the scene's paths");
  app.add_option("--threads", threads, "worker threads (results do not depend on it)")
      ->default_val(threads)->check(Checked(ThreadsRule()));
  app.add_flag("--force", force,
               "replace an earlier invivo result in --out: its files are removed once the new result is ready to be "
               "written, so an interrupted or failed rerun keeps the earlier one");
  app.add_flag("--no-cull", no_cull, "run the plain narrow phase without FCL brick culling");
  app.add_flag("--stability", stability,
               "also rerun the path with the model's uncertain inputs changed one at a time (congruence: cartilage "
               "+-0.5 mm, load x2 and /2; volume criteria: V0 x2 and /2; every criterion: the start pose +-0.3 mm / "
               "+-1 deg per free DOF) and report each variant's band, the largest roll, pitch or yaw difference of "
               "its prediction from the model's (deg; above 1 deg the verdict says unstable)");
  app.add_flag("--allow-far", allow_far,
               "compare even when the measured moving bone lies on average more than " +
                   FormatDouble(kFarMeanDistanceMm) + " mm or " + FormatDouble(kFarMeanAngleDeg) +
                   " deg from its scanned pose (refused otherwise: kinematics of another subject?)");
  app.add_flag("--json", json, "print invivo.json (the errors, the baselines, the verdict) on stdout instead of the table");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::filesystem::path dir(out_dir);
  // The folder is checked now (an earlier result is refused without --force) but the earlier result
  // is removed only when the new one is ready to be written (below): an interrupted or failed
  // --force rerun leaves it as it was.
  OutputFolderRules check_only = InvivoFolderRules();
  check_only.stale.clear();
  if (Expected<bool> open = OpenOutputFolder(dir, check_only, false, force); !open.ok())
    return ReportError(open.error());
  // The kinematics first: a bad file is reported before the bodies are voxelised.
  Expected<PoseSeries> fixed = ReadPoseSeries(fixed_file);
  if (!fixed.ok()) return ReportError(fixed.error());
  Expected<PoseSeries> moving = ReadPoseSeries(moving_file);
  if (!moving.ok()) return ReportError(moving.error());
  SceneLoadOptions load;
  if (!data_dir.empty()) load.data_dir = data_dir;
  Expected<Scene> scene = LoadScene(scene_file, load);
  if (!scene.ok()) return ReportError(scene.error());
  Expected<std::vector<MeasuredFrame>> measured = MeasuredMotions(*scene, *fixed, *moving);
  if (!measured.ok()) return ReportError(measured.error());
  if (!allow_far)
    if (std::optional<Error> far = CheckSubjectMatch(*scene, *measured, moving_file)) return ReportError(*far);

  PathProgress progress("invivo", *scene);  // RunInvivo sets the scene's motion to the path's range
  InvivoOptions options;
  options.threads = threads;
  options.evaluator.cull = !no_cull;
  options.on_sweep_step = [&](const std::vector<StepRecord>& sweep, size_t total) { progress.Sweep(sweep, total); };
  options.on_step = [&](const std::vector<StepRecord>& steps, size_t total) { progress.Step(steps, total); };
  options.stability = stability;
  std::optional<ProgressBar> variants_progress;  // started when the first variant begins (its own ETA)
  options.on_variant = [&](size_t done, size_t total, const std::string& name) {
    if (!variants_progress) {
      progress.Finish();
      variants_progress.emplace("invivo --stability");
    }
    variants_progress->Update(done, total, name);
  };
  InstallStopSignals();  // Ctrl-C / SIGTERM: stop after the step in progress; nothing is written then
  options.stop_requested = [] { return StopSignal() != 0; };
  Expected<InvivoResult> run = RunInvivo(*scene, *measured, options);
  progress.Finish();
  if (variants_progress) variants_progress->Finish();
  if (!run.ok()) return ReportError(run.error());
  const InvivoResult& result = *run;
  if (result.stopped)
    return ExitForStopSaying(std::string(force && std::filesystem::exists(dir / InvivoFolderRules().marker)
                                             ? "nothing is written, the earlier result in " + out_dir + " is kept"
                                             : "nothing is written") +
                             " (invivo has no --resume); run it again: " + CommandLine(argc, argv));

  InvivoRunInfo info;
  info.scene_file = scene_file;
  info.fixed_kinematics = fixed_file;
  info.moving_kinematics = moving_file;
  info.version = JOINTSYNTH_VERSION;
  info.threads = threads;
  info.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return WriteAndPrint(dir, *scene, result, info, force, json);
}

}  // namespace jointsynth::tools
