// jointsynth validate [--out DIR] [--threads N] [--scenes DIR]
// Runs the thesis's synthetic cases (docs/method.md#synthetic-cases) with Fletcher–Reeves and the exhaustive search,
// prints them side by side, and exits 1 when an expected behaviour is not met (sim/validation/validation.h).
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/validation/phantom_validation.h"
#include "sim/validation/validation.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/parallel.h"

namespace jointsynth::tools {

int ValidateMain(int argc, char** argv) {
  CLI::App app{"Scripted validation on the thesis's synthetic cases: cube over sphere and ellipsoid in a\n"
               "track, each with Fletcher-Reeves and the exhaustive baseline. Exits 1 if an expected\n"
               "behaviour fails. Ctrl-C or SIGTERM stops it after the step in progress (exit 130 or 143;\n"
               "nothing is checked then, the finished cases' files stay in --out).",
               "jointsynth validate"};
  std::string out_dir, scenes_dir = BundledScenesDir().string();
  int threads = DefaultThreadCount();
  bool phantoms = false;
  std::string kinds = "barrel,torus";
  app.add_flag("--phantoms", phantoms,
               "instead: screw-joint phantoms with known axes, robust against thesis method (needs --out)");
  app.add_option("--kinds", kinds, "with --phantoms: the phantom kinds to run, comma-separated")
      ->default_val(kinds);
  bool true_path_only = false;
  app.add_flag("--true-path-only", true_path_only,
               "with --phantoms: only measure f along each phantom's true path (both methods), no path synthesis");
  app.add_option("--out", out_dir, "write each case's run folders under this folder");
  bool force = false;
  app.add_flag("--force", force, "write into an --out that is not empty (each case's files are replaced)");
  app.add_option("--scenes", scenes_dir, "the folder with cube_over_sphere.toml and ellipsoid_in_track.toml")
      ->default_val(scenes_dir);
  app.add_option("--threads", threads, "worker threads (results do not depend on it)")->default_val(threads)->check(Checked(ThreadsRule()));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  if (!out_dir.empty())
    if (std::optional<Error> there = RefuseExistingOutput(out_dir, force)) return ReportError(*there);
  InstallStopSignals();  // Ctrl-C / SIGTERM: stop after the step in progress
  // What an interrupted validation leaves, and how to go on (no --resume: the cases run again).
  const auto stopped = [&] {
    return ExitForStopSaying(std::string(out_dir.empty() ? "nothing is checked"
                                                         : "the finished cases' files are written under " + out_dir +
                                                               ", nothing is checked") +
                             " (validate has no --resume); run it again: " +
                             (out_dir.empty() ? CommandLine(argc, argv) : CommandLineWithForce(argc, argv)));
  };
  if (phantoms) {
    if (out_dir.empty()) {
      Note("--phantoms needs --out DIR for the phantoms and runs\n");
      return kExitUsage;
    }
    PhantomValidationOptions po;
    po.out_dir = out_dir;
    po.threads = threads;
    std::vector<PhantomCase> selected;
    for (const PhantomCase& c : po.cases)
      if (("," + kinds + ",").find("," + std::string(ScrewKindName(c.kind)) + ",") != std::string::npos)
        selected.push_back(c);
    if (selected.empty()) {
      Note("--kinds: expected barrel and/or torus, got '%s'\n", kinds.c_str());
      return kExitUsage;
    }
    po.cases = selected;
    po.run_paths = !true_path_only;
    po.stop_requested = [] { return StopSignal() != 0; };
    Expected<std::vector<PhantomResult>> results = RunPhantomValidation(po);
    if (!results.ok()) return ReportError(results.error());
    if (results->size() < po.cases.size()) return stopped();
    std::printf("%s", FormatPhantomResults(*results).c_str());
    int passed = 0, failed = 0;
    for (const PhantomResult& r : *results) (r.passed() ? passed : failed)++;
    std::printf("validate --phantoms: %d passed, %d failed (the robust method's axis and the uniform-layer congruence "
                "axis within %.1f deg of the truth)\n",
                passed, failed, kPhantomAxisTolerance_deg);
    if (StopSignal()) return ExitForStopSaying("the validation is complete: the table above");
    return failed == 0 ? kExitOk : kExitBadInput;
  }
  ValidationOptions options;
  options.scenes_dir = scenes_dir;
  options.out_dir = out_dir;
  options.threads = threads;
  options.stop_requested = [] { return StopSignal() != 0; };
  Expected<std::vector<ValidationCase>> cases = RunSyntheticValidation(options);
  if (!cases.ok()) return ReportError(cases.error());
  if (cases->size() < 2) return stopped();  // RunSyntheticValidation's two cases, fewer when stopped
  bool all = true;
  int passed = 0, failed = 0, informational = 0;
  for (const ValidationCase& c : *cases) {
    std::printf("%s\n", FormatValidationCase(c, Dof::kX).c_str());
    for (const ValidationCheck& check : c.checks)
      (check.passed ? passed : check.required ? failed : informational)++;
    all = all && c.passed();
  }
  std::printf("validate: %d passed, %d failed (%d informational not met)\n", passed, failed, informational);
  if (StopSignal()) return ExitForStopSaying("the validation is complete: the table above");
  return all ? kExitOk : kExitBadInput;
}

}  // namespace jointsynth::tools
