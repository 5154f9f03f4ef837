// Tests sim/rom: grid parsing, the sweep plan against a breadth-first reference, the
// feasible region against a brute-force definition, the state round trip, thread independence and
// bit-for-bit resume on a coarse barrel phantom, and (ValidateRom) the ridge slope on a barrel
// phantom: for each yaw the roll of greatest f lies on the true axis, d(roll)/d(yaw) = a_y / a_z.
#include "sim/rom/rom_map.h"

#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <set>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "sim/rom/rom_files.h"
#include "sim/rom/rom_run.h"
#include "sim/run/run_files.h"
#include "sim/scene/scene.h"
#include "sim/scene/scene_file.h"
#include "sim/validation/screw_phantom.h"

namespace jointsynth {
namespace {

constexpr double kDeg = M_PI / 180.0;

RomGrid Grid(const std::string& a, const std::string& b) {
  Expected<RomAxis> x = ParseRomAxis(a), y = ParseRomAxis(b);
  EXPECT_TRUE(x.ok() && y.ok());
  Expected<RomGrid> g = MakeRomGrid(*x, *y);
  EXPECT_TRUE(g.ok());
  return *g;
}

TEST(RomAxis, ParsesFileUnitsAndRejectsBadText) {
  Expected<RomAxis> a = ParseRomAxis("yaw=-10:10:1");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->dof, Dof::kYaw);
  ASSERT_EQ(a->values.size(), 21u);
  EXPECT_DOUBLE_EQ(a->values.front(), -10 * kDeg);
  EXPECT_DOUBLE_EQ(a->values[10], 0.0);
  EXPECT_DOUBLE_EQ(a->values.back(), 10 * kDeg);
  Expected<RomAxis> d = ParseRomAxis("depth=2:-1:-0.5");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->values.size(), 7u);
  EXPECT_DOUBLE_EQ(d->values.back(), -1.0);
  EXPECT_EQ(RomAxisText(*a), "yaw=-10:10:1");
  for (const char* bad : {"yaw", "spin=0:1:1", "vertical=0:1:0.5", "yaw=0:1", "yaw=0:1:0", "yaw=0:1:-1",
                          "yaw=a:1:1", "yaw=0:1:1:2", "yaw=0:1e9:1e-3"}) {
    Expected<RomAxis> r = ParseRomAxis(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().field, "grid") << bad;
  }
  Expected<RomGrid> same = MakeRomGrid(*a, *a);
  ASSERT_FALSE(same.ok());
  EXPECT_EQ(same.error().field, "grid");
}

