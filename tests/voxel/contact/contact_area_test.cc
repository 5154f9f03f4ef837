// Tests voxel/contact/contact_area.h against the thesis's Tables 4 and 5 (docs/method.md#contact-area), hand-derived areas for
// larger cubes, and brute-force references (perimeter by neighbour count, intersection set by all
// pairs, counted cells from a full marching-cubes run) on random poses.
#include "voxel/contact/contact_area.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "voxel/geometry/marching_cubes.h"
#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

VoxelBody ShapeBody(ShapeSpec::Kind kind, const Eigen::Vector3d& size, const Eigen::Vector3d& centre_mm,
                    double h = 1.0, std::optional<Eigen::Vector3i> lattice = std::nullopt) {
  ShapeSpec s;
  s.kind = kind;
  s.size_vox = size;
  s.lattice = lattice;
  return VoxelBody("shape", MakeShapeGrid(s, h, centre_mm));
}

VoxelBody Cube(int n, double h = 1.0) {
  return ShapeBody(ShapeSpec::Kind::kBox, Eigen::Vector3d::Constant(n), {0, 0, 0}, h);
}

Eigen::Isometry3d Lift(double y_mm) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, y_mm, 0);
  return X;
}

// Area over `measured` placed at motion_M·X_WG against `other` placed at motion_O·X_WG.
ContactAreaResult Area(const VoxelBody& measured, const Eigen::Isometry3d& motion_M, const VoxelBody& other,
                       const Eigen::Isometry3d& motion_O, const ContactAreaOptions& options = {}) {
  const ContactSurface surface = ContactSurface::Build(measured, options);
  const Eigen::Isometry3d X_MO =
      (motion_M * measured.grid().X_WG()).inverse() * motion_O * other.grid().X_WG();
  ContactAreaScratch scratch;
  return ComputeContactArea(measured, surface, other, X_MO, scratch);
}

const Eigen::Isometry3d kIdentity = Eigen::Isometry3d::Identity();

// Thesis Table 4: two n³ cubes of unit voxels, the upper translated vertically; none: centres n + 1
// apart, touch: n, half: n/2, full: 0. Exact (the areas are sums of unit squares).
TEST(ContactArea, ThesisTable4) {
  const double expected[2][4] = {{0, 1, 6, 6}, {0, 4, 12, 24}};
  for (int n : {2, 3}) {
    const VoxelBody lower = Cube(n), upper = Cube(n);
    const double t[4] = {n + 1.0, 1.0 * n, n / 2.0, 0.0};
    for (int c = 0; c < 4; ++c) {
      SCOPED_TRACE("n = " + std::to_string(n) + ", column " + std::to_string(c));
      EXPECT_NEAR(Area(lower, kIdentity, upper, Lift(t[c])).area_mm2, expected[n - 2][c], 1e-12);
      // The configuration is symmetric: the same area over the upper (moving) body.
      EXPECT_NEAR(Area(upper, Lift(t[c]), lower, kIdentity).area_mm2, expected[n - 2][c], 1e-12);
    }
  }
}

