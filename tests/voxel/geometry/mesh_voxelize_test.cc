#include "voxel/geometry/mesh_voxelize.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "voxel/geometry/mesh_io.h"
#include "tests/real_data.h"
#include "tests/voxel/geometry/mesh_fixtures.h"

namespace jointsynth {
namespace {

// ---- Test meshes, built here --------------------------------------------------------------------

// Icosphere of radius r about `centre`: the icosahedron subdivided `levels` times, outward triangles.
TriangleMesh Icosphere(int levels, double r, const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
  mesh_test::SubdividedIcosahedron ico = mesh_test::SubdivideIcosahedron(levels);
  std::vector<Eigen::Vector3d>& v = ico.vertices;
  std::vector<std::array<int32_t, 3>>& f = ico.triangles;
  TriangleMesh mesh;
  for (const auto& p : v) mesh.vertices.push_back(centre + p.normalized() * r);
  mesh.triangles = f;
  return mesh;
}

// Rounds to a multiple of 2^-16 mm, so that translations by multiples of 0.5 mm are exact.
double Dyadic(double x) { return std::ldexp(std::round(std::ldexp(x, 16)), -16); }

// A closed star-shaped mesh: icosphere directions with random radii in [0.6, 1.4]·r (fixed seed),
// coordinates dyadic.
TriangleMesh StarMesh(int levels, double r, const Eigen::Vector3d& centre, uint64_t seed) {
  TriangleMesh mesh = Icosphere(levels, 1.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> radius(0.6 * r, 1.4 * r);
  for (auto& p : mesh.vertices) {
    p = centre + p * radius(rng);
    for (int c = 0; c < 3; ++c) p[c] = Dyadic(p[c]);
  }
  return mesh;
}

// Box [lo, hi] with each face split into m×m squares (2 triangles each), outward.
TriangleMesh BoxMesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int m) {
  TriangleMesh mesh;
  std::map<std::tuple<double, double, double>, int32_t> ids;
  auto vertex = [&](const Eigen::Vector3d& p) {
    const auto key = std::make_tuple(p.x(), p.y(), p.z());
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    mesh.vertices.push_back(p);
    return ids[key] = static_cast<int32_t>(mesh.vertices.size() - 1);
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;  // (u, w, axis) is right-handed
    for (int side = 0; side < 2; ++side) {
      for (int a = 0; a < m; ++a) {
        for (int b = 0; b < m; ++b) {
          auto corner = [&](int da, int db) {
            Eigen::Vector3d p;
            p[axis] = side ? hi[axis] : lo[axis];
            p[u] = lo[u] + (hi[u] - lo[u]) * (a + da) / m;
            p[w] = lo[w] + (hi[w] - lo[w]) * (b + db) / m;
            return vertex(p);
          };
          const int32_t p00 = corner(0, 0), p10 = corner(1, 0), p11 = corner(1, 1), p01 = corner(0, 1);
          if (side == 1) {  // normal +axis = u × w
            mesh.triangles.push_back({p00, p10, p11});
            mesh.triangles.push_back({p00, p11, p01});
          } else {
            mesh.triangles.push_back({p00, p11, p10});
            mesh.triangles.push_back({p00, p01, p11});
          }
        }
      }
    }
  }
  return mesh;
}

// Octahedron |x−c| + |y−c| + |z−c| ≤ R, outward.
TriangleMesh Octahedron(const Eigen::Vector3d& c, double R) {
  TriangleMesh mesh;
  mesh.vertices = {c + Eigen::Vector3d(R, 0, 0), c - Eigen::Vector3d(R, 0, 0),
                   c + Eigen::Vector3d(0, R, 0), c - Eigen::Vector3d(0, R, 0),
                   c + Eigen::Vector3d(0, 0, R), c - Eigen::Vector3d(0, 0, R)};
  for (int sx = 0; sx < 2; ++sx)
    for (int sy = 0; sy < 2; ++sy)
      for (int sz = 0; sz < 2; ++sz) {
        std::array<int32_t, 3> tri = {sx, 2 + sy, 4 + sz};
        const int negatives = sx + sy + sz;  // an odd number of mirrors flips the winding
        if (negatives % 2 == 1) std::swap(tri[1], tri[2]);
        mesh.triangles.push_back(tri);
      }
  return mesh;
}

double TetraVolume(const TriangleMesh& m) {
  double six = 0;
  for (const auto& t : m.triangles)
    six += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]]));
  return six / 6;
}

