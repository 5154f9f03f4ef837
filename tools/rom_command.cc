// jointsynth rom SCENE --grid DOF=FROM:TO:BY --grid DOF=FROM:TO:BY --out DIR
// A range-of-motion map (sim/rom/rom_map.h): two DOFs stepped on a grid, the other free
// DOFs optimised at every node with the scene's method; writes rom.csv, rom.json, heat maps and the
// boundary's .vtp series (sim/rom/rom_files.h).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sim/rom/rom_files.h"
#include "sim/rom/rom_page.h"
#include "sim/rom/rom_run.h"
#include "sim/run/run_files.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/parallel.h"

namespace jointsynth::tools {

namespace {

// --json: the summary as one object (the counts, completeness, the region with its extent in file
// units, and the files a script opens next).
void PrintRomSummaryJson(const RomGrid& grid, const std::vector<RomNode>& nodes, const RomRegion* region,
                         const RomInfo& info, const std::filesystem::path& dir) {
  const auto [feasible, evaluations, node_seconds] = SumRomNodes(nodes);
  nlohmann::ordered_json j;
  j["command"] = "rom";
  j["out_dir"] = dir.string();
  j["complete"] = info.complete;
  j["nodes"] = nodes.size();
  j["nodes_planned"] = grid.nodes();
  j["feasible_nodes"] = feasible;
  j["evaluations"] = evaluations;
  j["seconds_in_nodes"] = node_seconds;
  nlohmann::ordered_json r;  // null while incomplete
  if (region) {
    r["any_feasible"] = region->any_feasible;
    r["threshold"] = region->threshold;
    if (region->any_feasible) {
      r["best_f"] = region->best_f;
      r["inside_nodes"] = region->inside_count;
      r["boundary_nodes"] = region->boundary.size();
      for (int a = 0; a < 2; ++a) {
        const RomAxis& ax = grid.axes[a];
        r["extent"][std::string(DofName(ax.dof)) + "_" + std::string(DofUnit(ax.dof))] = {ax.FileUnit(region->min[a]),
                                                                                          ax.FileUnit(region->max[a])};
      }
    }
  }
  j["region"] = r;
  j["rom_csv"] = (dir / "rom.csv").string();
  j["rom_json"] = (dir / "rom.json").string();
  j["index_html"] = (dir / "index.html").string();
  std::printf("%s\n", j.dump().c_str());
}

// The summary on stdout: nodes, evaluations and times; the region's extent; how to go on.
void PrintRomSummary(const RomGrid& grid, const std::vector<RomNode>& nodes, const std::optional<RomRegion>& region,
                     const RomInfo& info, double threshold, int boundary_written, const std::filesystem::path& dir) {
  int feasible = 0;
  long evaluations = 0;
  double node_seconds = 0;
  for (const RomNode& n : nodes) {
    feasible += n.record.measures.feasible;
    evaluations += n.record.evaluations;
    node_seconds += n.record.seconds;
  }
  std::printf("rom: %zu of %d nodes (%d feasible), %ld evaluations, %.2f s in nodes, %.2f s in all -> %s\n",
              nodes.size(), grid.nodes(), feasible, evaluations, node_seconds, info.total_seconds, dir.c_str());
  if (region && region->any_feasible) {
    std::printf("region (f >= %g x best f = %s): %d nodes, %zu on the boundary (%d exported);", threshold,
                FormatShort(region->best_f, 4).c_str(), region->inside_count, region->boundary.size(), boundary_written);
    for (int a = 0; a < 2; ++a) {
      const RomAxis& ax = grid.axes[a];
      std::printf(" %s %s..%s %s", std::string(DofName(ax.dof)).c_str(),
                  FormatDouble(ax.FileUnit(region->min[a])).c_str(),
                  FormatDouble(ax.FileUnit(region->max[a])).c_str(), std::string(DofUnit(ax.dof)).c_str());
    }
    std::printf("\n");
  } else if (region) {
    std::printf("region: no feasible node\n");
  }
  if (!info.complete) std::printf("incomplete: continue with --resume\n");
}

struct RomArgs {
  std::string scene_file, out_dir, data_dir;
  RomGrid grid;
  std::vector<std::string> grid_text;  // the two --grid values as given (for the resume hint)
  bool resume = false, force = false, no_cull = false, quiet = false, no_boundary = false, json = false;
  int threads = DefaultThreadCount(), max_nodes = -1;
  double threshold = 0.5;
};

// Parses the command line and the grid; nullopt and *exit_code set when the command ends here.
std::optional<RomArgs> ParseRomArgs(int argc, char** argv, int* exit_code) {
  CLI::App app{
      "Range-of-motion map: step two DOFs on a grid and optimise the other free DOFs at every node with\n"
      "the scene's method (y solved for V0). Sweep: the node nearest the scanned pose first, then its row\n"
      "along the first --grid DOF, then every column along the second, each node warm-started (tracked)\n"
      "from its neighbour one step closer to the scanned pose. Writes rom.csv (one row per node), rom.json\n"
      "(grid, timings, the feasible region at --threshold), f/feasible/dofs heat maps (PNG, SVG), index.html and\n"
      "boundary/boundary.pvd (the bodies at the region's boundary nodes, for ParaView).",
      "jointsynth rom"};
  RomArgs a;
  auto& [scene_file, out_dir, data_dir, grid, grid_args, resume, force, no_cull, quiet, no_boundary, json, threads,
         max_nodes, threshold] = a;
  app.add_option("SCENE", scene_file, "scene file (TOML)")->required();
  app.add_option("--grid", grid_args, "DOF=FROM:TO:BY in mm or degrees, exactly twice (e.g. --grid yaw=-10:10:1 "
                                      "--grid roll=-5:5:1); at most " + std::to_string(kMaxRomNodes) +
                                      " nodes in all")
      ->required()->expected(1)->take_all();
  app.add_option("--out", out_dir, "folder for rom.csv, rom.json, heat maps, boundary/")->required();
  app.add_option("--threshold", threshold, "the region: feasible nodes with f >= THRESHOLD * the best f")
      ->default_val(threshold)->check(Checked(RealRule(1e-6, 1.0, "a fraction of the best f")));
  app.add_flag("--resume", resume, "continue an interrupted map in --out from its last finished node");
  app.add_flag("--force", force, "replace an earlier map in --out");
  app.add_option("--threads", threads, "worker threads (results do not depend on it)")
      ->default_val(threads)->check(Checked(ThreadsRule()));
  app.add_option("--max-nodes", max_nodes, "stop after this many new nodes (resumable); -1: all")
      ->default_val(-1)->check(Checked(CountRule(kMaxCountOption, true, "nodes")));
  app.add_flag("--no-cull", no_cull, "run the plain narrow phase without FCL brick culling");
  app.add_option("--data", data_dir, "what ${JOINTSYNTH_DATA} expands to in the scene's paths");
  app.add_flag("--no-boundary", no_boundary, "skip boundary/ (the compressed .vtp series: on Norm_01's bones about 0.85 MB per boundary node, "
                "and 0.94 MB for the fixed body once)");
  app.add_flag("--quiet", quiet, "no summary on stdout");
  app.add_flag("--json", json, "the summary as one JSON object on stdout (progress stays on stderr)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    *exit_code = ExitForParse(app, e);
    return std::nullopt;
  }
  const auto fail = [&](const Error& e) {
    *exit_code = ReportError(e);
    return std::nullopt;
  };
  if (grid_args.size() != 2)
    return fail(Error{"--grid", 0, "grid", "expected exactly two --grid options, got " + std::to_string(grid_args.size())});
  Expected<RomAxis> a0 = ParseRomAxis(grid_args[0]);
  if (!a0.ok()) return fail(a0.error());
  Expected<RomAxis> a1 = ParseRomAxis(grid_args[1]);
  if (!a1.ok()) return fail(a1.error());
  Expected<RomGrid> made = MakeRomGrid(std::move(a0).value(), std::move(a1).value());
  if (!made.ok()) return fail(made.error());
  grid = std::move(made).value();
  return a;
}

}  // namespace

int RomMain(int argc, char** argv) {
  int exit_code = kExitOk;
  const std::optional<RomArgs> args = ParseRomArgs(argc, argv, &exit_code);
  if (!args) return exit_code;
  const auto& [scene_file, out_dir, data_dir, grid_value, grid_args, resume, force, no_cull, quiet, no_boundary, json,
               threads, max_nodes, threshold] = *args;
  const RomGrid* grid = &grid_value;
  const auto t0 = std::chrono::steady_clock::now();
  SceneLoadOptions load;
  if (!data_dir.empty()) load.data_dir = data_dir;
  Expected<Scene> scene = LoadScene(scene_file, load);
  if (!scene.ok()) return ReportError(scene.error());

  const std::filesystem::path dir(out_dir);
  RomRunOptions options;
  options.threads = threads;
  options.cull = !no_cull;
  options.max_new_nodes = max_nodes;
  options.threshold = threshold;
  options.out = dir;
  options.resume = resume;
  options.force = force;
  options.boundary = !no_boundary;
  options.start = t0;
  ProgressBar progress("rom");
  options.on_resume = [&](size_t finished) {
    Note("resuming %s after %zu finished nodes", dir.c_str(), finished);
  };
  options.on_node = [&](const std::vector<RomNode>& nodes, size_t total) {
    std::vector<double> node_seconds;
    for (const RomNode& n : nodes) node_seconds.push_back(n.record.seconds);
    progress.Update(nodes.size(), total, RomProgressText(*scene, *grid, nodes.back()),
                    RemainingSecondsEstimate(node_seconds, total));
  };
  InstallStopSignals();  // Ctrl-C / SIGTERM: stop after the node in progress is written
  options.stop_requested = [] { return StopSignal() != 0; };
  Expected<RomRun> run = MapRangeOfMotion(*scene, *grid, options);
  progress.Finish();
  if (!run.ok()) return ReportError(run.error());
  if (run->stopped && StopSignal())
    return ExitForStop("jointsynth rom " + scene_file + " --grid " + grid_args[0] + " --grid " + grid_args[1] +
                       " --out " + out_dir + " --resume");
  const std::vector<RomNode>& nodes = run->nodes;
  const std::optional<RomRegion>& region = run->region;
  const RomInfo& info = run->info;
  const int boundary_written = run->boundary_written;

  // The page last: it links what was written (sim/rom/rom_page.h).
  if (Expected<bool> ok = WriteRomIndexHtml(dir, *scene, *grid, nodes, region ? &*region : nullptr, info); !ok.ok())
    return ReportError(ok.error());
  if (json) PrintRomSummaryJson(*grid, nodes, region ? &*region : nullptr, info, dir);
  else if (!quiet) PrintRomSummary(*grid, nodes, region, info, threshold, boundary_written, dir);
  return kExitOk;
}

}  // namespace jointsynth::tools