// Larger n, derived by hand. Lower cube: voxel rows y = 0 … n−1; the upper's rows are shifted by t.
// The iso-1 surface runs through the outer centres, so only cells whose 4 inside corners lie in one
// face layer have area (1 each); edge and corner cells are degenerate (area 0).
//  - none (t = n + 1): the nearest centres are 2 apart, A = 0.
//  - touch (t = n): only the top layer y = n−1 is within 1 (exactly 1, inclusive): the (n−1)² top
//    cells count; side cells also have corners at y = n−2, not in K. A = (n−1)².
//  - half (t = n/2): the upper's centres directly above are at y' = y + n/2 + m (m ≥ 0); a lower row
//    y is within 1 when y ≥ n/2 − 1. Every surface voxel is in the perimeter, so K is the surface
//    voxels with y ≥ ⌈n/2 − 1⌉. Counted: the (n−1)² top cells; on each of the 4 sides the rows of
//    cells [y, y+1] with ⌈n/2 − 1⌉ ≤ y ≤ n − 2, i.e. ⌊n/2⌋ rows of n − 1 cells; and the bottom cells
//    only when the bottom row y = 0 is in K (n ≤ 2). A = (n−1)² + 4(n−1)⌊n/2⌋ + [n ≤ 2](n−1)².
//    (n = 2: 1 + 4 + 1 = 6 and n = 3: 4 + 8 = 12, as in Table 4.)
//  - full (t = 0): every perimeter voxel is in K: A = 6(n−1)².
TEST(ContactArea, LargerCubesMatchTheHandDerivation) {
  for (int n = 2; n <= 6; ++n) {
    const double m = n - 1;
    const double half = m * m + 4 * m * (n / 2) + (n <= 2 ? m * m : 0);
    const double expected[4] = {0, m * m, half, 6 * m * m};
    const double t[4] = {n + 1.0, 1.0 * n, n / 2.0, 0.0};
    const VoxelBody lower = Cube(n), upper = Cube(n);
    for (int c = 0; c < 4; ++c) {
      SCOPED_TRACE("n = " + std::to_string(n) + ", column " + std::to_string(c));
      EXPECT_NEAR(Area(lower, kIdentity, upper, Lift(t[c])).area_mm2, expected[c], 1e-12);
    }
  }
}

// docs/method.md#voxel-conventions: the 1e-9-voxel tolerance keeps exact touches at small h.
TEST(ContactArea, ExactTouchSurvivesSmallVoxels) {
  const double h = 0.1;
  const VoxelBody lower = Cube(4, h), upper = Cube(4, h);
  EXPECT_NEAR(Area(lower, kIdentity, upper, Lift(4 * h)).area_mm2, 9 * h * h, 1e-12);
  EXPECT_EQ(Area(lower, kIdentity, upper, Lift(4 * h + 1e-6)).area_mm2, 0.0);
}

// Thesis Table 5: a static cube {box = [9, 9, 9]} at 0 and a moving sphere {sphere = 7,
// lattice = [8, 7, 8]} centred at (0.5, 0, 0.5) mm, h = 1, raised by T. T = 9 gives 0 and 0; T = 8
// gives 5 over the cube (the 2×2 blocks inside the sphere's 12-voxel bottom layer, a 4×4 square less
// its corners) and 7.0 over the sphere (those 5 unit squares and 4 half squares at the cut corners).
TEST(ContactArea, ThesisTable5) {
  const VoxelBody cube = ShapeBody(ShapeSpec::Kind::kBox, {9, 9, 9}, {0, 0, 0});
  const VoxelBody sphere =
      ShapeBody(ShapeSpec::Kind::kSphere, {7, 7, 7}, {0.5, 0, 0.5}, 1.0, Eigen::Vector3i(8, 7, 8));
  auto over_cube = [&](double T) { return Area(cube, kIdentity, sphere, Lift(T)).area_mm2; };
  auto over_sphere = [&](double T) { return Area(sphere, Lift(T), cube, kIdentity).area_mm2; };
  EXPECT_EQ(over_cube(9), 0.0);
  EXPECT_EQ(over_sphere(9), 0.0);
  EXPECT_NEAR(over_cube(8), 5.0, 1e-12);
  EXPECT_NEAR(over_sphere(8), 7.0, 1e-12);
  // The later rows cannot be reproduced from the thesis's text (docs/method.md#contact-area); printed beside the
  // analytic areas of docs/method.md#contact-area: over the cube the disc π(3.5² − (T − 5)²), over the sphere the cap
  // 2π·3.5·(8.5 − T) (T = 8 included for comparison with the reproduced row).
  for (double T : {8.0, 7.0, 6.0, 5.0}) {
    std::printf("Table 5, T = %.0f: over the cube %6.2f (analytic %5.2f), over the sphere %6.2f (analytic %5.2f)\n",
                T, over_cube(T), std::numbers::pi * (3.5 * 3.5 - (T - 5) * (T - 5)), over_sphere(T),
                2 * std::numbers::pi * 3.5 * (8.5 - T));
  }
}

// ---- brute-force references -------------------------------------------------------------------