// Generalised winding number of p (Jacobson et al. 2013), by solid angles (Van Oosterom and
// Strackee 1983): brute force over every triangle.
double WindingNumber(const TriangleMesh& m, const Eigen::Vector3d& p) {
  double total = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]] - p, b = m.vertices[t[1]] - p, c = m.vertices[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    total += 2 * std::atan2(num, den);
  }
  return total / (4 * M_PI);
}

std::set<std::tuple<int64_t, int64_t, int64_t>> OccupiedWorldIndices(const VoxelGrid& grid) {
  std::set<std::tuple<int64_t, int64_t, int64_t>> out;
  const Eigen::Vector3d origin = grid.X_WG().translation() / grid.voxel_mm();
  const Eigen::Vector3i& d = grid.dims();
  for (int k = 0; k < d.z(); ++k)
    for (int j = 0; j < d.y(); ++j)
      for (int i = 0; i < d.x(); ++i)
        if (grid.occupied(i, j, k))
          out.emplace(i + std::llround(origin.x()), j + std::llround(origin.y()), k + std::llround(origin.z()));
  return out;
}

VoxelGrid Voxelize(const TriangleMesh& mesh, double h, VoxelizeOptions options = {}) {
  Expected<VoxelGrid> grid = VoxelizeMesh(mesh, h, options);
  EXPECT_TRUE(grid.ok()) << grid.error().ToString();
  return grid.ok() ? std::move(grid).value() : VoxelGrid();
}

// ---- Mesh checks -------------------------------------------------------------------------------

TEST(MeshChecksTest, BoxVolumeAreaBoundsAndTopology) {
  const TriangleMesh box = BoxMesh({1, 2, -1}, {3, 5, 0}, 2);
  EXPECT_NEAR(SignedVolume_mm3(box), 2.0 * 3.0 * 1.0, 1e-12);
  EXPECT_NEAR(SurfaceArea_mm2(box), 2 * (2 * 3 + 2 * 1 + 3 * 1), 1e-12);
  const Eigen::AlignedBox3d bounds = MeshBounds(box);
  EXPECT_EQ(bounds.min(), Eigen::Vector3d(1, 2, -1));
  EXPECT_EQ(bounds.max(), Eigen::Vector3d(3, 5, 0));
  const MeshTopology topology = AnalyzeMeshTopology(box);
  EXPECT_TRUE(topology.closed());
  // Euler: a 2×2-split box has V = 6·9 − 12·3 + 8 = 26 vertices, F = 48 triangles, E = 3F/2.
  EXPECT_EQ(topology.welded_vertices, 26);
  EXPECT_EQ(topology.edges, 72);
  EXPECT_EQ(topology.boundary_edges, 0);
  EXPECT_EQ(topology.misoriented_edges, 0);

  TriangleMesh reversed = box;
  for (auto& t : reversed.triangles) std::swap(t[1], t[2]);
  EXPECT_NEAR(SignedVolume_mm3(reversed), -6.0, 1e-12);
}

