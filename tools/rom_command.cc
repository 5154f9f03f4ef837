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
  int feasible = 0;
  long evaluations = 0;
  double node_seconds = 0;
  for (const RomNode& n : nodes) {
    feasible += n.record.measures.feasible;
    evaluations += n.record.evaluations;
    node_seconds += n.record.seconds;
  }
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

}  // namespace

int RomMain(int argc, char** argv) {
  CLI::App app{
      "Range-of-motion map: step two DOFs on a grid and optimise the other free DOFs at every node with\n"
      "the scene's method (y solved for V0). Sweep: the node nearest the scanned pose first, then its row\n"
      "along the first --grid DOF, then every column along the second, each node warm-started (tracked)\n"
      "from its neighbour one step closer to the scanned pose. Writes rom.csv (one row per node), rom.json\n"
      "(grid, timings, the feasible region at --threshold), f/feasible/dofs heat maps (PNG, SVG), index.html and\n"
      "boundary/boundary.pvd (the bodies at the region's boundary nodes, for ParaView).",
      "jointsynth rom"};
  std::string scene_file, out_dir, data_dir;
  std::vector<std::string> grid_args;
  bool resume = false, force = false, no_cull = false, quiet = false, no_boundary = false, json = false;
  int threads = DefaultThreadCount(), max_nodes = -1;
  double threshold = 0.5;
  app.add_option("SCENE", scene_file, "scene file (TOML)")->required();
  app.add_option("--grid", grid_args, "DOF=FROM:TO:BY in mm or degrees, exactly twice (e.g. --grid yaw=-10:10:1 "
                                      "--grid roll=-5:5:1)")
      ->required()->expected(1)->take_all();
  app.add_option("--out", out_dir, "folder for rom.csv, rom.json, heat maps, boundary/")->required();
  app.add_option("--threshold", threshold, "the region: feasible nodes with f >= THRESHOLD * the best f")
      ->default_val(threshold)->check(CLI::Range(1e-6, 1.0));
  app.add_flag("--resume", resume, "continue an interrupted map in --out from its last finished node");
  app.add_flag("--force", force, "replace an earlier map in --out");
  app.add_option("--threads", threads, "worker threads (results do not depend on it)")
      ->default_val(threads)->check(CLI::Range(1, 256));
  app.add_option("--max-nodes", max_nodes, "stop after this many new nodes (resumable); -1: all")->default_val(-1);
  app.add_flag("--no-cull", no_cull, "run the plain narrow phase without FCL brick culling");
  app.add_option("--data", data_dir, "what ${JOINTSYNTH_DATA} expands to in the scene's paths");
  app.add_flag("--no-boundary", no_boundary, "skip boundary/ (the .vtp series: a few MB per boundary node on real bones)");
  app.add_flag("--quiet", quiet, "no summary on stdout");
  app.add_flag("--json", json, "the summary as one JSON object on stdout (progress stays on stderr)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  if (grid_args.size() != 2)
    return ReportError(Error{"--grid", 0, "grid", "expected exactly two --grid options, got " +
                                                      std::to_string(grid_args.size())});
  Expected<RomAxis> a0 = ParseRomAxis(grid_args[0]);
  if (!a0.ok()) return ReportError(a0.error());
  Expected<RomAxis> a1 = ParseRomAxis(grid_args[1]);
  if (!a1.ok()) return ReportError(a1.error());
  Expected<RomGrid> grid = MakeRomGrid(std::move(a0).value(), std::move(a1).value());
  if (!grid.ok()) return ReportError(grid.error());

  const auto t0 = std::chrono::steady_clock::now();
  SceneLoadOptions load;
  if (!data_dir.empty()) load.data_dir = data_dir;
  Expected<Scene> scene = LoadScene(scene_file, load);
  if (!scene.ok()) return ReportError(scene.error());

  const std::filesystem::path dir(out_dir);
  std::vector<RomNode> done;
  if (resume) {
    Expected<std::vector<RomNode>> earlier = ReadRomForResume(dir, *scene, *grid);
    if (!earlier.ok()) return ReportError(earlier.error());
    done = std::move(earlier).value();
    Note("resuming %s after %zu finished nodes", dir.c_str(), done.size());
  } else if (std::filesystem::exists(dir / "state.txt") && !force) {
    return ReportError(Error{(dir / "state.txt").string(), 0, "",
                             "an earlier map is there; pass --resume to continue it or --force to replace it"});
  } else if (force) {
    // The earlier map's outputs that this one writes only at its end: none of them may outlive it.
    std::error_code ec;
    std::filesystem::remove_all(dir / "boundary", ec);
    for (const char* name : {"f.png", "f.svg", "feasible.png", "feasible.svg", "dofs.png", "dofs.svg", "index.html"})
      std::filesystem::remove(dir / name, ec);
  }

  const ContactModel model(*scene, threads);
  RomInfo info;
  info.version = JOINTSYNTH_VERSION;
  info.threads = threads;
  info.threshold = threshold;
  ProgressBar progress("rom");
  std::optional<Error> write_error;
  RomOptions options;
  options.threads = threads;
  options.evaluator.cull = !no_cull;
  options.max_new_nodes = max_nodes;
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  options.on_node = [&](const std::vector<RomNode>& nodes, size_t total) {
    std::vector<double> node_seconds;
    for (const RomNode& n : nodes) node_seconds.push_back(n.record.seconds);
    progress.Update(nodes.size(), total, RomProgressText(*scene, *grid, nodes.back()),
                    RemainingSecondsEstimate(node_seconds, total));
    info.complete = false;  // the region and the plots are written once, at the end
    info.total_seconds = seconds();
    if (!write_error) {
      Expected<bool> ok = WriteRomFolder(dir, *scene, *grid, nodes, nullptr, info);
      if (!ok.ok()) write_error = ok.error();
    }
  };
  InstallStopSignals();  // Ctrl-C / SIGTERM: stop after the node in progress is written
  options.stop_requested = [] { return StopSignal() != 0; };
  const std::vector<RomNode> nodes = RunRomMap(model, *grid, options, std::move(done));
  progress.Finish();
  if (write_error) return ReportError(*write_error);
  if (StopSignal() && static_cast<int>(nodes.size()) < grid->nodes())
    return ExitForStop("jointsynth rom " + scene_file + " --grid " + grid_args[0] + " --grid " + grid_args[1] +
                       " --out " + out_dir + " --resume");
  info.complete = static_cast<int>(nodes.size()) == grid->nodes();
  std::optional<RomRegion> region;
  int boundary_written = 0;
  if (info.complete) {
    region = FindRomRegion(*grid, nodes, threshold);
    const auto o0 = std::chrono::steady_clock::now();
    if (Expected<bool> ok = WriteRomPlots(dir, *scene, *grid, nodes, *region); !ok.ok()) return ReportError(ok.error());
    if (!no_boundary) {
      Expected<int> vtp = WriteRomBoundaryVtp(dir, *scene, *grid, nodes, *region);
      if (!vtp.ok()) return ReportError(vtp.error());
      boundary_written = *vtp;
    }
    info.outputs_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - o0).count();
  }
  info.total_seconds = seconds();
  if (Expected<bool> ok = WriteRomFolder(dir, *scene, *grid, nodes, region ? &*region : nullptr, info); !ok.ok())
    return ReportError(ok.error());
  if (Expected<bool> ok = WriteRomIndexHtml(dir, *scene, *grid, nodes, region ? &*region : nullptr, info); !ok.ok())
    return ReportError(ok.error());

  if (json) {
    PrintRomSummaryJson(*grid, nodes, region ? &*region : nullptr, info, dir);
  } else if (!quiet) {
    int feasible = 0;
    long evaluations = 0;
    double node_seconds = 0;
    for (const RomNode& n : nodes) {
      feasible += n.record.measures.feasible;
      evaluations += n.record.evaluations;
      node_seconds += n.record.seconds;
    }
    std::printf("rom: %zu of %d nodes (%d feasible), %ld evaluations, %.2f s in nodes, %.2f s in all -> %s\n",
                nodes.size(), grid->nodes(), feasible, evaluations, node_seconds, info.total_seconds, dir.c_str());
    if (region && region->any_feasible) {
      std::printf("region (f >= %g x best f = %s): %d nodes, %zu on the boundary (%d exported);", threshold,
                  FormatShort(region->best_f, 4).c_str(), region->inside_count, region->boundary.size(), boundary_written);
      for (int a = 0; a < 2; ++a) {
        const RomAxis& ax = grid->axes[a];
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
  return kExitOk;
}

}  // namespace jointsynth::tools