VoxelBody RandomBlob(std::mt19937& rng, const Eigen::Vector3i& dims, double h, int balls) {
  VoxelGrid g(dims, h);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector4d> b;
  for (int q = 0; q < balls; ++q)
    b.emplace_back(u(rng) * dims.x(), u(rng) * dims.y(), u(rng) * dims.z(), 2 + 3 * u(rng));
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i) {
        bool in = u(rng) < 0.02;  // some isolated specks
        for (const auto& ball : b) in = in || (Eigen::Vector3d(i, j, k) - ball.head<3>()).norm() <= ball.w();
        g.Set({i, j, k}, in);
      }
  g.Set({dims.x() / 2, dims.y() / 2, dims.z() / 2}, true);  // never empty
  return VoxelBody("blob", std::move(g));
}

std::set<int64_t> BrutePerimeter(const VoxelGrid& g, int neighbourhood) {
  std::set<int64_t> out;
  for (int k = 0; k < g.dims().z(); ++k)
    for (int j = 0; j < g.dims().y(); ++j)
      for (int i = 0; i < g.dims().x(); ++i) {
        if (!g.occupied(i, j, k)) continue;
        bool boundary = false;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int nonzero = (dx != 0) + (dy != 0) + (dz != 0);
              const bool counts = nonzero > 0 && (neighbourhood == 26 || (neighbourhood == 18 && nonzero <= 2) ||
                                                  (neighbourhood == 6 && nonzero == 1));
              if (counts && !g.occupied(i + dx, j + dy, k + dz)) boundary = true;
            }
        if (boundary) out.insert(g.LinearIndex(i, j, k));
      }
  return out;
}

// Every (M voxel, O voxel) pair, in M's grid frame mm.
std::set<int64_t> BruteIntersection(const VoxelGrid& m, const VoxelGrid& o, const Eigen::Isometry3d& X_MO,
                                    double field_vox) {
  std::vector<Eigen::Vector3d> centres;
  for (int k = 0; k < o.dims().z(); ++k)
    for (int j = 0; j < o.dims().y(); ++j)
      for (int i = 0; i < o.dims().x(); ++i)
        if (o.occupied(i, j, k)) centres.push_back(X_MO * o.VoxelCentre_G_mm({i, j, k}));
  std::set<int64_t> out;
  const double h = m.voxel_mm();
  for (int k = 0; k < m.dims().z(); ++k)
    for (int j = 0; j < m.dims().y(); ++j)
      for (int i = 0; i < m.dims().x(); ++i) {
        if (!m.occupied(i, j, k)) continue;
        const Eigen::Vector3d p = m.VoxelCentre_G_mm({i, j, k});
        for (const Eigen::Vector3d& c : centres)
          if ((c - p).norm() / h <= field_vox + 1e-9) {
            out.insert(m.LinearIndex(i, j, k));
            break;
          }
      }
  return out;
}

struct BruteArea {
  double area_mm2 = 0;
  int64_t cells = 0, intersection = 0, contact = 0;
  std::vector<int64_t> cell_ids;
};

BruteArea BruteContactArea(const VoxelBody& m, const VoxelBody& o, const Eigen::Isometry3d& X_MO,
                           const ContactAreaOptions& options) {
  const std::set<int64_t> perimeter = BrutePerimeter(m.grid(), options.perimeter);
  const std::set<int64_t> inter = BruteIntersection(m.grid(), o.grid(), X_MO, options.field_vox);
  std::set<int64_t> k;
  for (int64_t v : inter)
    if (perimeter.count(v)) k.insert(v);
  MarchingCubesOptions mc_options;
  mc_options.iso = options.iso;
  const MarchingCubesResult mc = RunMarchingCubes(m.grid(), mc_options);
  BruteArea out;
  out.intersection = static_cast<int64_t>(inter.size());
  out.contact = static_cast<int64_t>(k.size());
  for (const MarchingCubesCell& cell : mc.cells) {
    bool counted = true;
    for (int q = 0; q < 8; ++q) {
      if (!((cell.inside_corners >> q) & 1)) continue;
      const Eigen::Vector3i p = cell.cell_ijk + Eigen::Vector3i(q & 1, (q >> 1) & 1, (q >> 2) & 1);
      if (!k.count(m.grid().LinearIndex(p))) counted = false;
    }
    if (!counted) continue;
    out.area_mm2 += cell.area_mm2;
    ++out.cells;
    out.cell_ids.push_back(CellLinearIndex(m.grid().dims(), cell.cell_ijk));
  }
  return out;
}

