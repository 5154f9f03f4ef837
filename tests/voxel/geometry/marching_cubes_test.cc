// Tests voxel/geometry/marching_cubes.h: closed and consistently oriented output on every case, on random
// blobs and on smooth fields; exact areas on boxes (docs/method.md#contact-area.5); the measured bias on spheres.
#include "voxel/geometry/marching_cubes.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

// Closed and consistently oriented: every directed edge (a, b) occurs exactly once, and so does its
// reverse (b, a). Then every undirected edge is shared by exactly two triangles, in opposite order.
::testing::AssertionResult ClosedAndOriented(const TriangleMesh& mesh) {
  std::map<std::pair<int32_t, int32_t>, int> directed;
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return ::testing::AssertionFailure() << "repeated vertex";
    for (int q = 0; q < 3; ++q) ++directed[{t[q], t[(q + 1) % 3]}];
  }
  for (const auto& [edge, count] : directed) {
    if (count != 1)
      return ::testing::AssertionFailure() << "edge " << edge.first << "-" << edge.second << " used " << count
                                           << " times in one direction";
    auto reverse = directed.find({edge.second, edge.first});
    if (reverse == directed.end())
      return ::testing::AssertionFailure() << "edge " << edge.first << "-" << edge.second << " is a border";
  }
  return ::testing::AssertionSuccess();
}

// Volume enclosed (divergence theorem): positive when the normals point outwards.
double SignedVolume(const TriangleMesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles)
    v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]])) / 6.0;
  return v;
}

double MeshArea(const TriangleMesh& mesh) {
  double a = 0;
  for (const auto& t : mesh.triangles)
    a += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm();
  return a;
}

MarchingCubesOptions Iso(double iso) {
  MarchingCubesOptions o;
  o.iso = iso;
  return o;
}

TEST(MarchingCubesTable, SimpleCasesHaveTheClassicTriangleCounts) {
  EXPECT_EQ(MarchingCubesTableCase(0).triangle_count, 0);
  EXPECT_EQ(MarchingCubesTableCase(255).triangle_count, 0);
  EXPECT_EQ(MarchingCubesTableCase(1 << 5).triangle_count, 1);                        // one corner
  EXPECT_EQ(MarchingCubesTableCase(0b11).triangle_count, 2);                          // one edge
  EXPECT_EQ(MarchingCubesTableCase(0x0f).triangle_count, 2);                          // one face
  EXPECT_EQ(MarchingCubesTableCase((1 << 0) | (1 << 7)).triangle_count, 2);           // body diagonal
  EXPECT_EQ(MarchingCubesTableCase((1 << 0) | (1 << 1) | (1 << 2)).triangle_count, 3);  // L on a face
  // Complement: one corner *outside* is one triangle too.
  EXPECT_EQ(MarchingCubesTableCase(255 & ~(1 << 3)).triangle_count, 1);
}

// Every one of the 256 configurations, alone on a 2×2×2 lattice inside the zero padding, must close.
TEST(MarchingCubes, EveryCaseAloneIsClosedAndOutward) {
  for (int c = 1; c < 256; ++c) {
    std::vector<uint8_t> v(8);
    for (int q = 0; q < 8; ++q) v[q] = (c >> q) & 1;  // corner q = lattice point (q&1, q>>1&1, q>>2&1)
    for (double iso : {0.5, 1.0}) {
      SCOPED_TRACE("case " + std::to_string(c) + " iso " + std::to_string(iso));
      const MarchingCubesResult r = RunMarchingCubes({2, 2, 2}, v, 1.0, Iso(iso));
      EXPECT_TRUE(ClosedAndOriented(r.mesh));
      if (iso == 0.5) {
        EXPECT_GT(SignedVolume(r.mesh), 1e-3);
      } else {
        EXPECT_GT(SignedVolume(r.mesh), -1e-12);
      }
    }
  }
}

TEST(MarchingCubes, RandomBlobsAreClosedAndOriented) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3i dims(9 + trial % 4, 10, 8 + trial % 3);
    std::vector<uint8_t> v(dims.prod());
    std::bernoulli_distribution coin(0.3 + 0.02 * trial);
    for (auto& x : v) x = coin(rng);
    for (double iso : {1.0, 0.5, 0.2}) {
      SCOPED_TRACE("trial " + std::to_string(trial) + " iso " + std::to_string(iso));
      const MarchingCubesResult r = RunMarchingCubes(dims, v, 0.7, Iso(iso));
      EXPECT_TRUE(ClosedAndOriented(r.mesh));
      EXPECT_GE(SignedVolume(r.mesh), -1e-9);
      // The per-cell view: sum of cell areas is the mesh area, and each cell's case is its corners'.
      double cell_sum = 0;
      for (const MarchingCubesCell& cell : r.cells) {
        cell_sum += cell.area_mm2;
        int case_index = 0;
        for (int q = 0; q < 8; ++q) {
          const Eigen::Vector3i p = cell.cell_ijk + Eigen::Vector3i(q & 1, (q >> 1) & 1, (q >> 2) & 1);
          const bool in = (p.array() >= 0).all() && (p.array() < dims.array()).all() &&
                          v[p.x() + dims.x() * (p.y() + dims.y() * p.z())] >= iso;
          case_index |= in << q;
        }
        EXPECT_EQ(cell.inside_corners, case_index);
        EXPECT_NEAR(cell.area_mm2, BinaryCellArea_vox2(case_index, iso) * 0.49, 1e-12);
      }
      EXPECT_NEAR(cell_sum, MeshArea(r.mesh), 1e-9);
      EXPECT_NEAR(r.area_mm2, cell_sum, 1e-9);
    }
  }
}

