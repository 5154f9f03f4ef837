#include "sim/rom/rom_files.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bridge/render/plot.h"
#include "sim/run/body_surfaces.h"
#include "sim/run/run_files.h"
#include "sim/run/vtk_export.h"
#include "sim/scene/scene_file.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/input_file.h"

namespace jointsynth {
namespace {

// rom.json's key for an axis ("yaw_deg"); rom.csv prefixes it with "grid_" so that its grid columns
// differ from the pose columns of the same DOFs.
std::string AxisColumn(const RomAxis& a) { return std::string(DofName(a.dof)) + "_" + std::string(DofUnit(a.dof)); }
std::string GridColumn(const RomAxis& a) { return "grid_" + AxisColumn(a); }

std::string AxisLabel(const RomAxis& a) { return std::string(DofName(a.dof)) + " (" + std::string(DofUnit(a.dof)) + ")"; }

std::string GridLine(const RomGrid& grid) {
  return "# grid " + RomAxisText(grid.axes[0]) + " " + RomAxisText(grid.axes[1]);
}

double FileValue(const RomAxis& a, int k) { return a.FileValue(k); }

}  // namespace

std::string RomProgressText(const Scene& scene, const RomGrid& grid, const RomNode& n) {
  std::string text;
  for (int a = 0; a < 2; ++a) {
    const RomAxis& ax = grid.axes[a];
    text += std::string(a ? " " : "") + std::string(DofName(ax.dof)) + "=" + FormatDouble(ax.FileValue(a ? n.j : n.i)) +
            " " + std::string(DofUnit(ax.dof));
  }
  const PoseMeasures& m = n.record.measures;
  if (!m.feasible) return text + "  infeasible";
  text += "  f=" + FormatShort(m.f, 4) + (scene.spec.motion.criterion == Criterion::kHamilton ? " mm" : " mm2");
  const JointCoordinates q = JointFrameOf(scene).OfPose(m.pose);
  return text + "  DF " + FormatFixed(q[0], 1) + " INV " + FormatFixed(q[1], 1) + " IR " + FormatFixed(q[2], 1) + " deg";
}

namespace {

std::string RomCsvHeader(const RomGrid& grid) {
  std::string out = "i,j,";
  out.append(GridColumn(grid.axes[0])).append(",").append(GridColumn(grid.axes[1]));
  out.append(",x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,volume_mm3,D_mm,area_mm2,f,feasible,inside,"
             "iterations,evaluations,stop_reason,decision,seconds,sweep");
  for (const char* column : kJointCoordinateColumns) out.append(",").append(column);
  out.append("\n");
  return out;
}

// One node's row; `inside` is "1", "0" or "" (the region is not known yet).
std::string RomCsvRow(const JointFrame& joint, const RomGrid& grid, const RomNode& n, size_t sweep,
                      std::string_view inside) {
  const PoseMeasures& m = n.record.measures;
  std::string out;
  // Appended piece by piece (GCC 12 warns falsely (-Wrestrict) on "," + std::string temporaries).
  const auto field = [&out](std::string_view text) { out.append(",").append(text); };
  out.append(std::to_string(n.i)).append(",").append(std::to_string(n.j));
  field(FormatDouble(FileValue(grid.axes[0], n.i)));
  field(FormatDouble(FileValue(grid.axes[1], n.j)));
  if (m.feasible) {
    // The grid DOFs' pose columns hold exactly their node values: printed as the grid columns.
    const std::pair<Dof, double> exact[] = {{grid.axes[0].dof, FileValue(grid.axes[0], n.i)},
                                            {grid.axes[1].dof, FileValue(grid.axes[1], n.j)}};
    out.append(PoseFields(m.pose, exact));
    for (double v : {m.volume_mm3, m.D_mm, m.area_mm2, m.f}) field(FormatDouble(v));
  } else {
    out.append(",,,,,,,,,,");
  }
  field(m.feasible ? "1" : "0");
  field(inside);
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.4f", n.record.seconds);
  field(std::to_string(n.record.iterations));
  field(std::to_string(n.record.evaluations));
  field(StepStopName(n.record.stop_reason));
  field(StepDecisionName(n.record.decision));
  field(seconds);
  field(std::to_string(sweep));
  out.append(m.feasible ? JointCoordinateFields(joint, m.pose) : std::string(",,,,,,"));
  out.append("\n");
  return out;
}

constexpr std::string_view kRomStateHeader = "# jointsynth rom state v2";
constexpr std::string_view kRomJournalHeader = "# jointsynth rom nodes v1";
constexpr const char* kJournalFile = "state_nodes.txt";

uint64_t HashOn(uint64_t h, std::string_view bytes) {
  for (const char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return h;
}

std::string Hex16(uint64_t v) {
  char buffer[24];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

// The records (sweep order) into nodes of the plan, checked against the grid.
Expected<std::vector<RomNode>> PlanNodes(const std::vector<StepRecord>& records, const RomGrid& grid,
                                         const PoseVector& initial, const std::filesystem::path& file,
                                         int first_line) {
  const std::vector<RomPlanEntry> plan = PlanSweep(grid, initial);
  if (records.size() > plan.size()) return Error{file.string(), 0, "", "more nodes than the grid has"};
  std::vector<RomNode> nodes;
  nodes.reserve(records.size());
  for (size_t k = 0; k < records.size(); ++k) {
    RomNode n{plan[k].i, plan[k].j, records[k]};
    if (n.record.step_value != grid.axes[1].values[n.j])
      return Error{file.string(), static_cast<int>(k) + first_line, "", "node values do not match the grid's sweep"};
    nodes.push_back(std::move(n));
  }
  return nodes;
}

}  // namespace

std::string RomCsv(const Scene& scene, const RomGrid& grid, const std::vector<RomNode>& nodes,
                   const RomRegion* region) {
  const JointFrame joint = JointFrameOf(scene);
  std::string out = RomCsvHeader(grid);
  const std::vector<const RomNode*> by = NodesByGridIndex(grid, nodes);
  std::vector<int> sweep(by.size(), -1);
  for (size_t k = 0; k < nodes.size(); ++k) sweep[grid.Index(nodes[k].i, nodes[k].j)] = static_cast<int>(k);
  for (int g = 0; g < grid.nodes(); ++g) {
    if (!by[g]) continue;
    out.append(RomCsvRow(joint, grid, *by[g], static_cast<size_t>(sweep[g]), region ? (region->inside[g] ? "1" : "0") : ""));
  }
  return out;
}

std::string RomJson(const Scene& scene, const RomGrid& grid, const std::vector<RomNode>& nodes,
                    const RomRegion* region, const RomInfo& info) {
  nlohmann::ordered_json j;
  j["tool"] = "jointsynth";
  j["version"] = info.version;
  j["command"] = "rom";
  j["complete"] = info.complete;
  j["threads"] = info.threads;
  j["scene_file"] = scene.spec.file.string();
  j["method"] = scene.spec.method == Method::kThesis ? "thesis" : "robust";
  nlohmann::ordered_json axes = nlohmann::ordered_json::array();
  for (const RomAxis& a : grid.axes) {
    nlohmann::ordered_json values = nlohmann::ordered_json::array();
    for (size_t k = 0; k < a.values.size(); ++k) values.push_back(FileValue(a, static_cast<int>(k)));
    axes.push_back({{"dof", std::string(DofName(a.dof))},
                    {"unit", std::string(DofUnit(a.dof))},
                    {"from", a.FileUnit(a.from)},
                    {"to", std::strtod(FormatShort(DofToFileUnit(a.dof, a.to), 15).c_str(), nullptr)},
                    {"by", a.FileUnit(a.by)},
                    {"count", a.values.size()},
                    {"values", values}});
  }
  const std::vector<RomPlanEntry> plan = PlanSweep(grid, scene.spec.motion.initial);
  nlohmann::ordered_json free = nlohmann::ordered_json::array();
  for (Dof d : RomFreeDofs(grid)) free.push_back(std::string(DofName(d)));
  j["grid"] = {{"axes", axes},
               {"nodes", grid.nodes()},
               {"first_node", {plan[0].i, plan[0].j}},
               {"free_dofs", free},
               {"sweep",
                "first the node nearest the scanned pose; then its row along axis 0 (up, then down), each "
                "node seeded by its neighbour towards the first node; then every column along axis 1 (up, then "
                "down from the scanned row), each node seeded by its neighbour towards the scanned row"}};
  const auto [feasible, evaluations, node_seconds] = SumRomNodes(nodes);
  j["totals"] = {{"nodes", nodes.size()},
                 {"nodes_planned", grid.nodes()},
                 {"feasible_nodes", feasible},
                 {"evaluations", evaluations},
                 {"evaluations_per_node", nodes.empty() ? 0.0 : double(evaluations) / nodes.size()}};
  j["timings"] = {{"seconds_in_nodes", node_seconds},
                  {"seconds_per_node", nodes.empty() ? 0.0 : node_seconds / nodes.size()},
                  {"seconds_this_invocation", info.total_seconds},
                  {"seconds_outputs", info.outputs_seconds}};
  nlohmann::ordered_json r;
  r["threshold"] = info.threshold;
  r["rule"] = "a node is inside when it is feasible and f >= threshold * best f; boundary nodes are inside "
              "nodes with a 4-neighbour outside or off the grid";
  if (!region) {
    r["available"] = false;
  } else if (!region->any_feasible) {
    r["available"] = true;
    r["best"] = nullptr;
    r["inside_nodes"] = 0;
  } else {
    const int bi = region->best_index / grid.n1(), bj = region->best_index % grid.n1();
    r["available"] = true;
    r["best"] = {{"i", bi}, {"j", bj}, {AxisColumn(grid.axes[0]), FileValue(grid.axes[0], bi)},
                 {AxisColumn(grid.axes[1]), FileValue(grid.axes[1], bj)}, {"f", region->best_f}};
    r["f_threshold"] = region->f_threshold;
    r["inside_nodes"] = region->inside_count;
    nlohmann::ordered_json extent;
    for (int a = 0; a < 2; ++a) {
      const RomAxis& ax = grid.axes[a];
      extent[AxisColumn(ax)] = {ax.FileUnit(region->min[a]), ax.FileUnit(region->max[a])};
    }
    r["extent"] = extent;
    nlohmann::ordered_json boundary = nlohmann::ordered_json::array();
    for (int g : region->boundary) {
      const int i = g / grid.n1(), jj = g % grid.n1();
      boundary.push_back({{"i", i}, {"j", jj}, {AxisColumn(grid.axes[0]), FileValue(grid.axes[0], i)},
                          {AxisColumn(grid.axes[1]), FileValue(grid.axes[1], jj)}});
    }
    r["boundary"] = boundary;
  }
  j["region"] = r;
  return j.dump(2) + "\n";
}

std::string RomJournalText(const std::vector<RomNode>& nodes, RomJournal* journal) {
  std::string out = std::string(kRomJournalHeader) + "\n";
  const size_t body = out.size();
  for (const RomNode& n : nodes) out.append(StateRecordLine(n.record));
  journal->nodes = nodes.size();
  journal->hash = HashOn(RomJournal{}.hash, std::string_view(out).substr(body));
  return out;
}

std::string RomStateText(const RomGrid& grid, const RomJournal& journal) {
  std::string out = std::string(kRomStateHeader) + "\n" + GridLine(grid) + "\n";
  out.append("nodes ").append(std::to_string(journal.nodes)).append("\n");
  out.append("journal fnv1a64 ").append(Hex16(journal.hash)).append("\n");
  return SealStateText(std::move(out));
}

Expected<std::vector<RomNode>> ParseRomState(const std::string& state, const std::string& journal,
                                             const RomGrid& grid, const PoseVector& initial,
                                             const std::filesystem::path& dir) {
  const std::filesystem::path state_file = dir / "state.txt", journal_file = dir / kJournalFile;
  const std::string first = state.substr(0, state.find('\n'));
  if (first.rfind("# grid ", 0) == 0) {  // an older map: the grid line, then the whole run state
    if (first != GridLine(grid))
      return Error{state_file.string(), 1, "grid", "the map in this folder has another grid ('" + first.substr(0, 200) +
                                                       "'); use another --out folder, or --force"};
    const size_t end = state.find('\n');
    Expected<std::vector<StepRecord>> records =
        ParseStateText(end == std::string::npos ? std::string() : state.substr(end + 1), state_file);
    if (!records.ok()) return records.error();
    return PlanNodes(*records, grid, initial, state_file, 3);
  }
  // The state: its own checksum (ParseStateText's rule), then its three lines.
  if (first != kRomStateHeader)
    return Error{state_file.string(), 1, "", "not a jointsynth map state: expected the first line '" +
                                                 std::string(kRomStateHeader) + "'; rerun with --force"};
  Expected<std::string> content = UnsealStateText(state, state_file);
  if (!content.ok()) return content.error();
  std::istringstream lines(content->substr(first.size() + 1));
  std::string grid_line, nodes_line, journal_line;
  std::getline(lines, grid_line);
  std::getline(lines, nodes_line);
  std::getline(lines, journal_line);
  if (grid_line != GridLine(grid))
    return Error{state_file.string(), 2, "grid", "the map in this folder has another grid ('" + grid_line.substr(0, 200) +
                                                     "'); use another --out folder, or --force"};
  size_t count = 0;
  const bool count_ok = nodes_line.rfind("nodes ", 0) == 0 &&
                        std::from_chars(nodes_line.data() + 6, nodes_line.data() + nodes_line.size(), count).ptr ==
                            nodes_line.data() + nodes_line.size() && nodes_line.size() > 6;
  if (!count_ok || count > static_cast<size_t>(grid.nodes()))
    return Error{state_file.string(), 3, "nodes", "expected the number of finished nodes (at most the grid's " +
                                                      std::to_string(grid.nodes()) + ")"};
  const std::string journal_prefix = "journal fnv1a64 ";
  if (journal_line.rfind(journal_prefix, 0) != 0 || journal_line.size() != journal_prefix.size() + 16)
    return Error{state_file.string(), 4, "journal", "expected 'journal fnv1a64 <16 hex digits>'"};
  // The journal: its header, then the first `count` lines (a line cut by a kill after them is dropped).
  if (journal.substr(0, journal.find('\n')) != kRomJournalHeader)
    return Error{journal_file.string(), 1, "", "not a jointsynth map journal: expected the first line '" +
                                                   std::string(kRomJournalHeader) + "'; rerun with --force"};
  size_t end = kRomJournalHeader.size() + 1;
  for (size_t k = 0; k < count; ++k) {
    const size_t newline = journal.find('\n', end);
    if (newline == std::string::npos)
      return Error{journal_file.string(), static_cast<int>(k) + 2, "",
                   "holds " + std::to_string(k) + " whole node lines, but state.txt counts " + std::to_string(count) +
                       "; rerun with --force"};
    end = newline + 1;
  }
  const std::string_view body = std::string_view(journal).substr(kRomJournalHeader.size() + 1,
                                                                 end - kRomJournalHeader.size() - 1);
  if (Hex16(HashOn(RomJournal{}.hash, body)) != journal_line.substr(journal_prefix.size()))
    return Error{journal_file.string(), 0, "", "its nodes do not hash as state.txt says (changed or replaced); "
                                               "rerun with --force instead of --resume"};
  Expected<std::vector<StepRecord>> records =
      ParseStateText(SealStateText(std::string(kStateHeaderLine) + "\n" + std::string(body)), journal_file);
  if (!records.ok()) return records.error();
  return PlanNodes(*records, grid, initial, journal_file, 2);
}

Expected<RomJournal> WriteRomFolder(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                                    const std::vector<RomNode>& nodes, const RomRegion* region,
                                    const RomInfo& info) {
  if (Expected<bool> made = MakeOutputFolder(dir); !made.ok()) return made.error();
  RomJournal journal;
  const std::string journal_text = RomJournalText(nodes, &journal);
  // The journal before the state that counts its lines; the state before the tables.
  const std::pair<const char*, std::string> files[] = {
      {"scene.toml", PrintSceneToml(scene.spec)},
      {kJournalFile, journal_text},
      {"state.txt", RomStateText(grid, journal)},
      {"rom.csv", RomCsv(scene, grid, nodes, region)},
      {"rom.json", RomJson(scene, grid, nodes, region, info)},
  };
  for (const auto& [name, text] : files) {
    Expected<bool> ok = WriteFileAtomic(dir / name, text);
    if (!ok.ok()) return ok.error();
  }
  return journal;
}

Expected<bool> AppendRomNode(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid, const RomNode& node,
                             size_t sweep, RomJournal* journal) {
  const std::string line = StateRecordLine(node.record);
  std::error_code ec;
  const std::filesystem::path journal_file = dir / kJournalFile, csv = dir / "rom.csv";
  const std::uintmax_t journal_size = std::filesystem::file_size(journal_file, ec);
  if (ec) return Error{journal_file.string(), 0, "", "cannot append a node: " + ec.message()};
  if (Expected<bool> ok = AppendToFile(journal_file, line); !ok.ok()) return ok.error();
  const auto undo_journal = [&] { std::filesystem::resize_file(journal_file, journal_size, ec); };
  const std::uintmax_t csv_size = std::filesystem::file_size(csv, ec);
  if (ec) {
    undo_journal();
    return Error{csv.string(), 0, "", "cannot append a node: " + ec.message()};
  }
  if (Expected<bool> ok = AppendToFile(csv, RomCsvRow(JointFrameOf(scene), grid, node, sweep, "")); !ok.ok()) {
    undo_journal();
    return ok.error();
  }
  const RomJournal next{journal->nodes + 1, HashOn(journal->hash, line)};
  if (Expected<bool> ok = WriteFileAtomic(dir / "state.txt", RomStateText(grid, next)); !ok.ok()) {
    undo_journal();
    std::filesystem::resize_file(csv, csv_size, ec);
    return ok.error();
  }
  *journal = next;
  return true;
}

Expected<bool> WriteRomPlots(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                             const std::vector<RomNode>& nodes, const RomRegion& region) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<const RomNode*> by = NodesByGridIndex(grid, nodes);
  HeatMapPanel base;
  base.x_label = AxisLabel(grid.axes[0]);
  base.y_label = AxisLabel(grid.axes[1]);
  for (int i = 0; i < grid.n0(); ++i) base.x.push_back(FileValue(grid.axes[0], i));
  for (int j = 0; j < grid.n1(); ++j) base.y.push_back(FileValue(grid.axes[1], j));
  // The scanned pose is the zero pose (the scene's placement), not the search's start (initial).
  base.markers.push_back({0.0, 0.0, "scanned pose"});
  for (int g : region.boundary) {
    base.dots_x.push_back(base.x[g / grid.n1()]);
    base.dots_y.push_back(base.y[g % grid.n1()]);
  }
  const auto field = [&](auto value) {
    std::vector<double> z(by.size(), nan);
    for (size_t g = 0; g < by.size(); ++g)
      if (by[g] && by[g]->record.measures.feasible) z[g] = value(by[g]->record.measures);
    return z;
  };
  HeatMapPanel f = base;
  f.title = "criterion f (blank: infeasible; dots: the region's boundary)";
  f.z_label = scene.spec.motion.criterion == Criterion::kHamilton ? "f = A/D (mm)" : "f = A (mm#u2#d)";
  f.z = field([](const PoseMeasures& m) { return m.f; });
  HeatMapPanel feasible = base;
  char threshold[96];
  std::snprintf(threshold, sizeof threshold, "feasibility (region: f >= %s of the best)", FormatShort(region.threshold, 3).c_str());
  feasible.title = threshold;
  feasible.categories = {"infeasible", "feasible", "in the region"};
  feasible.z.assign(by.size(), 0.0);
  for (size_t g = 0; g < by.size(); ++g)
    feasible.z[g] = by[g] && by[g]->record.measures.feasible ? (region.inside[g] ? 2.0 : 1.0) : 0.0;
  // The coupled motion in the joint coordinates (sim/scene/joint_coordinates.h), as every output names it.
  const JointFrame joint = JointFrameOf(scene);
  std::vector<HeatMapPanel> dofs;
  for (int k = 0; k < kNumJointCoordinates; ++k) {
    const JointCoordinate c = JointCoordinate(k);
    HeatMapPanel p = base;
    p.title = std::string(JointCoordinateLabel(c));
    p.z_label = std::string(JointCoordinateName(c)) + " (" + std::string(JointCoordinateUnit(c)) + ")";
    p.z = field([&](const PoseMeasures& m) { return joint.OfPose(m.pose)[k]; });
    dofs.push_back(std::move(p));
  }
  struct Page {
    const char* name;
    std::vector<HeatMapPanel> panels;
    int width, height;
    std::string title;
  };
  const std::string bodies = scene.moving.name() + " on " + scene.fixed.name();
  const Page pages[] = {{"f", {f}, 1000, 800, "Range of motion, " + bodies + ": the criterion"},
                        {"feasible", {feasible}, 1000, 800, "Range of motion, " + bodies + ": the feasible region"},
                        {"dofs", dofs, 1500, 1000,
                         "Range of motion, " + bodies + ": the coupled motion in the joint coordinates"}};
  for (const Page& page : pages)
    for (PlotFormat format : {PlotFormat::kPng, PlotFormat::kSvg}) {
      PlotOptions o;
      o.format = format;
      o.width_px = page.width;
      o.height_px = page.height;
      o.title = EscapePlotText(page.title);
      const std::filesystem::path path = dir / (std::string(page.name) + (format == PlotFormat::kPng ? ".png" : ".svg"));
      Expected<std::filesystem::path> ok = WriteHeatMaps(path, page.panels, o);
      if (!ok.ok()) return ok.error();
    }
  return true;
}

Expected<int> WriteRomBoundaryVtp(const std::filesystem::path& dir, const Scene& scene, const RomGrid& grid,
                                  const std::vector<RomNode>& nodes, const RomRegion& region) {
  namespace fs = std::filesystem;
  const fs::path out = dir / "boundary";
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return Error{out.string(), 0, "", "cannot create the folder: " + ec.message()};
  const std::vector<const RomNode*> by = NodesByGridIndex(grid, nodes);
  const BodySurfaces surfaces(scene.fixed, scene.moving, ThesisAreaOptions(scene.spec),
                              scene.spec.motion.area_over == AreaOver::kMoving);
  ContactAreaScratch scratch;
  std::vector<PvdDataSet> datasets;
  const std::vector<float> none;
  // The fixed body once (it does not move; without the per-node patch, which would need a copy of
  // the whole fixed surface per node), the moving body per boundary node.
  const bool moving_measured = surfaces.measure_moving();
  if (Expected<VtpResult> r = WriteVtp(out / "fixed.vtp", {&surfaces.fixed_G(), surfaces.X_WFixed(), none}); !r.ok())
    return r.error();
  int k = 0;
  for (int g : region.boundary) {
    const PoseMeasures& m = by[g]->record.measures;
    const Eigen::Isometry3d motion = PoseToWorldMotion(m.pose, scene.origin_W_mm, scene.R_WN);
    const std::vector<float> patch = moving_measured ? surfaces.PatchScalar(motion, scratch) : std::vector<float>{};
    char moving_name[64];
    std::snprintf(moving_name, sizeof moving_name, "moving_%04d.vtp", k);
    Expected<VtpResult> r =
        WriteVtp(out / moving_name, {&surfaces.moving_G(), surfaces.X_WMoving(motion), moving_measured ? patch : none});
    if (!r.ok()) return r.error();
    datasets.push_back({static_cast<double>(k), 0, scene.fixed.name(), "fixed.vtp"});
    datasets.push_back({static_cast<double>(k), 1, scene.moving.name(), moving_name});
    ++k;
  }
  Expected<fs::path> pvd = WritePvd(out / "boundary.pvd", datasets);
  if (!pvd.ok()) return pvd.error();
  return k;
}

OutputFolderRules RomFolderRules() {
  return OutputFolderRules{"state.txt", "map", true,
                           {"boundary", "f.png", "f.svg", "feasible.png", "feasible.svg", "dofs.png", "dofs.svg", "index.html"}};
}

Expected<std::vector<RomNode>> ReadRomForResume(const std::filesystem::path& dir, const Scene& scene,
                                                const RomGrid& grid) {
  for (const char* name : {"scene.toml", "state.txt"})
    if (InputFileProblem(dir / name, kMaxStateFileBytes, "map file") == "no such file")
      return Error{(dir / "state.txt").string(), 0, "",
                   "nothing to resume: the folder holds no state.txt/scene.toml of an earlier map"};
  Expected<std::string> scene_text = ReadRegularFile(dir / "scene.toml", kMaxSceneFileBytes, "map's scene.toml");
  if (!scene_text) return scene_text.error();
  Expected<std::string> state = ReadRegularFile(dir / "state.txt", kMaxStateFileBytes, "map state file");
  if (!state) return state.error();
  if (*scene_text != PrintSceneToml(scene.spec))
    return Error{(dir / "scene.toml").string(), 0, "",
                 "the map was made from a different scene (or different settings); use another --out "
                 "folder, or rerun without --resume and with --force"};
  std::string journal;
  if (state->rfind("# grid ", 0) != 0) {  // the state of a map of this version: its journal too
    Expected<std::string> read = ReadRegularFile(dir / kJournalFile, kMaxStateFileBytes, "map journal");
    if (!read) return read.error();
    journal = std::move(read).value();
  }
  return ParseRomState(*state, journal, grid, scene.spec.motion.initial, dir);
}

RomTotals SumRomNodes(const std::vector<RomNode>& nodes) {
  RomTotals t;
  for (const RomNode& n : nodes) {
    t.feasible += n.record.measures.feasible;
    t.evaluations += n.record.evaluations;
    t.node_seconds += n.record.seconds;
  }
  return t;
}

}  // namespace jointsynth
