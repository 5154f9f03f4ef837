#pragma once
// Range-of-motion maps: two DOFs stepped on a grid, the remaining free DOFs optimised at
// every node by the path search's per-step optimiser (sim/search/path_search.h, OptimizeStep) with
// the scene's method; y is solved for V0 at every evaluation, as on a path.
//
// Grid. Axis 0 (the first --grid) has n0 values, axis 1 (the second) n1; node (i, j) holds axis 0 at
// its value i and axis 1 at its value j. Values are from + k·by for k = 0, 1, ... up to `to`, never
// past it (to within 1e-9 of a step, for round-off: "-4:4:3" is −4, −1, 2). Internal units (mm or
// rad); printed in file units rounded to the decimals that FROM and BY carry as written (RomAxis::
// FileValue: "-4", "0", "0.25", never "-3.9999999999999996" or "7.95e-16").
//
// Sweep order (deterministic, independent of the thread count; PlanSweep):
//  - the first node is the one nearest the scanned pose (motion.initial) on each axis (ties: the
//    lower index). It is warm-started from the scanned pose; when the scanned pose lies more than
//    half a step outside the grid on an axis, a lead-in walks there from it by |by| along axis 0,
//    then along axis 1 (not part of the map; recomputed on --resume, like the path's lead-in);
//  - then the scanned row (j = j0): i0+1, i0+2, ... up to the end, each seeded by its neighbour
//    (i−1, j0); then i0−1, i0−2, ... down to 0, each seeded by (i+1, j0);
//  - then every column i in the order 0, 1, ..., n0−1: j0+1, ... up, each seeded by (i, j−1); then
//    j0−1, ... down, each seeded by (i, j+1).
//  So every node is seeded by its neighbour one step closer to the first node: along axis 1 towards
//  the scanned row, and on the scanned row along axis 0 towards the first node. Each seed chain is a
//  1-D path; with tracking (the robust method) the prediction extrapolates linearly from the seed
//  and the seed's own seed when both lie on the same line (as the path search does), otherwise it
//  starts at the seed's pose. An infeasible seed passes on its nearest feasible ancestor's pose (the
//  scanned pose when there is none). A node's result depends only on its seed chain, so the map
//  resumes bit for bit from the nodes already finished.
//
// Region. A node is inside the feasible region when it is feasible and f ≥ threshold · (the map's
// best f); a boundary node is an inside node with a 4-neighbour outside (or off the grid edge).

#include <array>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "sim/search/path_search.h"
#include "voxel/base/error.h"

namespace jointsynth {

struct RomAxis {
  Dof dof = Dof::kYaw;
  double from = 0, to = 0, by = 0;  // internal units; by ≠ 0, sign towards `to`
  std::vector<double> values;       // from + k·by up to `to` (RomAxisValues)
  int decimals = -1;                // digits after the point of FROM and BY as written; −1: from the values
  /// values[k] in file units (mm, deg), rounded to the decimals (header).
  double FileValue(size_t k) const { return FileUnit(values[k]); }
  /// Any value of this axis (internal units) in file units, rounded the same way.
  double FileUnit(double internal) const;
};

/// from + k·by for k = 0, 1, ... while k·|by| ≤ |to − from|·(1 + 1e-9) + 1e-12 (never past `to`). Pre: by ≠ 0.
std::vector<double> RomAxisValues(double from, double to, double by);

struct RomGrid {
  std::array<RomAxis, 2> axes;
  int n0() const { return static_cast<int>(axes[0].values.size()); }
  int n1() const { return static_cast<int>(axes[1].values.size()); }
  int nodes() const { return n0() * n1(); }
  /// The grid index of node (i, j): i·n1 + j (rom.csv's row order).
  int Index(int i, int j) const { return i * n1() + j; }
};

/// Parses "DOF=FROM:TO:BY" (file units: mm or degrees; DOF as ParseDofName). Errors (file = `source`,
/// field "grid"): unknown DOF, vertical (it is solved for V0), malformed numbers, BY = 0, BY pointing
/// away from TO, more than 10001 values.
Expected<RomAxis> ParseRomAxis(std::string_view text, const std::string& source = "--grid");
/// The most nodes a map may have (e.g. 316 x 316): at a tenth of a second per node on real bones a
/// map of this size takes about three hours, and a larger one was never meant.
inline constexpr int kMaxRomNodes = 100000;

/// Two axes into a grid. Errors (field "grid"): both step the same DOF; more than kMaxRomNodes nodes.
Expected<RomGrid> MakeRomGrid(RomAxis first, RomAxis second, const std::string& source = "--grid");
/// "yaw=-10:10:1" back (file units, shortest round-trip numbers).
std::string RomAxisText(const RomAxis& axis);

/// One entry of the sweep plan.
struct RomPlanEntry {
  int i = 0, j = 0;
  int seed = -1;       // plan index of the seeding node; −1: the first node (the scanned pose / lead-in)
  int seed_axis = -1;  // the axis along which the seed is the neighbour (0 or 1; −1 for the first node)
};

/// The sweep order of the file comment: every node exactly once.
std::vector<RomPlanEntry> PlanSweep(const RomGrid& grid, const PoseVector& initial);

/// The free DOFs of a map: every DOF except the two grid DOFs and vertical.
std::vector<Dof> RomFreeDofs(const RomGrid& grid);

/// A finished node, in plan order.
struct RomNode {
  int i = 0, j = 0;
  StepRecord record;  // step_value: axis 1's value; measures.pose holds both grid values
};

struct RomOptions {
  int threads = 1;
  EvaluatorOptions evaluator;
  /// After each finished node (not for resumed ones), e.g. to write files and progress.
  std::function<void(const std::vector<RomNode>& done, size_t total)> on_node;
  int max_new_nodes = -1;  // stop after this many new nodes (resumable); −1: all
  /// Asked before each new node (calling thread): true stops the map there, resumable like
  /// max_new_nodes. Empty: never stop.
  std::function<bool()> stop_requested;
};

/// Runs the map from the node after `done` (a prefix of the plan, e.g. read back for --resume) to the
/// end and returns all nodes in plan order.
std::vector<RomNode> RunRomMap(const ContactModel& model, const RomGrid& grid, const RomOptions& options,
                               std::vector<RomNode> done = {});

/// The feasible region of a finished map, at `threshold` (a fraction of the best f, in (0, 1]).
struct RomRegion {
  double threshold = 0.5;
  bool any_feasible = false;
  int best_index = -1;                 // grid index of the best f (the first in grid order on ties)
  double best_f = 0, f_threshold = 0;  // best f; threshold · best f
  std::vector<char> inside;            // per grid index
  std::vector<int> boundary;           // grid indices, ordered by angle about the region's centroid
  std::array<double, 2> min{}, max{};  // extent of the inside nodes per axis, internal units
  int inside_count = 0;
};

/// `nodes` in any order, one per grid node (a complete map). JOINTSYNTH_DEMAND otherwise.
RomRegion FindRomRegion(const RomGrid& grid, const std::vector<RomNode>& nodes, double threshold);

/// The nodes by grid index (size grid.nodes(); nullptr where not yet solved).
std::vector<const RomNode*> NodesByGridIndex(const RomGrid& grid, const std::vector<RomNode>& nodes);

}  // namespace jointsynth
