#include "sim/rom/rom_run.h"

#include <cmath>
#include <string>
#include <utility>

#include "voxel/support/format.h"

namespace jointsynth {

Expected<RomRun> MapRangeOfMotion(const Scene& scene, const RomGrid& grid, const RomRunOptions& options) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = options.start.value_or(Clock::now());
  const auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  if (!(options.threshold > 0 && options.threshold <= 1))
    return Error{"", 0, "threshold", "expected a fraction of the best f in (0, 1], got " + FormatDouble(options.threshold)};
  if (options.resume && !options.out)
    return Error{"", 0, "resume", "a map can be resumed only from its folder (give the folder)"};
  RomRun run;
  std::vector<RomNode> done;
  if (options.out) {
    const std::filesystem::path& dir = *options.out;
    if (options.resume) {
      Expected<std::vector<RomNode>> earlier = ReadRomForResume(dir, scene, grid);
      if (!earlier.ok()) return earlier.error();
      done = std::move(earlier).value();
      run.resumed_nodes = done.size();
      if (options.on_resume) options.on_resume(done.size());
    } else if (std::filesystem::exists(dir / "state.txt") && !options.force) {
      return Error{(dir / "state.txt").string(), 0, "",
                   "an earlier map is there; pass --resume to continue it or --force to replace it"};
    } else if (options.force) {
      // The earlier map's outputs that this one writes only at its end: none of them may outlive it.
      std::error_code ec;
      std::filesystem::remove_all(dir / "boundary", ec);
      for (const char* name : {"f.png", "f.svg", "feasible.png", "feasible.svg", "dofs.png", "dofs.svg"})
        std::filesystem::remove(dir / name, ec);
    }
  }

  const ContactModel model(scene, options.threads);
  RomInfo& info = run.info;
  info.version = JOINTSYNTH_VERSION;
  info.threads = options.threads;
  info.threshold = options.threshold;
  std::optional<Error> write_error;
  RomOptions map;
  map.threads = options.threads;
  map.evaluator.cull = options.cull;
  map.max_new_nodes = options.max_new_nodes;
  map.stop_requested = [&] {
    if (write_error) return true;  // every later node would fail to be saved too
    if (options.stop_requested && options.stop_requested()) run.stopped = true;
    return run.stopped;
  };
  map.on_node = [&](const std::vector<RomNode>& nodes, size_t total) {
    info.complete = false;  // the region and the plots are written once, at the end
    info.total_seconds = seconds();
    if (options.out) {
      Expected<bool> ok = WriteRomFolder(*options.out, scene, grid, nodes, nullptr, info);
      if (!ok.ok()) {
        write_error = ok.error();
        return;
      }
    }
    if (options.on_node) options.on_node(nodes, total);
  };
  run.nodes = RunRomMap(model, grid, map, std::move(done));
  if (write_error) return *write_error;
  info.complete = static_cast<int>(run.nodes.size()) == grid.nodes();
  if (info.complete) {
    run.region = FindRomRegion(grid, run.nodes, options.threshold);
    if (options.out) {
      const auto o0 = Clock::now();
      if (Expected<bool> ok = WriteRomPlots(*options.out, scene, grid, run.nodes, *run.region); !ok.ok())
        return ok.error();
      if (options.boundary) {
        Expected<int> vtp = WriteRomBoundaryVtp(*options.out, scene, grid, run.nodes, *run.region);
        if (!vtp.ok()) return vtp.error();
        run.boundary_written = *vtp;
      }
      info.outputs_seconds = std::chrono::duration<double>(Clock::now() - o0).count();
    }
  }
  info.total_seconds = seconds();
  if (options.out)
    if (Expected<bool> ok = WriteRomFolder(*options.out, scene, grid, run.nodes, run.region ? &*run.region : nullptr, info);
        !ok.ok())
      return ok.error();
  return run;
}

}  // namespace jointsynth