Eigen::Isometry3d RandomPose(std::mt19937& rng, const VoxelBody& m, const VoxelBody& o) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  const Eigen::Vector3d com_M = m.grid().X_WG().inverse() * m.grid().CentreOfMass_W_mm();
  const Eigen::Vector3d com_O = o.grid().X_WG().inverse() * o.grid().CentreOfMass_W_mm();
  const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translate(com_M + dir * (2 + 5 * u(rng)) * m.voxel_mm());
  X.rotate(Eigen::AngleAxisd(u(rng) * std::numbers::pi, axis));
  X.translate(-com_O);
  return X;
}

TEST(ContactArea, PerimeterMatchesBruteForceNeighbourCount) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 4; ++trial) {
    const VoxelBody body = RandomBlob(rng, {12, 10, 11}, 0.6, 3);  // balls reach the grid boundary
    for (int nbh : {6, 18, 26}) {
      ContactAreaOptions options;
      options.perimeter = nbh;
      const ContactSurface s = ContactSurface::Build(body, options);
      const std::set<int64_t> expected = BrutePerimeter(body.grid(), nbh);
      EXPECT_EQ(s.perimeter_voxels(), static_cast<int64_t>(expected.size())) << "neighbourhood " << nbh;
      for (int k = -1; k <= 11; ++k)
        for (int j = -1; j <= 10; ++j)
          for (int i = -1; i <= 12; ++i) {
            const bool in_grid = body.grid().InBounds({i, j, k});
            EXPECT_EQ(s.IsPerimeter({i, j, k}), in_grid && expected.count(body.grid().LinearIndex(i, j, k)) > 0)
                << i << " " << j << " " << k << " neighbourhood " << nbh;
          }
    }
  }
}

TEST(ContactArea, IntersectionSetMatchesAllPairsOnRandomPoses) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 12; ++trial) {
    const VoxelBody m = RandomBlob(rng, {13, 12, 11}, 0.8, 3);
    const VoxelBody o = RandomBlob(rng, {10, 12, 9}, 0.8, 2);
    const Eigen::Isometry3d X_MO = RandomPose(rng, m, o);
    for (double field : {1.0, 1.5, 0.7}) {
      ContactAreaOptions options;
      options.field_vox = field;
      const ContactSurface s = ContactSurface::Build(m, options);
      ContactAreaScratch scratch;
      const std::vector<int64_t> got = ComputeIntersectionSet(m, s, o, X_MO, scratch);
      const std::set<int64_t> want = BruteIntersection(m.grid(), o.grid(), X_MO, field);
      EXPECT_EQ(got, std::vector<int64_t>(want.begin(), want.end())) << "trial " << trial << " field " << field;
    }
  }
}

TEST(ContactArea, AreaMatchesBruteForceOnRandomPoses) {
  std::mt19937 rng(23);
  int nonzero = 0;
  for (int trial = 0; trial < 16; ++trial) {
    const VoxelBody m = RandomBlob(rng, {14, 12, 12}, 0.5, 3);
    const VoxelBody o = RandomBlob(rng, {11, 10, 12}, 0.5, 3);
    const Eigen::Isometry3d X_MO = RandomPose(rng, m, o);
    ContactAreaOptions options;
    options.perimeter = (trial % 3 == 0) ? 6 : (trial % 3 == 1 ? 18 : 26);
    options.field_vox = trial % 2 ? 1.0 : 1.3;
    options.iso = trial % 4 == 3 ? 0.5 : 1.0;
    const ContactSurface s = ContactSurface::Build(m, options);
    ContactAreaScratch scratch;
    const ContactAreaResult r = ComputeContactArea(m, s, o, X_MO, scratch);
    const BruteArea b = BruteContactArea(m, o, X_MO, options);
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_NEAR(r.area_mm2, b.area_mm2, 1e-9 * (1 + b.area_mm2));
    EXPECT_EQ(r.cells_counted, b.cells);
    EXPECT_EQ(r.intersection_voxels, b.intersection);
    EXPECT_EQ(r.contact_voxels, b.contact);
    EXPECT_EQ(ComputeContactCells(m, s, o, X_MO, scratch), b.cell_ids);
    EXPECT_LE(r.voxels_visited, o.voxel_count());
    nonzero += b.area_mm2 > 0;
  }
  EXPECT_GE(nonzero, 10);  // the poses do produce contact
}

