// Tests for sim/run/body_surfaces.h (the render/export surfaces and per-step contact patch) and
// sim/run/transforms_csv.h.
#include "sim/run/body_surfaces.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "sim/run/transforms_csv.h"
#include "voxel/geometry/mesh_clean.h"
#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

VoxelBody ShapeBody(const std::string& name, ShapeSpec::Kind kind, double size_vox, const Eigen::Vector3d& centre,
                    std::optional<Eigen::Vector3i> lattice = std::nullopt) {
  ShapeSpec spec;
  spec.kind = kind;
  spec.size_vox = Eigen::Vector3d::Constant(size_vox);
  spec.lattice = lattice;
  return VoxelBody(name, MakeShapeGrid(spec, 1.0, centre));
}

Eigen::Isometry3d Motion(const Eigen::Vector3d& t, double angle) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  m.translation() = t;
  return m;
}

// The patch scalar reuses one marching-cubes surface; it must equal the contact-area module's own
// BuildContactPatchMeshes, which re-runs marching cubes, at every pose — over either body.
TEST(BodySurfacesTest, PatchScalarMatchesBuildContactPatchMeshes) {
  // The docs/method.md#contact-area Table 5 set-up: a 9-voxel cube and a sphere of diameter 7 above it.
  const VoxelBody cube = ShapeBody("cube", ShapeSpec::Kind::kBox, 9, {0, 0, 0});
  const VoxelBody sphere = ShapeBody("sphere", ShapeSpec::Kind::kSphere, 7, {0.5, 8, 0.5}, Eigen::Vector3i(8, 7, 8));
  for (bool measure_moving : {false, true}) {
    const ContactSurface surface = ContactSurface::Build(measure_moving ? sphere : cube);
    const BodySurfaces s(cube, sphere, surface.options(), measure_moving);
    ContactAreaScratch scratch;
    std::vector<int> patch_sizes;
    for (const Eigen::Isometry3d& motion : {Motion({0, 0, 0}, 0), Motion({0, -1, 0}, 0), Motion({0.3, -2.2, 0.1}, 0.2),
                                            Motion({0, 5, 0}, 0)}) {
      const VoxelBody& measured = measure_moving ? sphere : cube;
      const VoxelBody& other = measure_moving ? cube : sphere;
      const Eigen::Isometry3d X_WM = measure_moving ? s.X_WMoving(motion) : s.X_WFixed();
      const Eigen::Isometry3d X_WO = measure_moving ? s.X_WFixed() : s.X_WMoving(motion);
      const ContactPatchMeshes reference = BuildContactPatchMeshes(measured, surface, other, X_WM.inverse() * X_WO);
      const std::vector<float> scalar = s.PatchScalar(motion, scratch);
      ASSERT_EQ(scalar, reference.surface.vertex_scalar);
      patch_sizes.push_back(static_cast<int>(std::count(scalar.begin(), scalar.end(), 1.0f)));
      EXPECT_EQ((measure_moving ? s.moving_G() : s.fixed_G()).vertices.size(), scalar.size());
    }
    EXPECT_GT(patch_sizes[0], 0) << "T = 8: the thesis's touching case (5 mm² over the cube)";
    EXPECT_EQ(patch_sizes[3], 0) << "T = 13: 5 mm clear";
  }
}

