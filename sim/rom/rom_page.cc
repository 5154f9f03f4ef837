#include "sim/rom/rom_page.h"

#include <cmath>
#include <map>
#include <sstream>

#include "sim/run/run_files.h"
#include "sim/run/run_report.h"
#include "sim/scene/joint_coordinates.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/format.h"
#include "voxel/support/xml_escape.h"

namespace jointsynth {
namespace {

std::string AxisName(const Scene& scene, const RomAxis& axis) {
  return SteppedDofLabel(axis.dof, scene.spec.R_WN(), scene.spec.anatomy);
}

std::string AxisRange(const RomAxis& axis) {
  return FormatDouble(axis.FileValue(0)) + " to " + FormatDouble(axis.FileValue(axis.values.size() - 1)) + " by " +
         FormatDouble(axis.FileUnit(axis.by)) + " " + std::string(DofUnit(axis.dof));
}

TrustItem NodesItem(const RomGrid& grid, const std::vector<RomNode>& nodes) {
  int feasible = 0;
  for (const RomNode& n : nodes) feasible += n.record.measures.feasible;
  const int done = static_cast<int>(nodes.size()), planned = grid.nodes();
  TrustItem item{Trust::kGood, "Nodes", std::to_string(done) + " of " + std::to_string(planned) + " nodes solved, " +
                                            std::to_string(feasible) + " of them feasible (the others reach no pose "
                                            "at the contact volume V0: blank on the maps)"};
  if (done < planned) {
    item.level = Trust::kCaution;
    item.detail += "; the map is incomplete (continue with --resume): no region, no maps";
  }
  if (feasible == 0) item.level = Trust::kPoor;
  item.detail += ".";
  return item;
}

TrustItem SearchItem(const std::vector<RomNode>& nodes) {
  std::map<std::string, int> ends;
  int feasible = 0;
  for (const RomNode& n : nodes) {
    if (!n.record.measures.feasible) continue;
    ++feasible;
    ++ends[std::string(StepStopName(n.record.stop_reason))];
  }
  TrustItem item{Trust::kGood, "How the nodes' searches ended", ""};
  const int converged = ends["converged"];
  if (feasible == 0) {
    item.level = Trust::kPoor;
    item.detail = "no feasible node.";
    return item;
  }
  item.detail = std::to_string(converged) + " of " + std::to_string(feasible) + " feasible nodes converged";
  for (const auto& [reason, count] : ends)
    if (reason != "converged" && count > 0)
      item.detail += "; " + std::to_string(count) + " ended <code>" + XmlEscape(reason) + "</code>";
  if (converged < feasible) {
    item.level = Trust::kCaution;
    item.detail += " (the pose is the best found there, not a verified optimum; rom.csv's stop_reason per node)";
  }
  item.detail += ".";
  return item;
}

TrustItem RegionItem(const RomGrid& grid, const RomRegion* region) {
  TrustItem item{Trust::kGood, "The region", ""};
  if (!region) {
    item.level = Trust::kCaution;
    item.detail = "not found yet: the map is incomplete.";
    return item;
  }
  if (!region->any_feasible) {
    item.level = Trust::kPoor;
    item.detail = "no feasible node, so no region.";
    return item;
  }
  item.detail = std::to_string(region->inside_count) + " nodes with f &ge; " + FormatShort(region->threshold, 3) +
                " &times; the best f, " + std::to_string(region->boundary.size()) + " of them on its boundary";
  const int edge = RomRegionAtGridEdge(grid, *region);
  if (edge) {
    item.level = Trust::kCaution;
    std::string axes;
    for (int a = 0; a < 2; ++a)
      if (edge & (1 << a)) axes += std::string(axes.empty() ? "" : " and ") + std::string(DofName(grid.axes[a].dof));
    item.detail += "; it reaches the grid's edge along " + axes +
                   ", so the grid cuts it off there and its extent along that axis is a lower bound (widen --grid)";
  } else {
    item.detail += "; it lies inside the grid on every side";
  }
  item.detail += ".";
  return item;
}

void HtmlRegion(std::ostream& h, const Scene& scene, const RomGrid& grid, const RomRegion& region) {
  h << "<h2>The feasible region</h2>\n";
  if (!region.any_feasible) {
    h << "<p>No feasible node.</p>\n";
    return;
  }
  const int bi = region.best_index / grid.n1(), bj = region.best_index % grid.n1();
  const char* unit = scene.spec.motion.criterion == Criterion::kHamilton ? " mm" : " mm&sup2;";
  h << "<table class=\"kv\">\n<tr><td>best f</td><td>" << FormatShort(region.best_f, 4) << unit << " at "
    << XmlEscape(std::string(DofName(grid.axes[0].dof))) << " " << FormatDouble(grid.axes[0].FileValue(bi)) << ", "
    << XmlEscape(std::string(DofName(grid.axes[1].dof))) << " " << FormatDouble(grid.axes[1].FileValue(bj))
    << "</td></tr>\n<tr><td>threshold</td><td>f &ge; " << FormatShort(region.f_threshold, 4) << unit << " ("
    << FormatShort(region.threshold, 3) << " &times; best)</td></tr>\n<tr><td>nodes inside</td><td>"
    << region.inside_count << " (" << region.boundary.size() << " on the boundary)</td></tr>\n";
  for (int a = 0; a < 2; ++a) {
    const RomAxis& ax = grid.axes[a];
    h << "<tr><td>extent, " << XmlEscape(AxisName(scene, ax)) << "</td><td>" << FormatDouble(ax.FileUnit(region.min[a]))
      << " &hellip; " << FormatDouble(ax.FileUnit(region.max[a])) << " " << DofUnit(ax.dof) << "</td></tr>\n";
  }
  h << "</table>\n";
}

void HtmlBoundaryTable(std::ostream& h, const Scene& scene, const RomGrid& grid, const std::vector<RomNode>& nodes,
                       const RomRegion& region, const Present& present) {
  if (region.boundary.empty()) return;
  const std::vector<const RomNode*> by = NodesByGridIndex(grid, nodes);
  const JointFrame joint = JointFrameOf(scene);
  h << "<h2>The boundary</h2>\n<p class=\"note\">The region's boundary nodes in order around it (rom.json "
       "&ldquo;region.boundary&rdquo;), the talus relative to the calcaneus in the joint coordinates "
       "(docs/coordinates.md; positive: dorsiflexion, inversion, internal rotation, medial, anterior, superior). "
    << HtmlLink(present, "boundary/boundary.pvd", "boundary/boundary.pvd")
    << (present("boundary/boundary.pvd") ? " holds the bodies at these nodes for ParaView." : "") << "</p>\n"
    << "<div class=\"scroll\"><table>\n<tr><th>#</th>";
  for (const RomAxis& ax : grid.axes)
    h << "<th>" << XmlEscape(std::string(DofName(ax.dof))) << " (" << (IsAngular(ax.dof) ? "&deg;" : "mm") << ")</th>";
  h << "<th>f</th>";
  for (const char* head : {"DF (&deg;)", "INV (&deg;)", "IR (&deg;)", "MED (mm)", "ANT (mm)", "SUP (mm)"})
    h << "<th>" << head << "</th>";
  h << "</tr>\n";
  for (size_t k = 0; k < region.boundary.size(); ++k) {
    const int g = region.boundary[k];
    const RomNode* n = by[g];
    h << "<tr><td>" << k << "</td><td>" << FormatDouble(grid.axes[0].FileValue(g / grid.n1())) << "</td><td>"
      << FormatDouble(grid.axes[1].FileValue(g % grid.n1())) << "</td>";
    if (!n || !n->record.measures.feasible) {
      h << "<td colspan=\"7\"></td></tr>\n";
      continue;
    }
    h << "<td>" << HtmlNumber(n->record.measures.f, 2) << "</td>";
    const JointCoordinates q = joint.OfPose(n->record.measures.pose);
    for (int c = 0; c < kNumJointCoordinates; ++c) h << "<td>" << HtmlNumber(q[c], c < 3 ? 2 : 3) << "</td>";
    h << "</tr>\n";
  }
  h << "</table></div>\n";
}

}  // namespace

int RomRegionAtGridEdge(const RomGrid& grid, const RomRegion& region) {
  int edge = 0;
  for (int i = 0; i < grid.n0(); ++i)
    for (int j = 0; j < grid.n1(); ++j) {
      if (!region.inside[grid.Index(i, j)]) continue;
      if (i == 0 || i == grid.n0() - 1) edge |= 1;
      if (j == 0 || j == grid.n1() - 1) edge |= 2;
    }
  return edge;
}

std::vector<TrustItem> RomTrustItems(const RomGrid& grid, const std::vector<RomNode>& nodes, const RomRegion* region) {
  return {NodesItem(grid, nodes), SearchItem(nodes), RegionItem(grid, region)};
}

std::string RomIndexHtml(const Scene& scene, const RomGrid& grid, const std::vector<RomNode>& nodes,
                         const RomRegion* region, const RomInfo& info, const Present& present) {
  std::ostringstream h;
  const std::string bodies = scene.moving.name() + " on " + scene.fixed.name();
  HtmlPageHead(h, "jointsynth range of motion: " + bodies);
  h << "<h1>Range of motion: " << XmlEscape(bodies) << "</h1>\n<p class=\"sub\">Scene <code>"
    << XmlEscape(scene.spec.file.string()) << "</code> &middot; rom (jointsynth " << XmlEscape(info.version)
    << ", method " << (scene.spec.method == Method::kThesis ? "thesis" : "robust") << ") &middot; "
    << XmlEscape(AxisName(scene, grid.axes[0])) << " " << AxisRange(grid.axes[0]) << " &times; "
    << XmlEscape(AxisName(scene, grid.axes[1])) << " " << AxisRange(grid.axes[1]) << " (" << grid.n0() << " &times; "
    << grid.n1() << " nodes) &middot; " << FootSideName(SideOf(scene.spec.anatomy)) << " side ([anatomy])";
  if (!info.complete) h << " &middot; <b>incomplete map</b> (continue with --resume)";
  h << "</p>\n";
  HtmlTrustPanel(h, "How much to trust this", RomTrustItems(grid, nodes, region));
  if (region) HtmlRegion(h, scene, grid, *region);
  h << "<h2>Maps</h2>\n<div class=\"plots\">\n";
  const std::string over = " over the grid; the cross marks the scanned pose (0, 0).";
  HtmlFigure(h, present, "f.svg", "f.png", "the criterion over the grid",
             "The criterion " + CriterionLabel(scene.spec.motion, false) + " at every node" + over +
                 " Blank: infeasible; dots: the region's boundary.");
  HtmlFigure(h, present, "feasible.svg", "feasible.png", "the feasible region over the grid",
             "Infeasible, feasible and inside the region" + over);
  HtmlFigure(h, present, "dofs.svg", "dofs.png", "the coupled motion in the joint coordinates",
             "The coupled motion: each joint coordinate (docs/coordinates.md) at every node" + over);
  h << "</div>\n";
  if (region) HtmlBoundaryTable(h, scene, grid, nodes, *region, present);
  h << "<p class=\"note\">Files: " << HtmlLink(present, "rom.csv", "rom.csv") << " &middot; "
    << HtmlLink(present, "rom.json", "rom.json") << " &middot; " << HtmlLink(present, "scene.toml", "scene.toml")
    << "</p>\n";
  HtmlPageEnd(h);
  return h.str();
}

Expected<bool> WriteRomIndexHtml(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                                 const std::vector<RomNode>& nodes, const RomRegion* region, const RomInfo& info) {
  const auto present = [&](const std::string& rel) { return std::filesystem::is_regular_file(dir / rel); };
  return WriteFileAtomic(dir / "index.html", RomIndexHtml(scene, grid, nodes, region, info, present));
}

}  // namespace jointsynth