TEST(ContactArea, MasksThatSkipNothingReachableChangeNothing) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 4; ++trial) {
    const VoxelBody m = RandomBlob(rng, {20, 16, 18}, 0.5, 5);
    const VoxelBody o = RandomBlob(rng, {30, 20, 20}, 0.5, 8);  // 4×3×3 bricks
    const Eigen::Isometry3d X_MO = RandomPose(rng, m, o);
    const ContactSurface s = ContactSurface::Build(m);
    ContactAreaScratch scratch;
    const ContactAreaResult plain = ComputeContactArea(m, s, o, X_MO, scratch);
    const size_t nb = o.bricks().bricks().size();
    const std::vector<uint8_t> ones(nb, 1);
    const ContactAreaResult masked = ComputeContactArea(m, s, o, X_MO, scratch, ones);
    EXPECT_EQ(masked.area_mm2, plain.area_mm2);  // bitwise
    EXPECT_EQ(masked.cells_counted, plain.cells_counted);
    EXPECT_EQ(masked.intersection_voxels, plain.intersection_voxels);
    // Cull every brick that alone reaches nothing (found by single-brick masks).
    std::vector<uint8_t> cull(nb, 0);
    int culled = 0;
    for (size_t b = 0; b < nb; ++b) {
      std::vector<uint8_t> only(nb, 0);
      only[b] = 1;
      cull[b] = !ComputeIntersectionSet(m, s, o, X_MO, scratch, only).empty();
      culled += !cull[b];
    }
    const ContactAreaResult culled_result = ComputeContactArea(m, s, o, X_MO, scratch, cull);
    EXPECT_EQ(culled_result.area_mm2, plain.area_mm2);  // bitwise
    EXPECT_EQ(culled_result.cells_counted, plain.cells_counted);
    EXPECT_EQ(culled_result.intersection_voxels, plain.intersection_voxels);
    EXPECT_EQ(culled_result.contact_voxels, plain.contact_voxels);
    EXPECT_LE(culled_result.voxels_visited, plain.voxels_visited);
    std::printf("trial %d: %d of %zu bricks culled, area %.6f\n", trial, culled, nb, plain.area_mm2);
  }
}

TEST(ContactArea, ScratchIsReusableAcrossBodies) {
  std::mt19937 rng(8);
  const VoxelBody a = RandomBlob(rng, {12, 12, 12}, 0.5, 3);
  const VoxelBody b = RandomBlob(rng, {17, 9, 14}, 0.5, 3);
  const Eigen::Isometry3d X_AB = RandomPose(rng, a, b), X_BA = X_AB.inverse();
  const ContactSurface sa = ContactSurface::Build(a), sb = ContactSurface::Build(b);
  ContactAreaScratch shared, fresh1, fresh2;
  const double a1 = ComputeContactArea(a, sa, b, X_AB, shared).area_mm2;
  const double b1 = ComputeContactArea(b, sb, a, X_BA, shared).area_mm2;
  const double a2 = ComputeContactArea(a, sa, b, X_AB, shared).area_mm2;
  EXPECT_EQ(a1, ComputeContactArea(a, sa, b, X_AB, fresh1).area_mm2);
  EXPECT_EQ(b1, ComputeContactArea(b, sb, a, X_BA, fresh2).area_mm2);
  EXPECT_EQ(a1, a2);
}

