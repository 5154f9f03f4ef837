// Tests sim/rom/rom_page.h, a map's index.html: on a planted map whose region, edge contacts and
// search outcomes the test knows by construction, the trust panel's counts and verdicts, the region's
// numbers, and the boundary table in the joint coordinates (a pure yaw on the default anatomy, a left
// foot with anterior +z, is an eversion of the same angle: docs/coordinates.md).
#include "sim/rom/rom_page.h"

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "sim/scene/scene.h"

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

// yaw 0..6 × roll −2..2 (degrees), f = 10 − (i−3)² − 2(j−2)²: at threshold 0.5 the region is
// i = 1..5 at j = 2 and narrower above and below, inside the grid; `stalled` nodes end
// line_search_stalled, node (3, 0) is infeasible.
std::vector<RomNode> PlantedNodes(const RomGrid& grid, double (*f_of)(int, int), int stalled) {
  std::vector<RomNode> nodes;
  for (int i = 0; i < grid.n0(); ++i)
    for (int j = 0; j < grid.n1(); ++j) {
      RomNode n;
      n.i = i;
      n.j = j;
      PoseMeasures& m = n.record.measures;
      m.feasible = !(i == 3 && j == 0);
      m.f = f_of(i, j);
      m.pose[static_cast<int>(Dof::kYaw)] = grid.axes[0].values[i];
      m.pose[static_cast<int>(Dof::kRoll)] = grid.axes[1].values[j];
      n.record.stop_reason = !m.feasible ? StepStop::kInfeasible
                             : stalled-- > 0 ? StepStop::kLineSearchStalled
                                             : StepStop::kConverged;
      nodes.push_back(n);
    }
  return nodes;
}

double Centred(int i, int j) { return 10.0 - (i - 3) * (i - 3) - 2.0 * (j - 2) * (j - 2); }
double AtYawZero(int i, int j) { return 10.0 - i * i - 2.0 * (j - 2) * (j - 2); }  // best at i = 0: the edge

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(RomPage, RegionAtTheGridEdgeIsFoundPerAxis) {
  const RomGrid grid = Grid("yaw=0:6:1", "roll=-2:2:1");
  const RomRegion inside = FindRomRegion(grid, PlantedNodes(grid, Centred, 0), 0.5);
  EXPECT_EQ(RomRegionAtGridEdge(grid, inside), 0);
  // f ≥ 5 with i² + 2(j−2)² ≤ 5: i = 0 is inside, i = 6 is not; j reaches 1..3 only.
  const RomRegion edge = FindRomRegion(grid, PlantedNodes(grid, AtYawZero, 0), 0.5);
  EXPECT_EQ(RomRegionAtGridEdge(grid, edge), 1);
  // A threshold low enough for every feasible node: both axes.
  const RomRegion all = FindRomRegion(grid, PlantedNodes(grid, Centred, 0), 1e-6);
  EXPECT_EQ(RomRegionAtGridEdge(grid, all), 3);
}

TEST(RomPage, TrustPanelCountsNodesSearchesAndTheEdge) {
  const RomGrid grid = Grid("yaw=0:6:1", "roll=-2:2:1");
  const std::vector<RomNode> nodes = PlantedNodes(grid, AtYawZero, 5);
  const RomRegion region = FindRomRegion(grid, nodes, 0.5);
  const std::vector<TrustItem> items = RomTrustItems(grid, nodes, &region);
  ASSERT_EQ(items.size(), 3u);
  // 7 × 5 = 35 nodes, one infeasible; 5 stalled of the 34 feasible.
  EXPECT_EQ(items[0].level, Trust::kGood);
  EXPECT_TRUE(Has(items[0].detail, "35 of 35 nodes solved, 34 of them feasible")) << items[0].detail;
  EXPECT_EQ(items[1].level, Trust::kCaution);
  EXPECT_TRUE(Has(items[1].detail, "29 of 34 feasible nodes converged; 5 ended <code>line_search_stalled</code>"))
      << items[1].detail;
  EXPECT_EQ(items[2].level, Trust::kCaution);
  EXPECT_TRUE(Has(items[2].detail, "reaches the grid's edge along yaw,")) << items[2].detail;
  // Incomplete: 10 nodes, no region.
  const std::vector<RomNode> part(nodes.begin(), nodes.begin() + 10);
  const std::vector<TrustItem> partial = RomTrustItems(grid, part, nullptr);
  EXPECT_EQ(partial[0].level, Trust::kCaution);
  EXPECT_TRUE(Has(partial[0].detail, "10 of 35 nodes solved")) << partial[0].detail;
  EXPECT_TRUE(Has(partial[2].detail, "incomplete"));
}

TEST(RomPage, PageShowsTheRegionAndTheBoundaryInJointCoordinates) {
  Expected<Scene> scene = LoadScene(std::filesystem::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "two_cubes.toml");
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const RomGrid grid = Grid("yaw=0:6:1", "roll=-2:2:1");
  const std::vector<RomNode> nodes = PlantedNodes(grid, Centred, 0);
  const RomRegion region = FindRomRegion(grid, nodes, 0.5);
  RomInfo info;
  info.complete = true;
  const std::string html = RomIndexHtml(*scene, grid, nodes, &region, info, [](const std::string& rel) {
    return rel == "f.svg" || rel == "rom.csv";
  });
  // The default anatomy (superior +y, anterior +z, medial −x) is a left foot. Yaw turns about +z =
  // anterior; inversion turns superior (+y) towards lateral (+x), i.e. about −z: +yaw everts. Roll
  // turns about +y = superior; internal rotation turns anterior (+z) towards medial (−x), i.e. about
  // −y: +roll rotates externally.
  EXPECT_TRUE(Has(html, "yaw = eversion (+) / inversion (deg) 0 to 6 by 1 deg")) << html;
  EXPECT_TRUE(Has(html, "roll = external rotation (+) / internal rotation (deg) -2 to 2 by 1 deg"));
  EXPECT_TRUE(Has(html, "left side"));
  // Best f 10 at (3, 2) = yaw 3, roll 0; threshold 5; extent yaw 1..5, roll −1..1 (2(j−2)² ≤ 5).
  EXPECT_TRUE(Has(html, "10 mm at yaw 3, roll 0")) << html;
  EXPECT_TRUE(Has(html, "f &ge; 5 mm (0.5 &times; best)"));
  EXPECT_TRUE(Has(html, "1 &hellip; 5 deg"));
  EXPECT_TRUE(Has(html, "-1 &hellip; 1 deg"));
  EXPECT_TRUE(Has(html, "lies inside the grid on every side"));
  // The boundary node yaw 5, roll 0: f = 10 − 4 = 6, a pure 5° yaw = 5° of eversion: INV −5.
  EXPECT_TRUE(Has(html, "<td>5</td><td>0</td><td>6.00</td><td>0.00</td><td>-5.00</td><td>0.00</td>")) << html;
  // Only the files that exist are linked or shown.
  EXPECT_TRUE(Has(html, "<img src=\"f.svg\""));
  EXPECT_FALSE(Has(html, "feasible.svg"));
  EXPECT_TRUE(Has(html, "<a href=\"rom.csv\">"));
  EXPECT_FALSE(Has(html, "<a href=\"rom.json\">"));
}

}  // namespace
}  // namespace jointsynth