// Every node once; the first is nearest the initial pose; each node's seed is a 4-neighbour planned
// before it and one step closer to the first node than the node itself (checked against a
// breadth-first distance on the grid, computed independently here).
TEST(RomSweep, EveryNodeOnceSeededByANeighbourOneStepCloserToTheScan) {
  const RomGrid grid = Grid("yaw=-10:10:1", "roll=-5:5:1");
  PoseVector initial = PoseVector::Zero();
  initial[static_cast<int>(Dof::kYaw)] = 0.4 * kDeg;   // nearest yaw node: 0° (index 10)
  initial[static_cast<int>(Dof::kRoll)] = -2.6 * kDeg;  // nearest roll node: −3° (index 2)
  const std::vector<RomPlanEntry> plan = PlanSweep(grid, initial);
  ASSERT_EQ(static_cast<int>(plan.size()), 21 * 11);
  EXPECT_EQ(plan[0].i, 10);
  EXPECT_EQ(plan[0].j, 2);
  EXPECT_EQ(plan[0].seed, -1);
  std::set<std::pair<int, int>> seen;
  std::vector<int> distance(grid.nodes(), -1);
  std::deque<std::pair<int, int>> queue = {{10, 2}};
  distance[grid.Index(10, 2)] = 0;
  while (!queue.empty()) {
    auto [i, j] = queue.front();
    queue.pop_front();
    for (auto [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int a = i + di, b = j + dj;
      if (a < 0 || b < 0 || a >= grid.n0() || b >= grid.n1() || distance[grid.Index(a, b)] >= 0) continue;
      distance[grid.Index(a, b)] = distance[grid.Index(i, j)] + 1;
      queue.push_back({a, b});
    }
  }
  for (size_t k = 0; k < plan.size(); ++k) {
    const RomPlanEntry& e = plan[k];
    EXPECT_TRUE(seen.insert({e.i, e.j}).second) << "node planned twice";
    if (k == 0) continue;
    ASSERT_GE(e.seed, 0);
    ASSERT_LT(e.seed, static_cast<int>(k));
    const RomPlanEntry& s = plan[e.seed];
    EXPECT_EQ(std::abs(s.i - e.i) + std::abs(s.j - e.j), 1);
    EXPECT_EQ(e.seed_axis, s.i != e.i ? 0 : 1);
    EXPECT_EQ(distance[grid.Index(s.i, s.j)], distance[grid.Index(e.i, e.j)] - 1);
    if (e.j != plan[0].j) {
      EXPECT_EQ(e.seed_axis, 1) << "off the scanned row, the seed lies towards it";
    }
  }
}

RomNode FakeNode(int i, int j, bool feasible, double f) {
  RomNode n;
  n.i = i;
  n.j = j;
  n.record.measures.feasible = feasible;
  n.record.measures.f = f;
  return n;
}

// The region and boundary against the definition evaluated directly on a planted map.
TEST(RomRegion, MatchesTheDefinitionOnAPlantedMap) {
  const RomGrid grid = Grid("yaw=0:6:1", "roll=0:4:1");
  std::vector<RomNode> nodes;
  auto f_of = [](int i, int j) { return 10.0 - (i - 3) * (i - 3) - 2.0 * (j - 2) * (j - 2); };
  for (int j = grid.n1() - 1; j >= 0; --j)  // any order
    for (int i = 0; i < grid.n0(); ++i) nodes.push_back(FakeNode(i, j, !(i == 3 && j == 0), f_of(i, j)));
  const RomRegion r = FindRomRegion(grid, nodes, 0.5);
  ASSERT_TRUE(r.any_feasible);
  EXPECT_EQ(r.best_f, 10.0);
  EXPECT_EQ(r.best_index, grid.Index(3, 2));
  EXPECT_EQ(r.f_threshold, 5.0);
  int inside = 0;
  std::set<int> boundary;
  for (int i = 0; i < grid.n0(); ++i)
    for (int j = 0; j < grid.n1(); ++j) {
      const auto in = [&](int a, int b) {
        return a >= 0 && b >= 0 && a < 7 && b < 5 && !(a == 3 && b == 0) && f_of(a, b) >= 5.0;
      };
      EXPECT_EQ(r.inside[grid.Index(i, j)] != 0, in(i, j)) << i << "," << j;
      inside += in(i, j);
      if (in(i, j) && !(in(i - 1, j) && in(i + 1, j) && in(i, j - 1) && in(i, j + 1))) boundary.insert(grid.Index(i, j));
    }
  EXPECT_EQ(r.inside_count, inside);
  EXPECT_EQ(std::set<int>(r.boundary.begin(), r.boundary.end()), boundary);
  EXPECT_EQ(r.boundary.size(), boundary.size());
  // Extent: i with (i−3)² ≤ 5 at j = 2 → 1..5; j with 2(j−2)² ≤ 5 → 1..3 (degrees).
  EXPECT_NEAR(r.min[0] / kDeg, 1, 1e-12);
  EXPECT_NEAR(r.max[0] / kDeg, 5, 1e-12);
  EXPECT_NEAR(r.min[1] / kDeg, 1, 1e-12);
  EXPECT_NEAR(r.max[1] / kDeg, 3, 1e-12);
  std::vector<RomNode> none;
  for (const RomNode& n : nodes) none.push_back(FakeNode(n.i, n.j, false, 0));
  EXPECT_FALSE(FindRomRegion(grid, none, 0.5).any_feasible);
}

TEST(RomState, RoundTripsExactlyAndRejectsAnotherGrid) {
  const RomGrid grid = Grid("yaw=-1:1:1", "roll=-1:1:1");
  const std::vector<RomPlanEntry> plan = PlanSweep(grid, PoseVector::Zero());
  std::vector<RomNode> nodes;
  for (size_t k = 0; k < 5; ++k) {
    RomNode n = FakeNode(plan[k].i, plan[k].j, k != 2, 1.0 / 3.0 + k);
    n.record.step_value = grid.axes[1].values[n.j];
    n.record.measures.pose << 0.1 / 3, 0.2, 0.3, 1e-17, -0.5, std::sqrt(2.0);
    n.record.stop_reason = StepStop::kConverged;
    n.record.decision = StepDecision::kPolished;
    nodes.push_back(n);
  }
  RomJournal journal;
  const std::string journal_text = RomJournalText(nodes, &journal);
  EXPECT_EQ(journal.nodes, nodes.size());
  const std::string text = RomStateText(grid, journal);
  Expected<std::vector<RomNode>> back = ParseRomState(text, journal_text, grid, PoseVector::Zero(), "map");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ASSERT_EQ(back->size(), nodes.size());
  for (size_t k = 0; k < nodes.size(); ++k) {
    EXPECT_EQ((*back)[k].i, nodes[k].i);
    EXPECT_EQ((*back)[k].j, nodes[k].j);
    EXPECT_EQ((*back)[k].record.measures.f, nodes[k].record.measures.f);
    EXPECT_EQ((*back)[k].record.measures.pose, nodes[k].record.measures.pose);
    EXPECT_EQ((*back)[k].record.measures.feasible, nodes[k].record.measures.feasible);
  }
  Expected<std::vector<RomNode>> other =
      ParseRomState(text, journal_text, Grid("yaw=-1:1:0.5", "roll=-1:1:1"), PoseVector::Zero(), "map");
  ASSERT_FALSE(other.ok());
  EXPECT_EQ(other.error().field, "grid");
}

// The journal grows by a line per node and state.txt stays the same size; a line cut by a kill after
// the counted ones is dropped; an edited counted line or a state that counts more lines than the
// journal holds is refused; the older whole state (records after the grid line) still reads.
TEST(RomState, JournalLinesCountedByAConstantSizeState) {
  const RomGrid grid = Grid("yaw=-1:1:1", "roll=-1:1:1");
  const std::vector<RomPlanEntry> plan = PlanSweep(grid, PoseVector::Zero());
  std::vector<RomNode> nodes;
  for (size_t k = 0; k < 6; ++k) {
    RomNode n = FakeNode(plan[k].i, plan[k].j, true, 2.0 + k / 7.0);
    n.record.step_value = grid.axes[1].values[n.j];
    nodes.push_back(n);
  }
  RomJournal j3, j6;
  const std::vector<RomNode> first3(nodes.begin(), nodes.begin() + 3);
  const std::string journal3 = RomJournalText(first3, &j3), journal6 = RomJournalText(nodes, &j6);
  const std::string state3 = RomStateText(grid, j3), state6 = RomStateText(grid, j6);
  EXPECT_EQ(state3.size(), state6.size());  // one digit of node count either way
  EXPECT_GT(journal6.size(), journal3.size());
  // state3 with the longer journal (three more lines, the last cut): the first three count.
  Expected<std::vector<RomNode>> three =
      ParseRomState(state3, journal6.substr(0, journal6.size() - 9), grid, PoseVector::Zero(), "map");
  ASSERT_TRUE(three.ok()) << three.error().ToString();
  ASSERT_EQ(three->size(), 3u);
  EXPECT_EQ((*three)[2].record.measures.f, nodes[2].record.measures.f);
  // More counted than held, and a counted line edited.
  Expected<std::vector<RomNode>> short_journal = ParseRomState(state6, journal3, grid, PoseVector::Zero(), "map");
  ASSERT_FALSE(short_journal.ok());
  EXPECT_NE(short_journal.error().message.find("whole node lines"), std::string::npos) << short_journal.error().message;
  std::string edited = journal6;
  edited[edited.find('\n') + 5] = edited[edited.find('\n') + 5] == '1' ? '2' : '1';
  Expected<std::vector<RomNode>> bad = ParseRomState(state6, edited, grid, PoseVector::Zero(), "map");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("do not hash"), std::string::npos) << bad.error().message;
  // A state cut short fails on its own checksum.
  Expected<std::vector<RomNode>> cut =
      ParseRomState(state6.substr(0, state6.size() - 3), journal6, grid, PoseVector::Zero(), "map");
  ASSERT_FALSE(cut.ok());
  // The older format: "# grid ..." then the run state of every record.
  std::vector<StepRecord> records;
  for (const RomNode& n : nodes) records.push_back(n.record);
  const std::string old_state = "# grid " + RomAxisText(grid.axes[0]) + " " + RomAxisText(grid.axes[1]) + "\n" +
                                StateText(records);
  Expected<std::vector<RomNode>> old = ParseRomState(old_state, "", grid, PoseVector::Zero(), "map");
  ASSERT_TRUE(old.ok()) << old.error().ToString();
  EXPECT_EQ(old->size(), nodes.size());
}

