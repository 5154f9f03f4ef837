// jointsynth export RUN_DIR --format vtp|stl|ply|opensim [--out DIR] [--ascii]
// Writes both bodies' display surfaces (on the body's boundary, sim/run/body_surfaces.h; welded, no
// degenerate triangles) at every feasible step of a run, placed in world mm, with the contact patch
// per vertex: the point array `contact` (VTP), RGB colours and `quality` (PLY); STL has no
// per-vertex data. VTP output adds path.pvd, a ParaView time series over the stepped value
// (sim/run/vtk_export.h). `opensim` writes an OpenSim 4 model whose CustomJoint carries the path
// (sim/run/opensim_export.h, docs/opensim.md). An existing output folder needs --force.
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "sim/run/body_surfaces.h"
#include "sim/run/opensim_export.h"
#include "sim/run/run_files.h"
#include "sim/run/transforms_csv.h"
#include "sim/run/vtk_export.h"
#include "sim/search/contact_evaluator.h"
#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/format.h"
#include "voxel/geometry/mesh_clean.h"
#include "voxel/geometry/surface_io.h"

namespace jointsynth::tools {
namespace {

// --format opensim: the run's exact steps (state.txt, checked against scene.toml) as an OpenSim model.
int ExportOpenSim(const Scene& scene, const std::filesystem::path& run, const std::filesystem::path& out,
                  const OpenSimExportOptions& options) {
  Expected<std::vector<StepRecord>> steps = ReadRunForResume(run, scene);
  if (!steps.ok()) return ReportError(steps.error());
  Expected<std::vector<std::filesystem::path>> files = WriteOpenSimExport(out, scene, *steps, options);
  if (!files.ok()) return ReportError(files.error());
  std::printf("%s\n", files->front().c_str());
  Note("%zu files in %s\n", files->size(), out.c_str());
  return kExitOk;
}

}  // namespace

int ExportMain(int argc, char** argv) {
  CLI::App app{"Export a run's per-step surfaces (both bodies in world mm, contact patch as point data) for\n"
               "ParaView and other tools.",
               "jointsynth export"};
  std::string run_dir, out_dir, format = "vtp";
  bool ascii = false, force = false;
  app.add_option("RUN_DIR", run_dir, "run folder (transforms.csv, scene.toml)")->required();
  app.add_option("--format", format, "vtp (with path.pvd), stl, ply, or opensim (an OpenSim 4 model: docs/opensim.md)")
      ->default_val(format)->check(CLI::IsMember({"vtp", "stl", "ply", "opensim"}));
  app.add_option("--out", out_dir, "output folder (default: RUN_DIR/export, or RUN_DIR/opensim)");
  app.add_flag("--ascii", ascii, "VTP: ASCII data arrays instead of raw binary");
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
  if (format == "opensim") return ExportOpenSim(*scene, run, out, opensim);

  const BodySurfaces surfaces(scene->fixed, scene->moving, ThesisAreaOptions(scene->spec),
                              scene->spec.motion.area_over == AreaOver::kMoving);
  // Clean meshes for other tools: one point per position, no zero-area triangle.
  const CleanedMesh clean[2] = {CleanMesh(surfaces.fixed_G()), CleanMesh(surfaces.moving_G())};
  const int measured = surfaces.measure_moving() ? 1 : 0;
  ContactAreaScratch scratch;
  std::vector<PvdDataSet> datasets;
  ProgressBar progress("export");
  int64_t files = 0, patch_vertices = 0;
  for (size_t k = 0; k < steps->size(); ++k) {
    const StepTransform& s = (*steps)[k];
    const std::vector<float> patch = clean[measured].MapScalar(surfaces.PatchScalar(s.motion_W, scratch));
    for (float v : patch) patch_vertices += v != 0;
    const std::vector<float> none;
    struct Part {
      const char* prefix;
      const std::string& name;
      const TriangleMesh& mesh;
      Eigen::Isometry3d X_WB;
      const std::vector<float>& contact;
    };
    const Part parts[2] = {
        {"fixed", scene->fixed.name(), clean[0].mesh, surfaces.X_WFixed(), measured == 0 ? patch : none},
        {"moving", scene->moving.name(), clean[1].mesh, surfaces.X_WMoving(s.motion_W), measured == 1 ? patch : none}};
    // ParaView's time: the step as the scene writes it (−7.5, not −7.499999999999999).
    const double timestep = RoundToDecimals(s.step, scene->spec.motion.StepDecimals());
    for (int p = 0; p < 2; ++p) {
      char name[64];
      std::snprintf(name, sizeof name, "%s_%04zu.%s", parts[p].prefix, k, format.c_str());
      const fs::path file = out / name;
      if (format == "vtp") {
        Expected<VtpResult> r = WriteVtp(file, {&parts[p].mesh, parts[p].X_WB, parts[p].contact},
                                         ascii ? VtpEncoding::kAscii : VtpEncoding::kBinaryAppended);
        if (!r.ok()) return ReportError(r.error());
        datasets.push_back({timestep, p, parts[p].name, name});
      } else {
        TriangleMesh world = parts[p].mesh;
        for (Eigen::Vector3d& v : world.vertices) v = parts[p].X_WB * v;
        world.vertex_scalar = parts[p].contact;
        if (world.vertex_scalar.empty()) world.vertex_scalar.assign(world.vertices.size(), 0.0f);
        Expected<SurfaceWriteInfo> r = format == "stl" ? WriteStl(file.string(), world) : WritePly(file.string(), world);
        if (!r.ok()) return ReportError(r.error());
      }
      ++files;
    }
    progress.Update(k + 1, steps->size(), "");
  }
  progress.Finish();
  if (format == "vtp") {
    Expected<fs::path> pvd = WritePvd(out / "path.pvd", datasets);
    if (!pvd.ok()) return ReportError(pvd.error());
    std::printf("%s\n", pvd->c_str());
  }
  Note("%lld files for %zu steps in %s (%lld contact vertices in all)\n",
               static_cast<long long>(files), steps->size(), out.c_str(), static_cast<long long>(patch_vertices));
  return kExitOk;
}

}  // namespace jointsynth::tools
