#include "sim/rom/rom_run.h"

#include <cmath>
#include <string>
#include <utility>

#include "sim/run/output_folder.h"
#include "sim/search/method.h"
#include "voxel/support/format.h"

namespace jointsynth {

Expected<RomRun> MapRangeOfMotion(const Scene& scene, const RomGrid& grid, const RomRunOptions& options) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = options.start.value_or(Clock::now());
  const auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  if (!(options.threshold > 0 && options.threshold <= 1))
    return Error{"", 0, "threshold", "expected a fraction of the best f in (0, 1], got " + FormatDouble(options.threshold)};
  // The map's heat maps and region are of f, which Hamilton's criterion and the contact area
  // maximise. The congruence criterion minimises the layer energy U instead and has no f: refused,
  // rather than mapped as f = 0 at every node.
  if (ResolveMethod(scene.spec).objective == Objective::kLayerEnergy)
    return Error{scene.spec.file, 0, "motion.criterion",
                 "\"congruence\" cannot be mapped: rom maps f (criterion \"hamilton\" or \"contact_area\"); "
                 "write a Hamilton scene with joint-scene --criterion hamilton"};
  if (options.resume && !options.out)
    return Error{"", 0, "resume", "a map can be resumed only from its folder (give the folder)"};
  RomRun run;
  std::vector<RomNode> done;
  if (options.out) {
    const std::filesystem::path& dir = *options.out;
    // The folder's path, an earlier map (refused unless resumed or forced), a killed run's temporaries
    // and, with force, the earlier map's heat maps and boundary/: sim/run/output_folder.h.
    if (Expected<bool> open = OpenOutputFolder(dir, RomFolderRules(), options.resume, options.force); !open.ok())
      return open.error();
    if (options.resume) {
      Expected<std::vector<RomNode>> earlier = ReadRomForResume(dir, scene, grid);
      if (!earlier.ok()) return earlier.error();
      done = std::move(earlier).value();
      run.resumed_nodes = done.size();
      if (options.on_resume) options.on_resume(done.size());
    }
  }

  const ContactModel model(scene, options.threads);
  RomInfo& info = run.info;
  info.version = JOINTSYNTH_VERSION;
  info.threads = options.threads;
  info.threshold = options.threshold;
  // The folder as this call starts (the resumed nodes), then a row, a journal line and the
  // constant-size state per node, and the whole folder again at the end: I/O linear in the nodes.
  info.complete = false;
  RomJournal journal;
  if (options.out) {
    Expected<RomJournal> written = WriteRomFolder(*options.out, scene, grid, done, nullptr, info);
    if (!written.ok()) return written.error();
    journal = *written;
  }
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
    if (options.out) {
      Expected<bool> ok = AppendRomNode(*options.out, scene, grid, nodes.back(), nodes.size() - 1, &journal);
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
    if (Expected<RomJournal> ok =
            WriteRomFolder(*options.out, scene, grid, run.nodes, run.region ? &*run.region : nullptr, info);
        !ok.ok())
      return ok.error();
  return run;
}

}  // namespace jointsynth