TEST(MeshChecksTest, OpenNonManifoldAndMisorientedEdgesAreCounted) {
  TriangleMesh open = BoxMesh({0, 0, 0}, {1, 1, 1}, 1);
  open.triangles.pop_back();
  MeshTopology topology = AnalyzeMeshTopology(open);
  EXPECT_FALSE(topology.closed());
  EXPECT_EQ(topology.boundary_edges, 3);
  EXPECT_EQ(topology.odd_edges, 3);

  TriangleMesh flipped = BoxMesh({0, 0, 0}, {1, 1, 1}, 1);
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  topology = AnalyzeMeshTopology(flipped);
  EXPECT_TRUE(topology.closed());
  EXPECT_EQ(topology.misoriented_edges, 3);

  // A fin hanging off the edge (0,0,0)–(1,0,0): that edge now has 3 triangles.
  TriangleMesh fin = BoxMesh({0, 0, 0}, {1, 1, 1}, 1);
  fin.vertices.emplace_back(0.5, -1, -1);
  const int32_t a = static_cast<int32_t>(std::find(fin.vertices.begin(), fin.vertices.end(), Eigen::Vector3d(0, 0, 0)) - fin.vertices.begin());
  const int32_t b = static_cast<int32_t>(std::find(fin.vertices.begin(), fin.vertices.end(), Eigen::Vector3d(1, 0, 0)) - fin.vertices.begin());
  fin.triangles.push_back({a, b, static_cast<int32_t>(fin.vertices.size() - 1)});
  topology = AnalyzeMeshTopology(fin);
  EXPECT_EQ(topology.nonmanifold_edges, 1);
  EXPECT_EQ(topology.boundary_edges, 2);
  EXPECT_EQ(topology.odd_edges, 3);

  // Duplicated vertices (as in an unwelded STL soup) are welded first.
  TriangleMesh soup;
  for (const auto& t : BoxMesh({0, 0, 0}, {1, 1, 1}, 1).triangles) {
    const TriangleMesh box = BoxMesh({0, 0, 0}, {1, 1, 1}, 1);
    const int32_t base = static_cast<int32_t>(soup.vertices.size());
    for (int32_t v : t) soup.vertices.push_back(box.vertices[v]);
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  topology = AnalyzeMeshTopology(soup);
  EXPECT_TRUE(topology.closed());
  EXPECT_EQ(topology.welded_vertices, 8);
}

TEST(MeshChecksTest, TransformMeshScalesAndMirrors) {
  const TriangleMesh box = BoxMesh({0, 0, 0}, {1, 2, 3}, 1);
  Eigen::Matrix4d scale = Eigen::Matrix4d::Identity();
  scale.topLeftCorner<3, 3>() *= 1000.0;  // metres → mm
  scale.topRightCorner<3, 1>() = Eigen::Vector3d(5, 6, 7);
  const TriangleMesh big = TransformMesh(box, scale);
  EXPECT_NEAR(SignedVolume_mm3(big), 6e9, 1e-3);
  EXPECT_EQ(big.vertices[0], 1000.0 * box.vertices[0] + Eigen::Vector3d(5, 6, 7));
  EXPECT_EQ(big.triangles, box.triangles);

  Eigen::Matrix4d mirror = Eigen::Matrix4d::Identity();
  mirror(0, 0) = -1;  // det < 0: a left foot from a right one
  const TriangleMesh mirrored = TransformMesh(box, mirror);
  EXPECT_NEAR(SignedVolume_mm3(mirrored), 6.0, 1e-12);  // still outward
  EXPECT_EQ(mirrored.triangles[0][1], box.triangles[0][2]);
}

// ---- Voxelisation: exact cases with ties --------------------------------------------------------

TEST(MeshVoxelizeTest, CubeWithFacesOnCentrePlanesIsExact) {
  // Cube [0, 4]³ mm at h = 0.5: its faces lie on planes of voxel centres, and with m = 8 every mesh
  // vertex is a voxel centre, so rays run exactly through vertices and edges. Half-open inside
  // [0, 4) per axis: centres 0, 0.5, ..., 3.5, i.e. 8³ voxels, volume 64 mm³ exactly.
  for (int m : {1, 3, 8}) {
    SCOPED_TRACE(m);
    const VoxelGrid grid = Voxelize(BoxMesh({0, 0, 0}, {4, 4, 4}, m), 0.5);
    EXPECT_EQ(grid.dims(), Eigen::Vector3i(10, 10, 10));  // 8 + one margin voxel each side
    EXPECT_EQ(grid.X_WG().translation(), Eigen::Vector3d(-0.5, -0.5, -0.5));
    EXPECT_EQ(grid.CountOccupied(), 512);
    for (int k = 0; k < 10; ++k)
      for (int j = 0; j < 10; ++j)
        for (int i = 0; i < 10; ++i) {
          const bool inside = i >= 1 && i <= 8 && j >= 1 && j <= 8 && k >= 1 && k <= 8;
          ASSERT_EQ(grid.occupied(i, j, k), inside) << i << " " << j << " " << k;
        }
    EXPECT_DOUBLE_EQ(grid.OccupiedVolume_mm3(), 64.0);
  }
}

TEST(MeshVoxelizeTest, OctahedronOnLatticeMatchesSimulationOfSimplicity) {
  // Every vertex of |x|+|y|+|z| ≤ R is a voxel centre and rays hit its vertices, edges and faces
  // exactly. Reference, derived by hand from the perturbation p + (ε₁, ε₂, ε₃): a centre strictly
  // inside is in; one on the surface is in exactly when moving it by +ε₁ along x goes inwards, i.e.
  // when x − c_x < 0 (at x = c_x, |x| grows whichever way).
  const double h = 0.5;
  const Eigen::Vector3d c(1.0, -1.5, 2.5);
  const int R = 7;  // voxels
  const VoxelGrid grid = Voxelize(Octahedron(c, R * h), h);
  const Eigen::Vector3d origin = grid.X_WG().translation() / h;
  int64_t expected = 0, on_surface = 0;
  for (int k = 0; k < grid.dims().z(); ++k)
    for (int j = 0; j < grid.dims().y(); ++j)
      for (int i = 0; i < grid.dims().x(); ++i) {
        const Eigen::Vector3d q = Eigen::Vector3d(i, j, k) + origin - c / h;  // voxels from centre
        const long l1 = std::lround(std::abs(q.x()) + std::abs(q.y()) + std::abs(q.z()));
        const bool inside = l1 < R || (l1 == R && q.x() < 0);
        on_surface += l1 == R;
        expected += inside;
        ASSERT_EQ(grid.occupied(i, j, k), inside) << q.transpose();
      }
  EXPECT_EQ(grid.CountOccupied(), expected);
  EXPECT_EQ(on_surface, 4 * R * R + 2);  // lattice points on the octahedron's surface
}

TEST(MeshVoxelizeTest, TranslationByWholeVoxelsShiftsTheGridExactly) {
  const double h = 0.5;
  const TriangleMesh star = StarMesh(3, 6.0, {0.3, -0.7, 1.1}, 7);
  const VoxelGrid a = Voxelize(star, h);
  TriangleMesh moved = star;
  const Eigen::Vector3d shift = Eigen::Vector3d(3, -2, 5) * h;
  for (auto& p : moved.vertices) p += shift;  // exact: dyadic coordinates
  const VoxelGrid b = Voxelize(moved, h);
  EXPECT_EQ(a.dims(), b.dims());
  EXPECT_EQ(b.X_WG().translation() - a.X_WG().translation(), shift);
  EXPECT_EQ(a.occupancy(), b.occupancy());
  EXPECT_GT(a.CountOccupied(), 1000);
}

TEST(MeshVoxelizeTest, SeparateMeshesShareTheWorldLattice) {
  const double h = 0.4;
  const VoxelGrid a = Voxelize(StarMesh(2, 3.0, {0.11, 0.2, 0.3}, 1), h);
  const VoxelGrid b = Voxelize(StarMesh(2, 2.0, {9.37, -4.1, 2.2}, 2), h);
  for (const VoxelGrid* g : {&a, &b}) {
    const Eigen::Vector3d n = g->X_WG().translation() / h;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(n[c], std::round(n[c]), 1e-9);
    EXPECT_TRUE(g->X_WG().linear().isIdentity());
    // At least one empty voxel of margin on every side.
    Eigen::Vector3i lo, hi;
    g->OccupiedBounds(&lo, &hi);
    EXPECT_GE(lo.minCoeff(), 1);
    EXPECT_TRUE((hi.array() <= g->dims().array() - 2).all());
  }
}

// ---- Voxelisation against independent references ------------------------------------------------

TEST(MeshVoxelizeTest, AgreesWithBruteForceWindingNumber) {
  // A random star-shaped closed mesh; every voxel centre is classified by its generalised winding
  // number (≈1 inside, ≈0 outside; exact up to round-off, far from 0.5 unless the centre lies on
  // the surface, which random vertices make vanishingly unlikely).
  const double h = 0.5;
  const TriangleMesh star = StarMesh(2, 5.0, {0.37, 0.21, -0.43}, 42);
  const VoxelGrid grid = Voxelize(star, h);
  int64_t ambiguous = 0, inside = 0;
  for (int k = 0; k < grid.dims().z(); ++k)
    for (int j = 0; j < grid.dims().y(); ++j)
      for (int i = 0; i < grid.dims().x(); ++i) {
        const double w = WindingNumber(star, grid.VoxelCentre_W_mm({i, j, k}));
        if (std::abs(w - 0.5) < 1e-6) {
          ++ambiguous;
          continue;
        }
        inside += w > 0.5;
        ASSERT_EQ(grid.occupied(i, j, k), w > 0.5) << i << " " << j << " " << k << " w=" << w;
      }
  EXPECT_EQ(ambiguous, 0);
  EXPECT_EQ(grid.CountOccupied(), inside);
  EXPECT_GT(inside, 1000);
}

TEST(MeshVoxelizeTest, SphereVolumeConvergesAsVoxelsShrink) {
  // Icosphere (20480 triangles, r = 10 mm) centred off the lattice. Reference: the polyhedron's own
  // volume (tetrahedron sum here), within 0.2 % of 4/3·π·r³.
  // Tolerances: (1) a hard bound — only voxels straddling the surface can be wrong, and they lie in
  // a shell of half-width (√3/2)·h, so |ΔV| ≤ √3·A·h; (2) the centre rule is the midpoint rule, with
  // no first-order bias: the ~A/h² boundary voxels contribute errors of either sign of at most h³
  // each, which cancel like a random walk, σ ≈ 0.3·h³·√(A/h²) = 0.3·√A·h²; we allow 10σ, 3·√A·h².
  const TriangleMesh sphere = Icosphere(5, 10.0, {0.123, 0.456, 0.789});
  const double volume = TetraVolume(sphere);
  const double area = SurfaceArea_mm2(sphere);
  EXPECT_NEAR(volume, 4.0 / 3.0 * M_PI * 1000.0, 0.002 * 4.0 / 3.0 * M_PI * 1000.0);
  double previous_bound = 1e300;
  for (double h : {2.0, 1.0, 0.5, 0.25}) {
    SCOPED_TRACE(h);
    const VoxelGrid grid = Voxelize(sphere, h);
    const double error = std::abs(grid.OccupiedVolume_mm3() - volume);
    EXPECT_LE(error, std::sqrt(3.0) * area * h);
    EXPECT_LE(error, 3.0 * std::sqrt(area) * h * h);
    EXPECT_LT(3.0 * std::sqrt(area) * h * h, previous_bound);
    previous_bound = 3.0 * std::sqrt(area) * h * h;
  }
  // Box [0.3, 7.1]×[−2, 3.3]×[1.05, 2.95], not aligned with the lattice (but −2 is a centre plane):
  // its voxels are exactly the centres in the half-open box, n_c = ⌈hi_c/h⌉ − ⌈lo_c/h⌉ per axis.
  // The error is systematic here, not a random walk: |n_c·h − L_c| < h per axis, so the volume
  // converges like O(A·h).
  const Eigen::Vector3d lo(0.3, -2, 1.05), hi(7.1, 3.3, 2.95);
  for (double h : {1.0, 0.5, 0.25, 0.125}) {
    SCOPED_TRACE(h);
    const VoxelGrid grid = Voxelize(BoxMesh(lo, hi, 2), h);
    int64_t expected = 1;
    for (int c = 0; c < 3; ++c)
      expected *= static_cast<int64_t>(std::ceil(hi[c] / h) - std::ceil(lo[c] / h));
    EXPECT_EQ(grid.CountOccupied(), expected);
  }
}

TEST(MeshVoxelizeTest, FillRulesOnNestedSpheres) {
  // Two nested spheres both oriented outwards: winding 2 in the inner one. Even-odd leaves it
  // empty, non-zero fills it. References: each sphere voxelised alone, on the same world lattice.
  const double h = 0.5;
  const TriangleMesh outer = StarMesh(2, 6.0, {0.1, 0.2, 0.3}, 5);
  const TriangleMesh inner = Icosphere(2, 2.0, {0.1, 0.2, 0.3});
  TriangleMesh both = outer;
  const int32_t base = static_cast<int32_t>(both.vertices.size());
  both.vertices.insert(both.vertices.end(), inner.vertices.begin(), inner.vertices.end());
  for (const auto& t : inner.triangles) both.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  const auto outer_set = OccupiedWorldIndices(Voxelize(outer, h));
  const auto inner_set = OccupiedWorldIndices(Voxelize(inner, h));
  VoxelizeOptions nonzero;
  nonzero.fill_rule = FillRule::kNonZero;
  EXPECT_EQ(OccupiedWorldIndices(Voxelize(both, h, nonzero)), outer_set);
  std::set<std::tuple<int64_t, int64_t, int64_t>> shell;
  for (const auto& v : outer_set)
    if (!inner_set.count(v)) shell.insert(v);
  EXPECT_EQ(OccupiedWorldIndices(Voxelize(both, h)), shell);
  EXPECT_GT(inner_set.size(), 100u);
}

TEST(MeshVoxelizeTest, ResultDoesNotDependOnThreadCount) {
  const TriangleMesh star = StarMesh(3, 8.0, {0.5, 0.25, -0.125}, 3);
  VoxelizeOptions options;
  options.num_threads = 1;
  const VoxelGrid one = Voxelize(star, 0.3, options);
  for (int threads : {2, 3, 7}) {
    options.num_threads = threads;
    EXPECT_EQ(Voxelize(star, 0.3, options).occupancy(), one.occupancy()) << threads;
  }
}

TEST(MeshVoxelizeTest, MirroredMeshGivesMirroredVoxels) {
  // x → −x maps the world lattice onto itself; with no ties (random star), the occupancy mirrors.
  const TriangleMesh star = StarMesh(2, 4.0, {0.3, 0.1, 0.2}, 11);
  Eigen::Matrix4d mirror = Eigen::Matrix4d::Identity();
  mirror(0, 0) = -1;
  const auto a = OccupiedWorldIndices(Voxelize(star, 0.5));
  const auto b = OccupiedWorldIndices(Voxelize(TransformMesh(star, mirror), 0.5));
  std::set<std::tuple<int64_t, int64_t, int64_t>> mirrored;
  for (const auto& [i, j, k] : a) mirrored.emplace(-i, j, k);
  EXPECT_EQ(b, mirrored);
}

// ---- Errors ------------------------------------------------------------------------------------------

TEST(MeshVoxelizeTest, OpenMeshIsAnErrorUnlessAllowed) {
  TriangleMesh open = BoxMesh({0, 0, 0}, {2, 2, 2}, 1);
  open.triangles.pop_back();
  VoxelizeOptions options;
  options.mesh_name = "cup.stl";
  const Expected<VoxelGrid> grid = VoxelizeMesh(open, 0.5, options);
  ASSERT_FALSE(grid.ok());
  EXPECT_EQ(grid.error().ToString(),
            "cup.stl: mesh is not closed: 3 boundary edges and 0 non-manifold edges shared by an odd "
            "number of triangles; voxelising needs a closed surface");
  options.allow_open = true;
  EXPECT_TRUE(VoxelizeMesh(open, 0.5, options).ok());
}

TEST(MeshVoxelizeTest, BadArgumentsAreErrors) {
  const TriangleMesh box = BoxMesh({0, 0, 0}, {2, 2, 2}, 1);
  VoxelizeOptions options;
  options.mesh_name = "b.stl";
  EXPECT_EQ(VoxelizeMesh(box, 0.0, options).error().ToString(),
            "b.stl: voxel size must be a positive finite number of mm, got 0");
  EXPECT_EQ(VoxelizeMesh(box, std::nan(""), options).error().message.substr(0, 30),
            "voxel size must be a positive ");
  EXPECT_EQ(VoxelizeMesh(TriangleMesh{}, 0.5, options).error().ToString(),
            "b.stl: cannot voxelise an empty mesh (no triangles)");
  TriangleMesh nan_box = box;
  nan_box.vertices[3].y() = std::numeric_limits<double>::infinity();
  options.allow_open = true;  // (the topology check would pass anyway)
  EXPECT_EQ(VoxelizeMesh(nan_box, 0.5, options).error().ToString(),
            "b.stl: vertex 3 has a non-finite coordinate");
  options.max_dim = 100;
  EXPECT_EQ(VoxelizeMesh(box, 0.01, options).error().ToString(),
            "b.stl: the mesh spans 202 voxels of 0.01 mm along x, more than the limit of 100");
  options.max_dim = 1 << 16;
  options.max_voxels = 1000;
  EXPECT_EQ(VoxelizeMesh(box, 0.1, options).error().ToString(),
            "b.stl: the grid would hold 22x22x22 = 10648 voxels, more than the limit of 1000");
}

// ---- Real meshes (JOINTSYNTH_DATA) -----------------------------------------------------------

struct RealMesh {
  const char* path;       // under $JOINTSYNTH_DATA
  double scale;           // to mm (SOURCE.md: the OpenSim files are in metres)
  int64_t triangles;      // SOURCE.md
  int64_t boundary_edges; // SOURCE.md: boundary loop vertex counts (a simple loop has as many edges)
  double volume_cm3;      // SOURCE.md, rounded to 0.1 cm³ (closed meshes only)
};

const RealMesh kRealMeshes[] = {
    {"jma-subtalar-walk/Norm_01/Norm_01_Talus.stl", 1, 36768, 0, 35.7},
    {"jma-subtalar-walk/Norm_01/Norm_01_Calcaneus_Right.stl", 1, 58334, 0, 68.5},
    {"jma-subtalar-walk/Norm_03/Norm_03_Talus.stl", 1, 46488, 0, 50.8},
    {"jma-subtalar-walk/Norm_03/Norm_03_Calcaneus_Right.stl", 1, 72210, 0, 92.4},
    {"lenz-subtalar-static-ksbl05/KSBL_Left_05_Talus_groomed.vtk", 1, 40000, 0, 38.8},
    {"lenz-subtalar-static-ksbl05/KSBL_Left_05_Calcaneus_groomed.vtk", 1, 50000, 0, 67.8},
    {"opensim-lenhart2015-foot/talus_rv.vtp", 1000, 916, 0, 13.8},
    {"opensim-lenhart2015-foot/calcaneous_rv.vtp", 1000, 1096, 0, 61.3},
    {"opensim-jam-knee-cartilage/lenhart2015-R-patella-bone.stl", 1000, 17308, 0, 13.5},
    {"opensim-jam-knee-cartilage/lenhart2015-R-tibia-cartilage.stl", 1000, 8602, 156 + 144, 0},
    {"opensim-jam-knee-cartilage/lenhart2015-R-patella-cartilage.stl", 1000, 6052, 166, 0},
};

const char* DataDir() { return std::getenv("JOINTSYNTH_DATA"); }

TriangleMesh LoadReal(const std::string& relative, const Eigen::Matrix4d& file_to_world) {
  const Expected<TriangleMesh> mesh = ReadMesh(std::filesystem::path(DataDir()) / relative);
  EXPECT_TRUE(mesh.ok()) << mesh.error().ToString();
  return mesh.ok() ? TransformMesh(*mesh, file_to_world) : TriangleMesh{};
}

Eigen::Matrix4d Scale(double s, const Eigen::Vector3d& translate_mm = Eigen::Vector3d::Zero()) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() *= s;
  m.topRightCorner<3, 1>() = translate_mm;
  return m;
}