std::filesystem::path WritePhantom(const ScrewPhantomOptions& o, const std::string& name) {
  Expected<ScrewPhantom> p = MakeScrewPhantom(o);
  EXPECT_TRUE(p.ok()) << p.error().ToString();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("jointsynth_rom_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  EXPECT_TRUE(WriteScrewPhantom(*p, dir, false).ok());
  return dir;
}

void ExpectSameNodes(const std::vector<RomNode>& a, const std::vector<RomNode>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].i, b[k].i);
    EXPECT_EQ(a[k].j, b[k].j);
    EXPECT_EQ(a[k].record.measures.feasible, b[k].record.measures.feasible) << k;
    EXPECT_EQ(a[k].record.measures.pose, b[k].record.measures.pose) << k;  // bit for bit
    EXPECT_EQ(a[k].record.measures.f, b[k].record.measures.f) << k;
    EXPECT_EQ(a[k].record.evaluations, b[k].record.evaluations) << k;
    EXPECT_EQ(a[k].record.decision, b[k].record.decision) << k;
  }
}

// A coarse barrel (h = 1 mm) and a 3 × 3 map: the same nodes with 1 and 2 threads, and a map
// interrupted after 4 nodes, written to state.txt, read back and resumed, equals the uninterrupted one.
TEST(RomMap, IndependentOfThreadsAndResumesBitForBit) {
  ScrewPhantomOptions o;
  o.voxel_mm = 1.0;
  const std::filesystem::path dir = WritePhantom(o, "resume");
  Expected<Scene> scene = LoadScene(dir / "scene.toml");
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const ContactModel model(*scene);
  const RomGrid grid = Grid("yaw=-4:4:4", "roll=-4:4:4");
  RomOptions options;
  options.threads = 1;
  const std::vector<RomNode> one = RunRomMap(model, grid, options);
  ASSERT_EQ(one.size(), 9u);
  int feasible = 0;
  for (const RomNode& n : one) {
    feasible += n.record.measures.feasible;
    // The grid DOFs are held at the node's values.
    EXPECT_EQ(n.record.measures.pose[static_cast<int>(Dof::kYaw)], grid.axes[0].values[n.i]);
    EXPECT_EQ(n.record.measures.pose[static_cast<int>(Dof::kRoll)], grid.axes[1].values[n.j]);
  }
  EXPECT_GE(feasible, 5);
  options.threads = 2;
  ExpectSameNodes(one, RunRomMap(model, grid, options));
  options.threads = 1;
  options.max_new_nodes = 4;
  const std::vector<RomNode> part = RunRomMap(model, grid, options);
  ASSERT_EQ(part.size(), 4u);
  ASSERT_TRUE(WriteRomFolder(dir / "map", *scene, grid, part, nullptr, RomInfo{}).ok());
  Expected<std::vector<RomNode>> read = ReadRomForResume(dir / "map", *scene, grid);
  ASSERT_TRUE(read.ok()) << read.error().ToString();
  options.max_new_nodes = -1;
  ExpectSameNodes(one, RunRomMap(model, grid, options, std::move(read).value()));
  // stop_requested stops before the next node the same way, and the map resumes from there.
  options.stop_requested = [&, calls = 0]() mutable { return ++calls > 3; };
  std::vector<RomNode> stopped = RunRomMap(model, grid, options);
  ASSERT_EQ(stopped.size(), 3u);
  options.stop_requested = nullptr;
  ExpectSameNodes(one, RunRomMap(model, grid, options, std::move(stopped)));
  // Another grid in the same folder is refused.
  Expected<std::vector<RomNode>> other = ReadRomForResume(dir / "map", *scene, Grid("yaw=-4:4:2", "roll=-4:4:4"));
  EXPECT_FALSE(other.ok());
  std::filesystem::remove_all(dir);
}

