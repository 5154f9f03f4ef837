#pragma once
// A range-of-motion folder's index.html (`jointsynth rom`, sim/rom/rom_files.h writes the data), in
// page order:
//  - the title and the map in one line (scene, method, the two grid DOFs with their anatomical names
//    where they have them, the side);
//  - "How much to trust this" (RomTrustItems): the nodes done and feasible, how the nodes' searches
//    ended, and whether the region reaches the grid's edge (then the grid cuts it off and its
//    extent is only a lower bound);
//  - the region: the best node, the threshold, the extent per axis, the boundary's size;
//  - the heat maps (f, feasibility, the coupled motion in the joint coordinates) as rom_files.h
//    writes them;
//  - the boundary nodes in order around the region, in the joint coordinates (docs/coordinates.md).
// Shares its style and pieces with the run and in-vivo pages (sim/run/report_html.h).

#include <filesystem>
#include <string>
#include <vector>

#include "sim/rom/rom_files.h"
#include "sim/rom/rom_map.h"
#include "sim/run/report_html.h"
#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth {

/// The trust panel's rows (header). `region`: nullptr while the map is incomplete.
std::vector<TrustItem> RomTrustItems(const RomGrid& grid, const std::vector<RomNode>& nodes, const RomRegion* region);

/// The axes along which the region's inside nodes reach the first or last grid value: bit 0 for axis
/// 0, bit 1 for axis 1 (0: the region lies inside the grid). Pre: region.inside has grid.nodes() entries.
int RomRegionAtGridEdge(const RomGrid& grid, const RomRegion& region);

/// index.html's text; `present(rel)` says which of the folder's files were written.
std::string RomIndexHtml(const Scene& scene, const RomGrid& grid, const std::vector<RomNode>& nodes,
                         const RomRegion* region, const RomInfo& info, const Present& present);

/// Writes dir/index.html (atomically), linking the files of dir that exist; call it last.
Expected<bool> WriteRomIndexHtml(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                                 const std::vector<RomNode>& nodes, const RomRegion* region, const RomInfo& info);

}  // namespace jointsynth