TEST(RealMeshTest, AllMeshesLoadAndClosedOnesVoxelizeToTheirVolume) {
  JOINTSYNTH_REQUIRE_DATA();  // skips without JOINTSYNTH_DATA; fails under CI=true
  const double h = 0.5;
  for (const RealMesh& real : kRealMeshes) {
    SCOPED_TRACE(real.path);
    const TriangleMesh mesh = LoadReal(real.path, Scale(real.scale));
    ASSERT_FALSE(mesh.triangles.empty());
    EXPECT_EQ(static_cast<int64_t>(mesh.triangles.size()), real.triangles);
    const MeshTopology topology = AnalyzeMeshTopology(mesh);
    EXPECT_EQ(topology.boundary_edges, real.boundary_edges);
    EXPECT_EQ(topology.nonmanifold_edges, 0);
    VoxelizeOptions options;
    options.mesh_name = real.path;
    const Expected<VoxelGrid> grid = VoxelizeMesh(mesh, h, options);
    if (real.boundary_edges > 0) {
      ASSERT_FALSE(grid.ok());
      EXPECT_NE(grid.error().message.find(std::to_string(real.boundary_edges) + " boundary edges"),
                std::string::npos)
          << grid.error().ToString();
      std::printf("  %-62s %6zu triangles  open: %ld boundary edges\n", real.path,
                  mesh.triangles.size(), static_cast<long>(topology.boundary_edges));
      continue;
    }
    EXPECT_TRUE(topology.closed());
    EXPECT_EQ(topology.misoriented_edges, 0);
    const double volume = SignedVolume_mm3(mesh);
    // SOURCE.md rounds to 0.1 cm³ = 100 mm³: within 50 mm³ (+1 for round-off).
    EXPECT_NEAR(volume, real.volume_cm3 * 1000.0, 51.0);
    ASSERT_TRUE(grid.ok()) << grid.error().ToString();
    const double voxel_volume = grid->OccupiedVolume_mm3();
    // The midpoint-rule reasoning of SphereVolumeConvergesAsVoxelsShrink: 3·√A·h² (~10σ).
    const double area = SurfaceArea_mm2(mesh);
    EXPECT_NEAR(voxel_volume, volume, 3.0 * std::sqrt(area) * h * h);
    std::printf("  %-62s %6zu triangles  %4dx%4dx%4d grid  %8ld voxels  mesh %9.1f mm3  voxels %9.1f "
                "mm3  (%+.3f %%)\n",
                real.path, mesh.triangles.size(), grid->dims().x(), grid->dims().y(),
                grid->dims().z(), static_cast<long>(grid->CountOccupied()), volume, voxel_volume,
                100.0 * (voxel_volume - volume) / volume);
  }
}