// The congruence criterion minimises the layer energy and has no f: a map of it is refused, naming the
// scene file and the key, instead of a map of f = 0 at every node.
TEST(RomMap, RefusesTheCongruenceCriterionNamingTheKey) {
  constexpr const char* kLayerScene = R"(version = 1
method = "robust"

[[body]]
name = "plate"
fixed = true
voxel_mm = 1.0
shape = { box = [20, 6, 20] }
center_mm = [0.0, 0.0, 0.0]

[[body]]
name = "ball"
voxel_mm = 1.0
shape = { ellipsoid = [6, 6, 6] }
center_mm = [0.0, 5.5, 0.0]

[motion]
step = "yaw"
from = -4.0
to = 4.0
by = 4.0
criterion = "congruence"

[congruence]
layer = "uniform"

[load]
direction = [0.0, -1.0, 0.0]
)";
  Expected<SceneSpec> spec = ParseSceneString(kLayerScene, "layer.toml");
  ASSERT_TRUE(spec.ok()) << spec.error().ToString();
  Expected<Scene> scene = BuildScene(*std::move(spec), 1);
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const Expected<RomRun> run = MapRangeOfMotion(*scene, Grid("yaw=-4:4:4", "roll=-4:4:4"), RomRunOptions{});
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.error().file, "layer.toml");
  EXPECT_EQ(run.error().field, "motion.criterion");
  EXPECT_NE(run.error().message.find("hamilton"), std::string::npos) << run.error().message;
}