// A smooth field: a sum of seeded Gaussian bumps, thresholded at a non-trivial iso.
TEST(MarchingCubes, SmoothFieldAtNonTrivialIsoIsClosedAndOriented) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> pos(4, 16), width(1.5, 3.5);
  const Eigen::Vector3i dims(20, 20, 20);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<Eigen::Vector4d> bumps;
    for (int b = 0; b < 6; ++b) bumps.emplace_back(pos(rng), pos(rng), pos(rng), width(rng));
    std::vector<float> f(dims.prod());
    for (int k = 0; k < dims.z(); ++k)
      for (int j = 0; j < dims.y(); ++j)
        for (int i = 0; i < dims.x(); ++i) {
          double s = 0;
          for (const auto& b : bumps)
            s += std::exp(-(Eigen::Vector3d(i, j, k) - b.head<3>()).squaredNorm() / (b.w() * b.w()));
          f[i + dims.x() * (j + dims.y() * k)] = static_cast<float>(s);
        }
    for (double iso : {0.37, 0.61}) {
      const MarchingCubesResult r = RunMarchingCubes(dims, f, 1.0, Iso(iso));
      EXPECT_FALSE(r.mesh.triangles.empty());
      EXPECT_TRUE(ClosedAndOriented(r.mesh));
      EXPECT_GT(SignedVolume(r.mesh), 0);
    }
  }
}

// On a smooth field MC converges to the true surface: a cone field 10 − |p − c| at iso 10 − R is a
// sphere of radius R. At R = 6 voxels the chord error is O(1/R²) of the area: a few tenths of a
// per cent, so 1.5% is a generous bound (and far tighter than the binary field's 5% bias).
TEST(MarchingCubes, SmoothSphereFieldGivesTheSphereArea) {
  const Eigen::Vector3i dims(17, 17, 17);
  const Eigen::Vector3d c(8.3, 7.9, 8.1);
  const double R = 6.0;
  std::vector<float> f(dims.prod());
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i)
        f[i + dims.x() * (j + dims.y() * k)] = static_cast<float>(10.0 - (Eigen::Vector3d(i, j, k) - c).norm());
  const double h = 0.5;
  const MarchingCubesResult r = RunMarchingCubes(dims, f, h, Iso(10.0 - R));
  EXPECT_TRUE(ClosedAndOriented(r.mesh));
  const double area = 4 * std::numbers::pi * R * R * h * h;
  const double volume = 4.0 / 3.0 * std::numbers::pi * R * R * R * h * h * h;
  EXPECT_NEAR(r.area_mm2 / area, 1.0, 0.015);
  // The volume is low by more: the cone field is concave, so linear interpolation puts every vertex
  // inside the sphere (by up to 1/(8(R − 1)) ≈ 0.025 voxel, 3·0.025/6 ≈ 1.3% of the volume), and the
  // chords cut inside too. Measured 0.983.
  EXPECT_NEAR(SignedVolume(r.mesh) / volume, 1.0, 0.025);
  EXPECT_LT(SignedVolume(r.mesh), volume);
  // Interpolated vertices lie near the sphere: along a lattice edge |p − c| is not linear, and linear
  // interpolation errs by at most L²·max|f''|/8 = 1/(8(R − 1)) voxel (L = 1, |f''| ≤ 1/distance).
  for (const Eigen::Vector3d& p : r.mesh.vertices)
    EXPECT_NEAR((p / h - c).norm(), R, 1.0 / (8 * (R - 1)));
}

