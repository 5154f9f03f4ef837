#pragma once
// The files of a range-of-motion folder (`jointsynth rom`, sim/rom/rom_map.h):
//  - rom.csv: one row per node in grid order (axis 0's index i outer, axis 1's j inner); while a map
//    runs, each new node's row is appended as it finishes (after the rows in grid order of the nodes
//    before this invocation), and the rows are put back in grid order when it stops. Header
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
//    (sim/scene/joint_coordinates.h). --resume reads the state, not rom.csv, so a folder written
//    with the earlier names (<axis>_<unit>) resumes; a resumed map's appended rows use these names.
//  - rom.json: the grid, the sweep rule, totals and timings, the free DOFs, and (when complete) the
//    feasible region at the stated threshold: the best node, f_threshold, the extent per axis, the
//    boundary nodes in order around the region.
//  - state_nodes.txt: the journal, "# jointsynth rom nodes v1" and then every finished node's record
//    as exact hexadecimal floats (a run state's line, sim/run/run_files.h), in sweep order, one line
//    appended per node; state.txt, of constant size, says how many of its lines count and their
//    FNV-1a hash:
//        # jointsynth rom state v2
//        # grid <axis0> <axis1>
//        nodes <N>
//        journal fnv1a64 <16 hex digits of the first N lines' bytes>
//        # checksum fnv1a64 <16 hex digits of every byte before this line>
//    so that --resume continues bit for bit, and a journal line cut by a kill (after the N counted)
//    is dropped; scene.toml: the resolved scene (--resume checks it is unchanged). The whole state
//    of older maps (state.txt holding every record after its grid line) is still read.
//  - rom.json: written when the folder is started and when the map stops or completes (totals,
//    timings, the region), not per node; its size does not grow with the nodes.
// A map's I/O is linear in its nodes: per node a row, a journal line and the constant-size state.
//  - when complete: f.png/svg and feasible.png/svg (heat maps over the grid, the scanned pose
//    marked), dofs.png/svg (one heat map per other DOF: the coupled motion), and boundary/ (unless
//    --no-boundary: the fixed body once and the moving body at each boundary node as .vtp,
//    boundary.pvd a time series around the boundary; compressed, about 0.85 MB per boundary node
//    and 0.94 MB for the fixed body on Norm_01's bones).
// Every file is written atomically, except the two appended ones: an append that fails (a full
// disk) is cut back to the file's size before it, so neither holds a partial line.

#include <filesystem>
#include <string>
#include <vector>

#include "sim/rom/rom_map.h"
#include "sim/run/output_folder.h"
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

/// Where the journal stands: how many node lines it holds and the FNV-1a hash of their bytes.
struct RomJournal {
  size_t nodes = 0;
  uint64_t hash = 0xcbf29ce484222325ull;  // FNV-1a's offset basis: the hash of no bytes
};

/// The journal's text for `nodes` (sweep order) and its position.
std::string RomJournalText(const std::vector<RomNode>& nodes, RomJournal* journal);
/// state.txt for a journal position (file comment).
std::string RomStateText(const RomGrid& grid, const RomJournal& journal);
/// Reads state.txt and the journal back for `grid`: the state's checksum, its grid line (another grid
/// is refused, field "grid"), then the first N journal lines, which must hash as the state says; the
/// records are assigned the plan's nodes in order. Also reads an older map's whole state (journal
/// unused). Errors name the file and line.
Expected<std::vector<RomNode>> ParseRomState(const std::string& state, const std::string& journal,
                                             const RomGrid& grid, const PoseVector& initial,
                                             const std::filesystem::path& dir);

/// Writes scene.toml, state_nodes.txt, state.txt, rom.csv (grid order) and rom.json (region: nullptr
/// while incomplete), each atomically, and returns the journal's position for AppendRomNode.
Expected<RomJournal> WriteRomFolder(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                                    const std::vector<RomNode>& nodes, const RomRegion* region,
                                    const RomInfo& info);

/// After a node finishes: appends its row to rom.csv (`sweep` its position in the plan) and its line
/// to the journal, then writes state.txt counting it. I/O of a constant size per node. On a failed
/// write both appended files are cut back and the Error names the file.
Expected<bool> AppendRomNode(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid, const RomNode& node,
                             size_t sweep, RomJournal* journal);

/// The heat maps (f, feasibility, the other DOFs) as PNG and SVG into dir.
Expected<bool> WriteRomPlots(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                             const std::vector<RomNode>& nodes, const RomRegion& region);

/// dir/boundary/: fixed.vtp (once), moving_NNNN.vtp per boundary node (with the contact patch when
/// the scene measures the area over the moving body), boundary.pvd (timestep = the node's position
/// along the boundary, both bodies at every step). Returns the number of boundary nodes written.
Expected<int> WriteRomBoundaryVtp(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                                  const std::vector<RomNode>& nodes, const RomRegion& region);

/// The lifecycle rules of a map folder (sim/run/output_folder.h): marker state.txt, resumable; --force
/// removes the earlier map's heat maps and boundary/, written only when a map completes.
OutputFolderRules RomFolderRules();

/// For --resume: dir/scene.toml must equal the scene's resolved text, dir/state.txt's grid the grid.
Expected<std::vector<RomNode>> ReadRomForResume(const std::filesystem::path& dir, const Scene& scene,
                                                const RomGrid& grid);

/// The counts over a map's finished nodes, for rom.json's totals and `rom --json`.
struct RomTotals {
  int feasible = 0;
  long evaluations = 0;
  double node_seconds = 0;
};
RomTotals SumRomNodes(const std::vector<RomNode>& nodes);

}  // namespace jointsynth
