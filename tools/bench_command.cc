// jointsynth bench SCENE [--steps N] [--threads T] [--with-threads-1] [--method robust|thesis]
// Times loading, one evaluation and N steps on the user's own scene, by default and with
// --threads 1 --no-cull (and optionally --threads 1 with culling), and prints a small table
// (sim/run/bench.h). It replaces nothing in tests/bench/ (the Google Benchmark microbenchmarks).
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/run/bench.h"
#include "sim/scene/scene_spec.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/parallel.h"

namespace jointsynth::tools {

int BenchMain(int argc, char** argv) {
  CLI::App app{"Time a scene on this machine: loading (voxelising, the contact model), one V0-solved "
               "evaluation at the initial pose, and N steps of the path from the scene's `from` at its `by`; "
               "by default and with --threads 1 --no-cull. Prints a table (or, with --json, one JSON object); "
               "progress on stderr; writes nothing.",
               "jointsynth bench"};
  std::string scene_file, data_dir;
  int steps = -1, threads = DefaultThreadCount();
  bool with_threads_1 = false;
  app.add_option("SCENE", scene_file, "scene file (TOML)")->required();
  app.add_option("--steps", steps, "steps of the path to time (from the scene's `from`, at its `by`); -1: all")
      ->default_val(-1)->check(Checked(CountRule(kMaxCountOption, true, "steps")));
  app.add_option("--threads", threads, "worker threads of the default configuration")
      ->default_val(threads)->check(Checked(ThreadsRule()));
  app.add_flag("--with-threads-1", with_threads_1,
               "also time --threads 1 with culling (the thread speed-up on the same run)");
  app.add_option("--data", data_dir, "what ${JOINTSYNTH_DATA} expands to in the scene's paths");
  std::string method;
  app.add_option("--method", method,
                 "robust or thesis: time the scene with this method instead of its own (its defaults applied, "
                 "as `jointsynth compare` runs it)")
      ->check(CLI::IsMember({"robust", "thesis"}));
  bool json = false;
  app.add_flag("--json", json, "the figures as one JSON object on stdout instead of the table (progress stays on stderr)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  BenchOptions options;
  options.steps = steps;
  if (!data_dir.empty()) options.load.data_dir = data_dir;
  if (method == "robust") options.load.method = Method::kRobust;
  if (method == "thesis") options.load.method = Method::kThesis;
  options.configs.push_back({"default", threads, true});
  if (with_threads_1) options.configs.push_back({"--threads 1", 1, true});
  options.configs.push_back({"--threads 1 --no-cull", 1, false});
  options.on_config = [](const BenchConfig& config, size_t index, size_t total) {
    Note("timing %zu of %zu: %s (%d threads)", index + 1, total, config.label.c_str(), config.threads);
  };
  Expected<std::vector<BenchCase>> cases = RunBench(scene_file, options);
  if (!cases.ok()) return ReportError(cases.error());
  std::fputs((json ? BenchJson(*cases, scene_file) : FormatBenchTable(*cases, scene_file)).c_str(), stdout);
  return kExitOk;
}

}  // namespace jointsynth::tools