// docs/method.md#contact-area.5: the iso-surface runs through voxel centres, so a whole n³ cube has area 6(n−1)² and
// encloses (n−1)³. Checked for boxes inside a larger grid, and filling their whole grid (padding).
TEST(MarchingCubes, AxisAlignedBoxIsExact) {
  for (int n = 1; n <= 6; ++n)
    for (bool fill_grid : {false, true}) {
      const int m = fill_grid ? n : n + 4;
      VoxelGrid g(Eigen::Vector3i(m, m + 1, m), 0.5);
      if (fill_grid) g = VoxelGrid(Eigen::Vector3i(n, n, n), 0.5);
      const int o = fill_grid ? 0 : 2;
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) g.Set({o + i, o + j, o + k}, true);
      const MarchingCubesResult r = RunMarchingCubes(g);
      SCOPED_TRACE("n = " + std::to_string(n) + (fill_grid ? " filling its grid" : ""));
      EXPECT_TRUE(ClosedAndOriented(r.mesh));
      EXPECT_NEAR(r.area_mm2, 6.0 * (n - 1) * (n - 1) * 0.25, 1e-12);
      EXPECT_NEAR(SignedVolume(r.mesh), std::pow(n - 1, 3) * 0.125, 1e-12);
      // Every vertex is an occupied voxel centre ijk·h (grid-frame convention of voxel/base/grid.h).
      for (const Eigen::Vector3d& p : r.mesh.vertices) {
        const Eigen::Vector3d ijk = p / 0.5;
        const Eigen::Vector3i q = ijk.array().round().cast<int>();
        EXPECT_NEAR((ijk - q.cast<double>()).norm(), 0, 1e-12);
        EXPECT_TRUE(g.occupied(q));
      }
    }
}

TEST(MarchingCubes, BoxAtIsoOneHalfIsChamfered) {
  // At iso ½ every vertex is half-way between an outer centre and the padding, so the surface is the
  // box [−½, n − ½]³ with its edges and corners cut off by planes through edge midpoints:
  //  - face cells (4 inside corners): unit squares, 6(n−1)² of them;
  //  - edge cells (2 inside corners): a strip √½ wide and 1 long, 12(n−1) of them; each removes a
  //    right prism of cross-section ⅛ (legs ½);
  //  - corner cells (1 inside corner): an equilateral triangle of side √½, area √3/8, 8 of them; each
  //    keeps a tetrahedron (½)³/6 = 1/48 of the ⅛ cube, removing 5/48.
  const int n = 4;
  VoxelGrid g(Eigen::Vector3i(n, n, n), 1.0);
  g.mutable_occupancy().assign(n * n * n, 1);
  const MarchingCubesResult r = RunMarchingCubes(g, Iso(0.5));
  EXPECT_TRUE(ClosedAndOriented(r.mesh));
  EXPECT_NEAR(r.area_mm2, 6.0 * (n - 1) * (n - 1) + 12.0 * (n - 1) * std::sqrt(0.5) + std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(SignedVolume(r.mesh), n * n * n - 12.0 * (n - 1) / 8.0 - 8.0 * 5.0 / 48.0, 1e-12);
}

// The measured bias of MC on a voxelised sphere's 0/1 field at iso 1 (stated in the header).
// Measured (ratio A / 4πr², r = the sphere's radius in voxels, h = 1):
//   r =    8      12      16      24      32      48      64      96      128
//       1.0191  1.0179  1.0474  1.0560  1.0687  1.0762  1.0832  1.0858  1.0881
// It does not converge to 1. The staircase of the lattice is polygonised, not smoothed, which adds
// area (≈ +9% at large r). The iso-1 surface also runs through the outer voxel centres, inside the
// sphere, by about 0.3 voxel on average, which takes off ≈ 2·0.3/r. A fit k(1 − 2δ/r) to r = 64 and
// 128 gives k ≈ 1.093, δ ≈ 0.29.
double SphereRatio(int r) {
  ShapeSpec s;
  s.kind = ShapeSpec::Kind::kSphere;
  s.size_vox = Eigen::Vector3d::Constant(2 * r);
  const MarchingCubesResult mc = RunMarchingCubes(MakeShapeGrid(s, 1.0, {0, 0, 0}));
  const double ratio = mc.area_mm2 / (4 * std::numbers::pi * r * r);
  std::printf("sphere r = %3d voxels: area / 4πr² = %.4f\n", r, ratio);
  return ratio;
}

// Unit-sized: the ratio's increments shrink as r doubles, and it sits several per cent above 1.
TEST(MarchingCubes, SphereAreaBiasSettlesAboveOne) {
  const double r16 = SphereRatio(16), r32 = SphereRatio(32), r64 = SphereRatio(64);
  EXPECT_GT(r32 - r16, 0);
  EXPECT_GT(r64 - r32, 0);
  EXPECT_LT(r64 - r32, r32 - r16);
  EXPECT_GT(r64, 1.05);
  EXPECT_LT(r64, 1.12);
}

// The long version (a few seconds): from r = 64 to 128 the ratio moves by less than 0.5% per step.
TEST(ValidateMarchingCubes, SphereAreaBiasStabilises) {
  const double r64 = SphereRatio(64), r96 = SphereRatio(96), r128 = SphereRatio(128);
  EXPECT_NEAR(r96, r64, 0.005);
  EXPECT_NEAR(r128, r96, 0.005);
  EXPECT_GT(r128, 1.07);
  EXPECT_LT(r128, 1.11);
}

}  // namespace
}  // namespace jointsynth
