#pragma once
// The files of a range-of-motion folder (`jointsynth rom`, sim/rom/rom_map.h):
//  - rom.csv: one row per node in grid order (axis 0's index i outer, axis 1's j inner). Header
//      i,j,grid_<axis0>_<unit>,grid_<axis1>_<unit>,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,volume_mm3,
//      D_mm,area_mm2,f,feasible,inside,iterations,evaluations,stop_reason,decision,seconds,sweep,
//      dorsi_plantar_deg,inversion_eversion_deg,internal_external_deg,medial_lateral_mm,
//      anterior_posterior_mm,superior_inferior_mm
//    the grid values (as RomAxis::FileValue prints them; "grid_" keeps the names apart from the pose
//    columns of the same DOFs), pose columns relative to the scene's placement, in the motion frame
//    (the grid DOFs at their node values, printed as the grid columns); an infeasible node has empty
//    pose, measure and joint-coordinate fields and feasible = 0; `inside` is 1 for a node of the
//    feasible region (empty until the map is complete); `sweep` is the node's position in the sweep
//    order (0 = the first node); the last six are the pose in the joint coordinate system
//    (sim/scene/joint_coordinates.h). Nothing reads rom.csv back (--resume reads state.txt), so a
//    folder written with the earlier names (<axis>_<unit>) resumes and is rewritten with these.
//  - rom.json: the grid, the sweep rule, totals and timings, the free DOFs, and (when complete) the
//    feasible region at the stated threshold: the best node, f_threshold, the extent per axis, the
//    boundary nodes in order around the region.
//  - state.txt: the grid line and every finished node's record as exact hexadecimal floats (the
//    run-folder format, sim/run/run_files.h), in sweep order, so that --resume continues bit for bit;
//    scene.toml: the resolved scene (--resume checks it is unchanged).
//  - when complete: f.png/svg and feasible.png/svg (heat maps over the grid, the scanned pose
//    marked), dofs.png/svg (one heat map per other DOF: the coupled motion), and boundary/ (unless
//    --no-boundary: the fixed body once and the moving body at each boundary node as .vtp,
//    boundary.pvd a time series around the boundary; a few MB per node on real bones).
// Every file is written atomically.

#include <filesystem>
#include <string>
#include <vector>

#include "sim/rom/rom_map.h"
#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct RomInfo {
  std::string version;
  int threads = 1;
  bool complete = false;
  double threshold = 0.5;      // the region's fraction of the best f
  double total_seconds = 0;    // wall time of this invocation
  double outputs_seconds = 0;  // plots and boundary export (complete maps)
};

/// The progress text of a finished node, rounded for people: "yaw=2 deg roll=-1 deg  f=352.7 mm  DF 0.3
/// INV 1.9 IR -0.4 deg" (the grid values as rom.csv prints them), or "... infeasible".
std::string RomProgressText(const Scene& scene, const RomGrid& grid, const RomNode& node);

std::string RomCsv(const Scene& scene, const RomGrid& grid, const std::vector<RomNode>& nodes,
                   const RomRegion* region);
std::string RomJson(const Scene& scene, const RomGrid& grid, const std::vector<RomNode>& nodes,
                    const RomRegion* region, const RomInfo& info);

/// "# grid <axis0> <axis1>" and StateText of the nodes' records (sweep order).
std::string RomStateText(const RomGrid& grid, const std::vector<RomNode>& nodes);
/// Reads RomStateText back for `grid` (its grid line must match; the records are assigned the plan's
/// nodes in order). Errors name the file and line.
Expected<std::vector<RomNode>> ParseRomStateText(const std::string& text, const RomGrid& grid,
                                                 const PoseVector& initial, const std::filesystem::path& file);

/// Writes rom.csv, rom.json, state.txt and scene.toml (region: nullptr while incomplete).
Expected<bool> WriteRomFolder(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                              const std::vector<RomNode>& nodes, const RomRegion* region, const RomInfo& info);

/// The heat maps (f, feasibility, the other DOFs) as PNG and SVG into dir.
Expected<bool> WriteRomPlots(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                             const std::vector<RomNode>& nodes, const RomRegion& region);

/// dir/boundary/: fixed.vtp (once), moving_NNNN.vtp per boundary node (with the contact patch when
/// the scene measures the area over the moving body), boundary.pvd (timestep = the node's position
/// along the boundary, both bodies at every step). Returns the number of boundary nodes written.
Expected<int> WriteRomBoundaryVtp(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                                  const std::vector<RomNode>& nodes, const RomRegion& region);

/// For --resume: dir/scene.toml must equal the scene's resolved text, dir/state.txt's grid the grid.
Expected<std::vector<RomNode>> ReadRomForResume(const std::filesystem::path& dir, const Scene& scene,
                                                const RomGrid& grid);

}  // namespace jointsynth