// One shared ContactSurface, one scratch per thread: concurrent evaluations give the serial results.
TEST(ContactArea, ConcurrentEvaluationsShareOneSurface) {
  std::mt19937 rng(41);
  const VoxelBody m = RandomBlob(rng, {16, 14, 14}, 0.5, 4);
  const VoxelBody o = RandomBlob(rng, {12, 12, 12}, 0.5, 3);
  const ContactSurface s = ContactSurface::Build(m);
  std::vector<Eigen::Isometry3d> poses;
  for (int q = 0; q < 64; ++q) poses.push_back(RandomPose(rng, m, o));
  std::vector<double> serial(poses.size()), parallel(poses.size());
  ContactAreaScratch scratch;
  for (size_t q = 0; q < poses.size(); ++q) serial[q] = ComputeContactArea(m, s, o, poses[q], scratch).area_mm2;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      ContactAreaScratch own;
      for (size_t q = t; q < poses.size(); q += 4) parallel[q] = ComputeContactArea(m, s, o, poses[q], own).area_mm2;
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(parallel, serial);
}

TEST(ContactArea, FarApartIsZeroWithNothingVisited) {
  const VoxelBody lower = Cube(5), upper = Cube(5);
  const ContactAreaResult r = Area(lower, kIdentity, upper, Lift(40));
  EXPECT_EQ(r.area_mm2, 0.0);
  EXPECT_EQ(r.intersection_voxels, 0);
  EXPECT_EQ(r.voxels_visited, 0);  // the only brick's bounding sphere misses the lower cube
}

TEST(ContactArea, PatchMeshesMatchTheArea) {
  std::mt19937 rng(31);
  const VoxelBody m = RandomBlob(rng, {14, 12, 12}, 0.5, 3);
  const VoxelBody o = RandomBlob(rng, {11, 10, 12}, 0.5, 3);
  const Eigen::Isometry3d X_MO = RandomPose(rng, m, o);
  const ContactSurface s = ContactSurface::Build(m);
  ContactAreaScratch scratch;
  const ContactAreaResult r = ComputeContactArea(m, s, o, X_MO, scratch);
  const ContactPatchMeshes meshes = BuildContactPatchMeshes(m, s, o, X_MO);
  EXPECT_GT(r.area_mm2, 0);
  EXPECT_NEAR(meshes.area_mm2, r.area_mm2, 1e-9 * r.area_mm2);
  double patch_area = 0;
  for (const auto& t : meshes.patch.triangles) {
    const auto& P = meshes.patch.vertices;
    patch_area += 0.5 * (P[t[1]] - P[t[0]]).cross(P[t[2]] - P[t[0]]).norm();
  }
  EXPECT_NEAR(patch_area, r.area_mm2, 1e-9 * r.area_mm2);
  ASSERT_EQ(meshes.surface.vertex_scalar.size(), meshes.surface.vertices.size());
  int64_t ones = 0;
  for (float v : meshes.surface.vertex_scalar) {
    EXPECT_TRUE(v == 0.0f || v == 1.0f);
    ones += v == 1.0f;
  }
  EXPECT_EQ(ones, static_cast<int64_t>(meshes.patch.vertices.size()));
}

TEST(ContactArea, OptionChecksNameTheField) {
  ContactAreaOptions o;
  EXPECT_FALSE(CheckContactAreaOptions(o).has_value());
  o.perimeter = 8;
  ASSERT_TRUE(CheckContactAreaOptions(o).has_value());
  EXPECT_NE(CheckContactAreaOptions(o)->find("perimeter"), std::string::npos);
  o = {};
  o.iso = 0;
  ASSERT_TRUE(CheckContactAreaOptions(o).has_value());
  EXPECT_NE(CheckContactAreaOptions(o)->find("iso"), std::string::npos);
  o = {};
  o.field_vox = -1;
  ASSERT_TRUE(CheckContactAreaOptions(o).has_value());
  EXPECT_NE(CheckContactAreaOptions(o)->find("field_vox"), std::string::npos);
}

}  // namespace
}  // namespace jointsynth