TEST(RealMeshTest, BonesInOneFrameShareNoVoxel) {
  // SOURCE.md: in each data set the talus and calcaneus do not overlap (closest vertices 0.64 mm,
  // 1.01 mm, 1.21 mm and 3.7 mm apart). Voxelised separately on the shared world lattice, no voxel
  // centre can be inside both, and the two grids must still come close (the joint).
  JOINTSYNTH_REQUIRE_DATA();  // skips without JOINTSYNTH_DATA; fails under CI=true
  const double s = 1.0082668143607483;  // OpenSim <scale_factors>, SOURCE.md
  struct Pair {
    const char* talus;
    const char* calcaneus;
    Eigen::Matrix4d talus_to_world, calcaneus_to_world;
  };
  const Pair pairs[] = {
      {"jma-subtalar-walk/Norm_01/Norm_01_Talus.stl", "jma-subtalar-walk/Norm_01/Norm_01_Calcaneus_Right.stl",
       Scale(1), Scale(1)},
      {"jma-subtalar-walk/Norm_03/Norm_03_Talus.stl", "jma-subtalar-walk/Norm_03/Norm_03_Calcaneus_Right.stl",
       Scale(1), Scale(1)},
      {"lenz-subtalar-static-ksbl05/KSBL_Left_05_Talus_groomed.vtk",
       "lenz-subtalar-static-ksbl05/KSBL_Left_05_Calcaneus_groomed.vtk", Scale(1), Scale(1)},
      {"opensim-lenhart2015-foot/talus_rv.vtp", "opensim-lenhart2015-foot/calcaneous_rv.vtp",
       Scale(1000 * s),
       Scale(1000 * s, 1000 * Eigen::Vector3d(-0.049173172536, -0.042296792862, 0.007985473170))},
  };
  for (const Pair& pair : pairs) {
    SCOPED_TRACE(pair.talus);
    const auto talus = OccupiedWorldIndices(Voxelize(LoadReal(pair.talus, pair.talus_to_world), 0.5));
    const auto calcaneus =
        OccupiedWorldIndices(Voxelize(LoadReal(pair.calcaneus, pair.calcaneus_to_world), 0.5));
    int64_t shared = 0;
    bool near = false;
    for (const auto& [i, j, k] : talus) {
      shared += static_cast<int64_t>(calcaneus.count({i, j, k}));
      for (int d = -8; d <= 8 && !near; ++d) {  // within 4 mm along an axis
        near = calcaneus.count({i + d, j, k}) || calcaneus.count({i, j + d, k}) ||
               calcaneus.count({i, j, k + d});
      }
    }
    EXPECT_EQ(shared, 0);
    EXPECT_TRUE(near);
  }
}

}  // namespace
}  // namespace jointsynth
