#include "sim/rom/rom_map.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>

#include "voxel/base/demand.h"
#include "voxel/support/format.h"

namespace jointsynth {
namespace {

// "'text'" (built by appending: GCC 12 warns falsely (-Wrestrict) on "'" + std::string(...)).
std::string Quoted(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out.push_back('\'');
  out.append(text);
  out.push_back('\'');
  return out;
}

Expected<double> ParseNumber(std::string_view text, const std::string& source, const std::string& what) {
  double v = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (!text.empty() && *begin == '+') ++begin;
  const auto r = std::from_chars(begin, end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v))
    return Error{source, 0, "grid", "expected a number for " + what + ", got " + Quoted(text)};
  return v;
}

std::string Shortest(double v) {
  if (v == 0) return "0";
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

int NearestIndex(const std::vector<double>& values, double x) {
  int best = 0;
  for (int k = 1; k < static_cast<int>(values.size()); ++k)
    if (std::abs(values[k] - x) < std::abs(values[best] - x)) best = k;
  return best;
}

}  // namespace

Expected<RomAxis> ParseRomAxis(std::string_view text, const std::string& source) {
  const std::string usage = " (expected DOF=FROM:TO:BY, e.g. yaw=-10:10:1, in mm or degrees)";
  const size_t eq = text.find('=');
  if (eq == std::string_view::npos)
    return Error{source, 0, "grid", Quoted(text) + " has no '='" + usage};
  const std::string_view name = text.substr(0, eq);
  const std::optional<Dof> dof = ParseDofName(name);
  if (!dof) return Error{source, 0, "grid", "unknown DOF " + Quoted(name) + usage};
  if (*dof == Dof::kY)
    return Error{source, 0, "grid", "vertical cannot be stepped: it is solved for V0 at every node"};
  std::string_view rest = text.substr(eq + 1);
  std::array<std::string_view, 3> parts;
  for (int k = 0; k < 3; ++k) {
    const size_t colon = rest.find(':');
    if ((colon == std::string_view::npos) != (k == 2))
      return Error{source, 0, "grid", Quoted(text) + " does not have three fields" + usage};
    parts[k] = rest.substr(0, colon);
    rest = colon == std::string_view::npos ? std::string_view() : rest.substr(colon + 1);
  }
  static const char* kWhat[3] = {"FROM", "TO", "BY"};
  std::array<double, 3> v{};
  for (int k = 0; k < 3; ++k) {
    Expected<double> x = ParseNumber(parts[k], source, kWhat[k]);
    if (!x.ok()) return x.error();
    v[k] = *x;
  }
  if (v[2] == 0) return Error{source, 0, "grid", "BY is 0 in " + Quoted(text)};
  if ((v[1] - v[0]) * v[2] < 0)
    return Error{source, 0, "grid", "BY points away from TO in " + Quoted(text)};
  if (std::abs(v[1] - v[0]) / std::abs(v[2]) > 10000)
    return Error{source, 0, "grid", "more than 10001 values in " + Quoted(text)};
  RomAxis axis;
  axis.dof = *dof;
  axis.from = DofFromFileUnit(*dof, v[0]);
  axis.to = DofFromFileUnit(*dof, v[1]);
  axis.by = DofFromFileUnit(*dof, v[2]);
  axis.values = RomAxisValues(axis.from, axis.to, axis.by);
  axis.decimals = std::max(DecimalsOf(v[0]), DecimalsOf(v[2]));
  return axis;
}

std::vector<double> RomAxisValues(double from, double to, double by) {
  JOINTSYNTH_DEMAND(by != 0 && std::isfinite(from) && std::isfinite(to));
  const double span = std::abs(to - from), stride = std::abs(by);
  const int n = static_cast<int>(std::floor(span / stride * (1 + 1e-9) + 1e-12));
  std::vector<double> values;
  for (int k = 0; k <= std::max(0, n); ++k) values.push_back(from + k * by);
  return values;
}

double RomAxis::FileUnit(double internal) const {
  MotionSpec m;  // the path's printing rule (MotionSpec::StepValueInFileUnit) for this axis
  m.step = dof;
  m.from = from;
  m.by = by;
  m.value_decimals = decimals;
  return m.StepValueInFileUnit(internal);
}

Expected<RomGrid> MakeRomGrid(RomAxis first, RomAxis second, const std::string& source) {
  if (first.dof == second.dof)
    return Error{source, 0, "grid", "both --grid options step " + std::string(DofName(first.dof)) +
                                        "; give two different DOFs"};
  const double nodes = double(first.values.size()) * double(second.values.size());
  if (nodes > kMaxRomNodes)
    return Error{source, 0, "grid", "the two --grid axes make " + std::to_string(first.values.size()) + " x " +
                                        std::to_string(second.values.size()) + " = " + Shortest(nodes) +
                                        " nodes, more than the cap of " + std::to_string(kMaxRomNodes) +
                                        "; use coarser steps or smaller ranges"};
  RomGrid grid;
  grid.axes = {std::move(first), std::move(second)};
  return grid;
}

std::string RomAxisText(const RomAxis& axis) {
  return std::string(DofName(axis.dof)) + "=" + Shortest(DofToFileUnit(axis.dof, axis.from)) + ":" +
         Shortest(DofToFileUnit(axis.dof, axis.to)) + ":" + Shortest(DofToFileUnit(axis.dof, axis.by));
}

std::vector<RomPlanEntry> PlanSweep(const RomGrid& grid, const PoseVector& initial) {
  const int n0 = grid.n0(), n1 = grid.n1();
  JOINTSYNTH_DEMAND(n0 >= 1 && n1 >= 1);
  const int i0 = NearestIndex(grid.axes[0].values, initial[static_cast<int>(grid.axes[0].dof)]);
  const int j0 = NearestIndex(grid.axes[1].values, initial[static_cast<int>(grid.axes[1].dof)]);
  std::vector<int> plan_of(static_cast<size_t>(n0) * n1, -1);
  std::vector<RomPlanEntry> plan;
  const auto add = [&](int i, int j, int si, int sj, int axis) {
    RomPlanEntry e{i, j, si < 0 ? -1 : plan_of[grid.Index(si, sj)], axis};
    JOINTSYNTH_DEMAND(si < 0 || e.seed >= 0);
    plan_of[grid.Index(i, j)] = static_cast<int>(plan.size());
    plan.push_back(e);
  };
  add(i0, j0, -1, -1, -1);
  for (int i = i0 + 1; i < n0; ++i) add(i, j0, i - 1, j0, 0);
  for (int i = i0 - 1; i >= 0; --i) add(i, j0, i + 1, j0, 0);
  for (int i = 0; i < n0; ++i) {
    for (int j = j0 + 1; j < n1; ++j) add(i, j, i, j - 1, 1);
    for (int j = j0 - 1; j >= 0; --j) add(i, j, i, j + 1, 1);
  }
  JOINTSYNTH_DEMAND(static_cast<int>(plan.size()) == n0 * n1);
  return plan;
}

std::vector<Dof> RomFreeDofs(const RomGrid& grid) {
  std::vector<Dof> free;
  for (int d = 0; d < kNumDofs; ++d)
    if (Dof(d) != grid.axes[0].dof && Dof(d) != grid.axes[1].dof && Dof(d) != Dof::kY) free.push_back(Dof(d));
  return free;
}

std::vector<RomNode> RunRomMap(const ContactModel& model, const RomGrid& grid, const RomOptions& options,
                               std::vector<RomNode> done) {
  using Clock = std::chrono::steady_clock;
  const SceneSpec& spec = model.scene.spec;
  const std::vector<RomPlanEntry> plan = PlanSweep(grid, spec.motion.initial);
  JOINTSYNTH_DEMAND(done.size() <= plan.size());
  for (size_t k = 0; k < done.size(); ++k) JOINTSYNTH_DEMAND(done[k].i == plan[k].i && done[k].j == plan[k].j);
  EvaluatorPool pool(model, options.threads, options.evaluator);
  const std::vector<Dof> free = RomFreeDofs(grid);
  const bool tracking = ResolveMethod(spec).linear_prediction;
  const int d0 = static_cast<int>(grid.axes[0].dof), d1 = static_cast<int>(grid.axes[1].dof);

  // Lead-in: from the scanned pose to the first node by |by| along axis 0, then axis 1, when the
  // scanned pose is more than half a step outside the grid (each step warm-started from the last).
  PoseVector first_start = spec.motion.initial;
  {
    PoseVector at = spec.motion.initial;
    for (int a = 0; a < 2; ++a) {
      const int d = a == 0 ? d0 : d1;
      const double target = grid.axes[a].values[a == 0 ? plan[0].i : plan[0].j];
      const double stride = std::abs(grid.axes[a].by);
      const double gap = target - spec.motion.initial[d];
      const double direction = gap > 0 ? 1.0 : -1.0;
      for (int k = 1; std::abs(gap) > 0.5 * stride && k * stride < std::abs(gap) - 0.5 * stride; ++k) {
        PoseVector start = at;
        start[d] = spec.motion.initial[d] + direction * k * stride;
        const StepRecord r = OptimizeStep(model, pool, SearchKind::kFletcherReeves, free, start);
        if (r.measures.feasible) at = r.measures.pose;
        else at[d] = start[d];
      }
      if (std::abs(gap) > 0.5 * stride) at[d] = target;  // the remaining walk is the first node itself
      first_start = at;
    }
  }

  // The start of plan entry k from the nodes already solved (done[m] is plan entry m).
  const auto start_of = [&](size_t k) {
    const RomPlanEntry& e = plan[k];
    PoseVector start = first_start;
    if (e.seed >= 0) {
      // The nearest feasible ancestor along the seed chain.
      int s = e.seed;
      while (s >= 0 && !done[s].record.measures.feasible) s = plan[s].seed;
      if (s >= 0) {
        start = done[s].record.measures.pose;
        const RomPlanEntry& seed = plan[e.seed];
        if (tracking && s == e.seed && seed.seed >= 0 && seed.seed_axis == e.seed_axis &&
            done[seed.seed].record.measures.feasible) {
          // Linear extrapolation along the chain's line (one grid step on).
          start += done[s].record.measures.pose - done[seed.seed].record.measures.pose;
        }
      } else {
        start = spec.motion.initial;
      }
    }
    start[d0] = grid.axes[0].values[e.i];
    start[d1] = grid.axes[1].values[e.j];
    return start;
  };

  int new_nodes = 0;
  for (size_t k = done.size(); k < plan.size(); ++k) {
    if (options.max_new_nodes >= 0 && new_nodes >= options.max_new_nodes) break;
    if (options.stop_requested && options.stop_requested()) break;
    const auto t0 = Clock::now();
    RomNode node;
    node.i = plan[k].i;
    node.j = plan[k].j;
    node.record = OptimizeStep(model, pool, SearchKind::kFletcherReeves, free, start_of(k));
    node.record.step_value = grid.axes[1].values[node.j];
    node.record.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    done.push_back(std::move(node));
    ++new_nodes;
    if (options.on_node) options.on_node(done, plan.size());
  }
  return done;
}

std::vector<const RomNode*> NodesByGridIndex(const RomGrid& grid, const std::vector<RomNode>& nodes) {
  std::vector<const RomNode*> by(grid.nodes(), nullptr);
  for (const RomNode& n : nodes) {
    JOINTSYNTH_DEMAND(n.i >= 0 && n.i < grid.n0() && n.j >= 0 && n.j < grid.n1());
    by[grid.Index(n.i, n.j)] = &n;
  }
  return by;
}

RomRegion FindRomRegion(const RomGrid& grid, const std::vector<RomNode>& nodes, double threshold) {
  JOINTSYNTH_DEMAND(threshold > 0 && threshold <= 1);
  const std::vector<const RomNode*> by = NodesByGridIndex(grid, nodes);
  for (const RomNode* n : by) JOINTSYNTH_DEMAND(n != nullptr);
  RomRegion region;
  region.threshold = threshold;
  region.inside.assign(by.size(), 0);
  for (size_t g = 0; g < by.size(); ++g) {
    const PoseMeasures& m = by[g]->record.measures;
    if (m.feasible && (region.best_index < 0 || m.f > region.best_f)) {
      region.best_index = static_cast<int>(g);
      region.best_f = m.f;
    }
  }
  region.any_feasible = region.best_index >= 0;
  if (!region.any_feasible) return region;
  region.f_threshold = threshold * region.best_f;
  double ci = 0, cj = 0;
  for (size_t g = 0; g < by.size(); ++g) {
    const PoseMeasures& m = by[g]->record.measures;
    region.inside[g] = m.feasible && m.f >= region.f_threshold;
    if (!region.inside[g]) continue;
    ++region.inside_count;
    ci += by[g]->i;
    cj += by[g]->j;
  }
  ci /= region.inside_count;
  cj /= region.inside_count;
  for (int a = 0; a < 2; ++a) {
    region.min[a] = std::numeric_limits<double>::infinity();
    region.max[a] = -std::numeric_limits<double>::infinity();
  }
  const auto in = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < grid.n0() && j < grid.n1() && region.inside[grid.Index(i, j)];
  };
  std::vector<std::pair<double, int>> boundary;
  for (int i = 0; i < grid.n0(); ++i)
    for (int j = 0; j < grid.n1(); ++j) {
      if (!in(i, j)) continue;
      for (int a = 0; a < 2; ++a) {
        const double v = grid.axes[a].values[a == 0 ? i : j];
        region.min[a] = std::min(region.min[a], v);
        region.max[a] = std::max(region.max[a], v);
      }
      if (in(i - 1, j) && in(i + 1, j) && in(i, j - 1) && in(i, j + 1)) continue;
      boundary.push_back({std::atan2(j - cj, i - ci), grid.Index(i, j)});
    }
  std::sort(boundary.begin(), boundary.end());
  for (const auto& [angle, g] : boundary) region.boundary.push_back(g);
  return region;
}

}  // namespace jointsynth