// With PatchBodies::kBoth each body's own patch (that body measured, the other one other) equals
// BuildContactPatchMeshes's, per vertex and per triangle; the measured body's vertices are
// PatchScalar's. Without kBoth only the measured body has one.
TEST(BodySurfacesTest, BothBodiesPatchesMatchBuildContactPatchMeshes) {
  const VoxelBody cube = ShapeBody("cube", ShapeSpec::Kind::kBox, 9, {0, 0, 0});
  const VoxelBody sphere = ShapeBody("sphere", ShapeSpec::Kind::kSphere, 7, {0.5, 8, 0.5}, Eigen::Vector3i(8, 7, 8));
  const ContactAreaOptions options;
  const BodySurfaces s(cube, sphere, options, false, PatchBodies::kBoth);
  ContactAreaScratch scratch;
  int touching = 0;
  for (const Eigen::Isometry3d& motion : {Motion({0, -1, 0}, 0), Motion({0.3, -2.2, 0.1}, 0.2), Motion({0, 5, 0}, 0)}) {
    for (SurfaceBody body : {SurfaceBody::kFixed, SurfaceBody::kMoving}) {
      const bool moving = body == SurfaceBody::kMoving;
      const VoxelBody& measured = moving ? sphere : cube;
      const VoxelBody& other = moving ? cube : sphere;
      const Eigen::Isometry3d X_WM = moving ? s.X_WMoving(motion) : s.X_WFixed();
      const Eigen::Isometry3d X_WO = moving ? s.X_WFixed() : s.X_WMoving(motion);
      const ContactPatchMeshes reference =
          BuildContactPatchMeshes(measured, ContactSurface::Build(measured, options), other, X_WM.inverse() * X_WO);
      const BodyPatch patch = s.Patch(body, motion, scratch);
      ASSERT_EQ(patch.vertex, reference.surface.vertex_scalar) << moving;
      EXPECT_EQ(patch.triangle.size(), (moving ? s.moving_G() : s.fixed_G()).triangles.size());
      EXPECT_EQ(static_cast<size_t>(std::count(patch.triangle.begin(), patch.triangle.end(), 1.0f)),
                reference.patch.triangles.size());
      if (!moving) {
        EXPECT_EQ(patch.vertex, s.PatchScalar(motion, scratch));
      }
      touching += moving && !reference.patch.triangles.empty();
    }
  }
  EXPECT_EQ(touching, 2) << "the sphere pressed into the cube has a patch of its own at the first two poses";
  const BodySurfaces measured_only(cube, sphere, options, false);
  EXPECT_DEATH(measured_only.Patch(SurfaceBody::kMoving, Motion({0, -1, 0}, 0), scratch), "");
}

TEST(BodySurfacesTest, WorldBoundsCoverEveryPlacedVertex) {
  const VoxelBody cube = ShapeBody("cube", ShapeSpec::Kind::kBox, 5, {0, 0, 0});
  const VoxelBody sphere = ShapeBody("sphere", ShapeSpec::Kind::kSphere, 5, {0, 6, 0});
  const ContactSurface surface = ContactSurface::Build(cube);
  const BodySurfaces s(cube, sphere, surface.options(), false);
  const std::vector<Eigen::Isometry3d> motions = {Motion({0, 0, 0}, 0), Motion({10, 2, -3}, 1.0)};
  const Eigen::AlignedBox3d box = s.WorldBounds(motions);
  for (const Eigen::Vector3d& p : s.fixed_G().vertices) EXPECT_TRUE(box.contains(s.X_WFixed() * p));
  for (const Eigen::Isometry3d& m : motions)
    for (const Eigen::Vector3d& p : s.moving_G().vertices) EXPECT_TRUE(box.contains(s.X_WMoving(m) * p));
  // The cube's display surface lies on its boundary: its outer voxel centres are at ±2 mm, their
  // faces at ±2.5 mm.
  EXPECT_NEAR(box.min().x(), -2.5, 1e-12);
}

// The display (render/export) surface sits on the body's boundary, not h/2 inside it: against the
// analytic sphere the voxels were made from, the signed distance of its vertices has a median near 0
// (the thesis's iso-1 surface through the boundary voxels' centres has a median of about −h/2).
TEST(BodySurfacesTest, DisplaySurfaceLiesOnTheSourceBoundary) {
  for (double h : {1.0, 0.5}) {
    ShapeSpec spec;
    spec.kind = ShapeSpec::Kind::kSphere;
    spec.size_vox = Eigen::Vector3d::Constant(21);  // diameter 21 voxels
    const VoxelBody sphere("sphere", MakeShapeGrid(spec, h, {0, 0, 0}));
    const VoxelBody cube = ShapeBody("cube", ShapeSpec::Kind::kBox, 5, {0, 40, 0});
    const BodySurfaces s(sphere, cube, ContactSurface::Build(sphere).options(), false);
    const double r_mm = 10.5 * h;
    // The sphere's centre in world mm: the mean of its voxel centres' hull (symmetric lattice).
    Eigen::AlignedBox3d bounds;
    for (const Eigen::Vector3d& p : s.fixed_G().vertices) bounds.extend(s.X_WFixed() * p);
    const Eigen::Vector3d centre = bounds.center();
    std::vector<double> d;
    for (const Eigen::Vector3d& p : s.fixed_G().vertices) d.push_back(((s.X_WFixed() * p) - centre).norm() - r_mm);
    ASSERT_GT(d.size(), 100u);
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    const double median = d[d.size() / 2];
    EXPECT_LT(std::abs(median), 0.15 * h) << "h = " << h << ": median signed distance " << median << " mm";
    for (double v : d) EXPECT_LT(std::abs(v), 0.9 * h) << "h = " << h;
  }
}

