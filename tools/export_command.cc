// jointsynth export RUN_DIR --format vtp|stl|ply|opensim [--out DIR] [--encoding zlib|raw|ascii]
// Writes both bodies' display surfaces at every feasible step of a run, placed in world mm, each
// with its own contact patch (sim/run/surface_export.h): VTP as a ParaView time series (path.pvd;
// the fixed body once, the moving body and the fixed body's patch per step, the step's path.csv
// values as field data; zlib-compressed binary by default, sim/run/vtk_export.h), STL and PLY per
// step with index.csv. `opensim` writes an OpenSim 4 model whose CustomJoint carries the path
// (sim/run/opensim_export.h, docs/opensim.md). An existing output folder needs --force.
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/run/opensim_export.h"
#include "sim/run/run_files.h"
#include "sim/run/surface_export.h"
#include "sim/run/transforms_csv.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/atomic_file.h"

namespace jointsynth::tools {
namespace {

// --format opensim: the run's exact steps (state.txt, checked against scene.toml) as an OpenSim model.
int ExportOpenSim(const Scene& scene, const std::filesystem::path& run, const std::filesystem::path& out,
                  const OpenSimExportOptions& options) {
  Expected<std::vector<StepRecord>> steps = ReadRunForResume(run, scene);
  if (!steps.ok()) return ReportError(steps.error());
  Expected<std::vector<std::filesystem::path>> files = WriteOpenSimExport(out, scene, *steps, options);
  if (!files.ok()) return ReportError(files.error());
  // The model is written in one go (each file whole); a signal during it ends the command after it.
  if (StopSignal()) return ExitForStopSaying("the OpenSim model is written in full: " + files->front().string());
  std::printf("%s\n", files->front().c_str());
  Note("%zu files in %s\n", files->size(), out.c_str());
  return kExitOk;
}

}  // namespace

int ExportMain(int argc, char** argv) {
  CLI::App app{"Export a run's per-step surfaces (both bodies in world mm, each with its contact patch) for\n"
               "ParaView and other tools.",
               "jointsynth export"};
  std::string run_dir, out_dir, format = "vtp", encoding = "zlib";
  bool ascii = false, force = false;
  app.add_option("RUN_DIR", run_dir, "run folder (transforms.csv, scene.toml)")->required();
  app.add_option("--format", format, "vtp (with path.pvd), stl, ply, or opensim (an OpenSim 4 model: docs/opensim.md)")
      ->default_val(format)->check(CLI::IsMember({"vtp", "stl", "ply", "opensim"}));
  app.add_option("--out", out_dir, "output folder (default: RUN_DIR/export, or RUN_DIR/opensim)");
  CLI::Option* encoding_option =
      app.add_option("--encoding", encoding, "VTP data arrays: zlib (compressed binary), raw (binary) or ascii")
          ->default_val(encoding)->check(CLI::IsMember({"zlib", "raw", "ascii"}));
  app.add_flag("--ascii", ascii, "VTP: ASCII data arrays (--encoding ascii)")->excludes(encoding_option);
  app.add_flag("--force", force, "replace the files of an existing output folder");
  OpenSimExportOptions opensim;
  app.add_option("--joint-name", opensim.joint_name, "opensim: the CustomJoint's name (and its coordinate's prefix)")
      ->default_val(opensim.joint_name);
  app.add_option("--density-kg-m3", opensim.density_kg_m3, "opensim: the bones' uniform density for mass and inertia, kg/m3")
      ->default_val(opensim.density_kg_m3)->check(Checked(RealRule(0, 1e5, "kg/m3", true)));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  namespace fs = std::filesystem;
  const fs::path run(run_dir);
  if (std::optional<Error> bad = CheckRunFolder(run)) return ReportError(*bad);  // the files as the run wrote them
  Expected<Scene> scene = LoadScene(run / "scene.toml");
  if (!scene.ok()) return ReportError(scene.error());
  Expected<std::vector<StepTransform>> steps = ReadTransformsCsv(run / "transforms.csv");
  if (!steps.ok()) return ReportError(steps.error());
  const fs::path out = !out_dir.empty() ? fs::path(out_dir) : run / (format == "opensim" ? "opensim" : "export");
  std::error_code ec;
  if (std::optional<Error> bad = CheckOutputPath(out)) return ReportError(*bad);
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec)) && !force)
    return ReportError(Error{out.string(), 0, "", "exists; pass --force to replace it"});
  if (Expected<bool> made = MakeOutputFolder(out); !made.ok()) return ReportError(made.error());
  InstallStopSignals();  // Ctrl-C / SIGTERM: stop after the frame being written
  if (format == "opensim") return ExportOpenSim(*scene, run, out, opensim);

  SurfaceExportOptions options;
  options.format = format == "vtp" ? SurfaceFormat::kVtp : format == "stl" ? SurfaceFormat::kStl : SurfaceFormat::kPly;
  options.encoding = ascii || encoding == "ascii" ? VtpEncoding::kAscii
                     : encoding == "raw"          ? VtpEncoding::kBinaryAppended
                                                  : VtpEncoding::kZlibAppended;
  ProgressBar progress("export");
  // A stop signal ends the export after the frame whose files are in place, without the series file.
  size_t frames_total = 0;
  options.on_frame = [&](size_t done, size_t total) {
    frames_total = total;
    progress.Update(done, total, "");
  };
  options.stop_requested = [] { return StopSignal() != 0; };
  Expected<SurfaceExport> written = ExportRunSurfaces(*scene, run, out, options);
  progress.Finish();
  if (!written.ok()) return ReportError(written.error());
  if (written->stopped)
    return ExitForStopSaying(std::to_string(written->frames) + " of " + std::to_string(frames_total) +
                             " frames are written in " + out.string() + ", not " +
                             (format == "vtp" ? "path.pvd" : "index.csv") + "; run it again: " +
                             CommandLineWithForce(argc, argv));
  if (StopSignal()) return ExitForStopSaying("the export is written in full: " + written->series.string());
  std::printf("%s\n", written->series.c_str());
  Note("%zu files for %zu steps in %s, %.1f MB in all (contact vertices in all steps: %s %lld, %s %lld)\n",
       written->files.size(), written->frames, out.c_str(), static_cast<double>(written->bytes) / 1e6,
       scene->fixed.name().c_str(), static_cast<long long>(written->patch_vertices[0]), scene->moving.name().c_str(),
       static_cast<long long>(written->patch_vertices[1]));
  return kExitOk;
}

}  // namespace jointsynth::tools