// The ridge of best f over yaw × roll on a barrel (A = 42°, B = 16°): for each yaw the roll of
// greatest f (the parabola through the best node and its neighbours) lies on the line
// roll = (a_y / a_z)·yaw, a the true axis in the motion frame (= world: x horizontal, y vertical, z depth).
TEST(ValidateRom, BarrelRidgeSlopeIsTheAxisRatio) {
  ScrewPhantomOptions o;
  const std::filesystem::path dir = WritePhantom(o, "ridge");
  Expected<Scene> scene = LoadScene(dir / "scene.toml");
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const ContactModel model(*scene);
  const RomGrid grid = Grid("yaw=-4:4:2", "roll=-6:6:1");  // ridge roll ≈ ±3.7° at yaw ±4°
  RomOptions options;
  options.threads = 2;
  const std::vector<RomNode> nodes = RunRomMap(model, grid, options);
  const std::vector<const RomNode*> by = NodesByGridIndex(grid, nodes);
  const Eigen::Vector3d a = ScrewAxisDirection(o.inclination_deg * kDeg, o.deviation_deg * kDeg);
  const double expected = a.y() / a.z();
  std::vector<double> yaw, ridge;
  for (int i = 0; i < grid.n0(); ++i) {
    int best = -1;
    for (int j = 0; j < grid.n1(); ++j) {
      const PoseMeasures& m = by[grid.Index(i, j)]->record.measures;
      if (m.feasible && (best < 0 || m.f > by[grid.Index(i, best)]->record.measures.f)) best = j;
    }
    ASSERT_GT(best, 0) << "the ridge must lie inside the roll range";
    ASSERT_LT(best, grid.n1() - 1);
    const PoseMeasures& lo = by[grid.Index(i, best - 1)]->record.measures;
    const PoseMeasures& mid = by[grid.Index(i, best)]->record.measures;
    const PoseMeasures& hi = by[grid.Index(i, best + 1)]->record.measures;
    ASSERT_TRUE(lo.feasible && hi.feasible);
    const double h = grid.axes[1].by / kDeg;
    const double shift = 0.5 * h * (lo.f - hi.f) / (lo.f - 2 * mid.f + hi.f);
    yaw.push_back(grid.axes[0].values[i] / kDeg);
    ridge.push_back(grid.axes[1].values[best] / kDeg + shift);
    std::printf("yaw %+.1f deg: ridge roll %+.3f deg (best node %+.1f, f %.4f)\n", yaw.back(), ridge.back(),
                grid.axes[1].values[best] / kDeg, mid.f);
  }
  double my = 0, mr = 0;
  for (size_t k = 0; k < yaw.size(); ++k) {
    my += yaw[k] / yaw.size();
    mr += ridge[k] / yaw.size();
  }
  double sxy = 0, sxx = 0;
  for (size_t k = 0; k < yaw.size(); ++k) {
    sxy += (yaw[k] - my) * (ridge[k] - mr);
    sxx += (yaw[k] - my) * (yaw[k] - my);
  }
  const double slope = sxy / sxx;
  std::printf("ridge slope d(roll)/d(yaw) = %.4f, a_vertical / a_depth = %.4f (%.1f%% off)\n", slope, expected,
              100 * std::abs(slope / expected - 1));
  EXPECT_NEAR(slope, expected, 0.10 * expected);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace jointsynth