// The display surface is a clean mesh: one vertex per position and no zero-area triangle (the iso-1
// surface of a 0/1 field has both: many lattice edges end at the same voxel centre).
TEST(BodySurfacesTest, DisplaySurfaceIsWeldedWithoutDegenerateTriangles) {
  ShapeSpec track;
  track.kind = ShapeSpec::Kind::kTrack;
  track.size_vox = {24, 8, 16};
  track.track_width_vox = 6;
  track.track_depth_vox = 3;
  const VoxelBody fixed("track", MakeShapeGrid(track, 0.5, {0, 0, 0}));
  const VoxelBody moving = ShapeBody("ellipsoid", ShapeSpec::Kind::kEllipsoid, 7, {0, 8, 0});
  const BodySurfaces s(fixed, moving, ContactSurface::Build(fixed).options(), false);
  for (const TriangleMesh* m : {&s.fixed_G(), &s.moving_G()}) {
    ASSERT_FALSE(m->triangles.empty());
    const CleanedMesh c = CleanMesh(*m);
    EXPECT_EQ(c.welded_vertices, 0);
    EXPECT_EQ(c.dropped_triangles, 0);
    EXPECT_EQ(c.mesh.vertices.size(), m->vertices.size());
  }
}

TEST(TransformsCsvTest, ReadsRowsAndRejectsBadOnes) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("jointsynth_tcsv_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string header = "step,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33\n";
  // A rotation of 90° about z and a translation (1, 2, 3).
  std::ofstream(dir / "t.csv") << header << "-2.5,0,-1,0,1,1,0,0,2,0,0,1,3,0,0,0,1\n";
  Expected<std::vector<StepTransform>> t = ReadTransformsCsv(dir / "t.csv");
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  ASSERT_EQ(t->size(), 1u);
  EXPECT_EQ((*t)[0].step, -2.5);
  EXPECT_TRUE(((*t)[0].motion_W * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1, 3, 3)));
  std::ofstream(dir / "bad.csv") << header << "0,1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1\n0,2,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1\n";
  Expected<std::vector<StepTransform>> bad = ReadTransformsCsv(dir / "bad.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().line, 3);
  EXPECT_NE(bad.error().message.find("orthonormal"), std::string::npos);
  std::ofstream(dir / "short.csv") << header << "0,1,0\n";
  EXPECT_EQ(ReadTransformsCsv(dir / "short.csv").error().line, 2);
  std::ofstream(dir / "text.csv") << header << "0,1,0,0,x,0,1,0,0,0,0,1,0,0,0,0,1\n";
  EXPECT_EQ(ReadTransformsCsv(dir / "text.csv").error().field, "m03");
  std::ofstream(dir / "header.csv") << "step,a\n";
  EXPECT_EQ(ReadTransformsCsv(dir / "header.csv").error().line, 1);
  std::filesystem::remove_all(dir);
}

// NearestVertexIndices against a brute-force search over every pair: random query points inside,
// on the edge of and far outside the surface's box, several cell sizes, and exact ties (a duplicated
// surface vertex) going to the lower index.
TEST(NearestVertexIndices, MatchesBruteForceIncludingTiesAndFarPoints) {
  uint64_t state = 12345;
  const auto uniform = [&](double lo, double hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(state >> 11) / static_cast<double>(1ULL << 53);
  };
  TriangleMesh surface, mesh;
  for (int i = 0; i < 400; ++i) surface.vertices.push_back({uniform(-5, 5), uniform(-2, 2), uniform(0, 8)});
  surface.vertices.push_back(surface.vertices[17]);  // index 400 ties with 17
  for (int i = 0; i < 300; ++i) mesh.vertices.push_back({uniform(-7, 7), uniform(-4, 4), uniform(-2, 10)});
  mesh.vertices.push_back({60, -40, 90});              // far outside
  mesh.vertices.push_back(surface.vertices[17]);       // on the tied pair
  for (double cell : {0.3, 1.0, 4.0, 50.0}) {
    const std::vector<int32_t> got = NearestVertexIndices(mesh, surface, cell);
    ASSERT_EQ(got.size(), mesh.vertices.size());
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
      int32_t best = -1;
      double best_d = 1e300;
      for (size_t i = 0; i < surface.vertices.size(); ++i) {
        const double d = (surface.vertices[i] - mesh.vertices[v]).squaredNorm();
        if (d < best_d) best_d = d, best = static_cast<int32_t>(i);
      }
      EXPECT_EQ(got[v], best) << "cell " << cell << " vertex " << v;
    }
    EXPECT_EQ(got.back(), 17);
  }
  EXPECT_EQ(NearestVertexIndices(mesh, TriangleMesh{}, 1.0), std::vector<int32_t>(mesh.vertices.size(), -1));
}

}  // namespace
}  // namespace jointsynth
