// jointsynth voxelize MESH OUT [--voxel-mm h] [--scale s] [--mesh-frame lps|ras] [--threads N] [--force]
// Voxelises a closed surface mesh (voxel/geometry/mesh_io.h formats) on the world lattice of edge h
// (voxel/geometry/mesh_voxelize.h: a voxel is occupied when its centre is inside) and writes it as a label
// map (label 1, background 0) whose geometry puts every voxel where it lies in the mesh's
// coordinates, so that the label map sits over the mesh in a viewer.
//
// Frames: our images live in LPS (voxel/imaging/volume.h); the NIfTI writer converts to NIfTI's RAS on
// disk. --mesh-frame lps (the default) reads the mesh's coordinates as LPS, which is what 3D Slicer
// assumes for STL/OBJ/VTK files since Slicer 4.11 ("coordinate system: LPS" in Add Data); so the
// mesh and the label map overlay there with no options. --mesh-frame ras reads the mesh's
// coordinates as RAS (Slicer's choice when the mesh is loaded with "RAS", or an older Slicer's
// export): the label map is then placed at LPS = (−x, −y, z), i.e. its direction matrix is
// diag(−1, −1, 1). --scale multiplies the mesh coordinates first (e.g. 1000 for metres → mm).
// Exit codes: 0 ok, 1 bad input, 2 usage.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/support/parallel.h"
#include "voxel/support/format.h"
#include "voxel/geometry/mesh_io.h"
#include "voxel/geometry/mesh_voxelize.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth::tools {

int VoxelizeMain(int argc, char** argv) {
  CLI::App app{"Voxelise a closed surface mesh (.stl .obj .ply .vtk .vtp) into a label map (label 1) that\n"
               "overlays the mesh: voxel centres on the lattice h * integers of the mesh's (scaled)\n"
               "coordinates, which are read as LPS (3D Slicer's default for meshes) unless\n"
               "--mesh-frame ras. A voxel is occupied when its centre is inside the mesh.",
               "jointsynth voxelize"};
  std::string mesh_path, out, mesh_frame = "lps";
  double voxel_mm = 0, scale = 1.0;
  int threads = DefaultThreadCount();
  bool force = false;
  app.add_option("MESH", mesh_path, "closed surface mesh (.stl, .obj, .ply, .vtk, .vtp)")->required();
  app.add_option("OUT", out, "output label map (.nii, .nii.gz, .nrrd, .mha)")->required();
  app.add_option("--voxel-mm", voxel_mm, "voxel edge h in mm (after --scale)")->required()
      ->check(Checked(RealRule(0, 1e3, "mm", true)));
  app.add_option("--scale", scale, "multiply the mesh's coordinates by this first (default 1)")
      ->check(Checked(RealRule(0, 1e6, "", true)));
  app.add_option("--mesh-frame", mesh_frame, "the frame of the mesh's coordinates: lps (default) or ras")
      ->check(CLI::IsMember({"lps", "ras"}));
  app.add_option("--threads", threads, "worker threads (default: all cores); the result does not depend on it")->default_val(threads)->check(Checked(ThreadsRule()));
  app.add_flag("--force", force, "overwrite OUT if it exists");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  if (std::optional<Error> there = RefuseExistingOutput(out, force)) return ReportError(*there);
  Expected<TriangleMesh> mesh = ReadMesh(mesh_path);
  if (!mesh.ok()) return ReportError(mesh.error());
  Eigen::Matrix4d X_WF = Eigen::Matrix4d::Identity();
  X_WF.topLeftCorner<3, 3>() *= scale;
  const TriangleMesh mesh_W = TransformMesh(*mesh, X_WF);
  VoxelizeOptions options;
  options.mesh_name = mesh_path;
  options.num_threads = threads;
  Expected<VoxelGrid> grid = VoxelizeMesh(mesh_W, voxel_mm, options);
  if (!grid.ok()) return ReportError(grid.error());

  // Mesh coordinates (after scaling) → LPS world.
  Eigen::Matrix3d R_LM = Eigen::Matrix3d::Identity();
  if (mesh_frame == "ras") R_LM.diagonal() << -1.0, -1.0, 1.0;
  LabelImage image;
  image.geometry.dims = grid->dims();
  image.geometry.spacing_mm = Eigen::Vector3d::Constant(grid->voxel_mm());
  image.geometry.direction = R_LM * grid->X_WG().linear();
  image.geometry.origin_mm = R_LM * grid->X_WG().translation();
  image.data.assign(grid->occupancy().begin(), grid->occupancy().end());
  for (uint16_t& v : image.data) v = v != 0 ? 1 : 0;
  if (Expected<bool> w = WriteLabelImage(image, out); !w.ok()) return ReportError(w.error());

  const int64_t occupied = grid->CountOccupied();
  const double mesh_volume_mm3 = SignedVolume_mm3(mesh_W);
  const double voxel_volume_mm3 = grid->OccupiedVolume_mm3();
  std::printf("voxelize: %s -> %s: dims %d %d %d, h %g mm, %lld voxels, voxel volume %.1f mm3, mesh volume "
              "%.1f mm3 (%+.2f%%), frame %s\n",
              mesh_path.c_str(), out.c_str(), image.geometry.dims.x(), image.geometry.dims.y(),
              image.geometry.dims.z(), voxel_mm, static_cast<long long>(occupied), voxel_volume_mm3,
              mesh_volume_mm3, 100.0 * (voxel_volume_mm3 - mesh_volume_mm3) / std::abs(mesh_volume_mm3),
              mesh_frame.c_str());
  return kExitOk;
}

}  // namespace jointsynth::tools
