// jointsynth compare SCENE --out DIR: the scene run with method = "thesis" and method = "robust",
// side by side (sim/run/method_comparison.h).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/run/method_comparison.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/parallel.h"

namespace jointsynth::tools {

int CompareMain(int argc, char** argv) {
  CLI::App app{"Run one scene with both methods, method = \"thesis\" (DESIGN 3-9) and method = \"robust\"\n"
               "(DESIGN 16), and write DIR/thesis and DIR/robust (run folders), DIR/compare.md (the\n"
               "side-by-side table), DIR/compare.csv (both paths per step) and the overlaid plots\n"
               "DIR/dofs.svg|png and DIR/measures.svg|png. The scene's own section keys apply to both.\n"
               "Ctrl-C or SIGTERM stops it after the step in progress (exit 130 or 143; the methods' run\n"
               "folders finished by then stay, the rest is not written).",
               "jointsynth compare"};
  std::string scene_file, out_dir, data_dir;
  bool force = false, no_cull = false, quiet = false;
  int threads = DefaultThreadCount();
  app.add_option("SCENE", scene_file, "scene file (TOML)")->required();
  app.add_option("--out", out_dir, "output folder")->required();
  app.add_flag("--force", force, "replace an earlier comparison in --out (removed when the new one starts)");
  app.add_option("--threads", threads, "worker threads (results do not depend on it)")
      ->default_val(threads)->check(Checked(ThreadsRule()));
  app.add_flag("--no-cull", no_cull, "run the plain narrow phase without FCL brick culling");
  app.add_option("--data", data_dir, "what ${JOINTSYNTH_DATA} expands to in the scene's paths");
  app.add_flag("--quiet", quiet, "no table on stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  const std::filesystem::path dir(out_dir);
  if (Expected<bool> open = OpenOutputFolder(dir, ComparisonFolderRules(), false, force); !open.ok())
    return ReportError(open.error());
  CompareOptions options;
  if (!data_dir.empty()) options.load.data_dir = data_dir;
  options.threads = threads;
  options.cull = !no_cull;
  std::unique_ptr<ProgressBar> progress;
  Method current = Method::kThesis;
  options.on_step = [&](Method method, size_t done, size_t total) {
    if (!progress || method != current) {
      if (progress) progress->Finish();
      progress = std::make_unique<ProgressBar>(method == Method::kThesis ? "thesis" : "robust");
      current = method;
    }
    progress->Update(done, total, "");
  };
  InstallStopSignals();  // Ctrl-C / SIGTERM: stop after the step in progress
  options.stop_requested = [] { return StopSignal() != 0; };
  Expected<MethodComparison> comparison = CompareMethods(scene_file, dir, options);
  if (progress) progress->Finish();
  if (!comparison.ok()) return ReportError(comparison.error());
  if (comparison->stopped)
    return ExitForStopSaying(std::string(comparison->thesis.stopped
                                             ? "nothing is written"
                                             : (dir / "thesis").string() + " is written, robust/ and compare.md are not") +
                             " (compare has no --resume); run it again: " + CommandLine(argc, argv));
  // A signal while the last files were written: they are whole, the comparison complete.
  if (StopSignal()) return ExitForStopSaying("the comparison is written in full: " + (dir / "compare.md").string());
  if (!quiet) std::printf("%s\nwritten: %s\n", ComparisonMarkdown(*comparison).c_str(), dir.c_str());
  return kExitOk;
}

}  // namespace jointsynth::tools
