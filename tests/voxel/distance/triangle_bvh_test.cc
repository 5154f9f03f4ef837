// TriangleBvh (voxel/distance/triangle_bvh.h) against brute force: the closest point against a loop
// over every triangle, the sign against the generalised winding number (tests/voxel/distance/
// distance_reference.h).
#include "voxel/distance/triangle_bvh.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/voxel/distance/distance_reference.h"

namespace jointsynth {
namespace {

using distance_test::BoxMesh;
using distance_test::BoxSignedDistance;
using distance_test::BruteDistance;
using distance_test::IcoSphere;
using distance_test::TriangleDistance;
using distance_test::WindingNumber;

// A closed bumpy blob with concave and convex regions (an icosphere with its radius modulated), so
// that the closest features are faces, edges and vertices at every kind of corner.
TriangleMesh BumpyBlob(int levels) {
  TriangleMesh mesh = IcoSphere(levels, 1.0, Eigen::Vector3d::Zero());
  for (Eigen::Vector3d& v : mesh.vertices) {
    const double bump = 1.0 + 0.25 * std::sin(4 * v.x()) * std::cos(3 * v.y()) + 0.15 * std::sin(5 * v.z());
    v = Eigen::Vector3d(12.0, 9.0, 7.0).cwiseProduct(v) * bump + Eigen::Vector3d(3.0, -2.0, 5.0);
  }
  return mesh;
}

// Random points in the blob's box grown by `margin` mm.
std::vector<Eigen::Vector3d> RandomPoints(const TriangleMesh& mesh, double margin, int n, uint64_t seed) {
  Eigen::Vector3d lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d t(u(rng), u(rng), u(rng));
    points.push_back(lo - Eigen::Vector3d::Constant(margin) + t.cwiseProduct(hi - lo + Eigen::Vector3d::Constant(2 * margin)));
  }
  return points;
}

TEST(TriangleBvh, ClosestPointMatchesBruteForce) {
  const TriangleMesh mesh = BumpyBlob(3);  // 1280 triangles
  const TriangleBvh bvh(mesh);
  ASSERT_EQ(bvh.triangle_count(), 1280);
  int faces = 0, edges = 0, vertices = 0;
  for (const Eigen::Vector3d& p : RandomPoints(mesh, 4.0, 3000, 1)) {
    const Closest c = bvh.ClosestPoint(p);
    ASSERT_TRUE(c.found());
    const double brute = BruteDistance(mesh, p);
    // Both are the exact distance, computed two ways: they agree to round-off of the coordinates.
    EXPECT_NEAR(c.distance_mm, brute, 1e-12 * (1 + brute)) << p.transpose();
    EXPECT_NEAR((p - c.point).norm(), c.distance_mm, 1e-12 * (1 + brute));
    // The point lies on the named triangle, and on its named feature.
    const auto& t = mesh.triangles[c.triangle];
    const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], d = mesh.vertices[t[2]];
    EXPECT_LT(TriangleDistance(c.point, a, b, d), 1e-10);
    switch (c.feature) {
      case TriangleFeature::kFace:
        ++faces;
        EXPECT_EQ(c.feature_index, c.triangle);
        break;
      case TriangleFeature::kEdge: {
        ++edges;
        ASSERT_GE(c.feature_index, 0);
        ASSERT_LE(c.feature_index, 2);
        const Eigen::Vector3d e0 = mesh.vertices[t[c.feature_index]], e1 = mesh.vertices[t[(c.feature_index + 1) % 3]];
        EXPECT_LT(distance_test::SegmentDistance(c.point, e0, e1), 1e-10);
        break;
      }
      case TriangleFeature::kVertex:
        ++vertices;
        ASSERT_GE(c.feature_index, 0);
        EXPECT_EQ(c.point, mesh.vertices[c.feature_index]);
        break;
    }
  }
  // Random points reach every kind of feature (the sign's three cases).
  EXPECT_GT(faces, 100);
  EXPECT_GT(edges, 100);
  EXPECT_GT(vertices, 20);
}

// The tree's box distances are computed in float relative to the mesh's centre, with a margin: far
// from the origin, and for queries far from the mesh, the answers stay exact.
TEST(TriangleBvh, FarFromTheOriginAndFarQueries) {
  TriangleMesh mesh = BumpyBlob(2);
  for (Eigen::Vector3d& v : mesh.vertices) v += Eigen::Vector3d(1.0e4, -2.5e4, 3.3e4);
  const TriangleBvh bvh(mesh);
  std::vector<Eigen::Vector3d> points = RandomPoints(mesh, 2.0, 400, 6);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n;
  for (int i = 0; i < 100; ++i) {
    points.push_back(mesh.vertices[0] + 1e5 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
  }
  for (const Eigen::Vector3d& p : points) {
    const double brute = BruteDistance(mesh, p);
    // Both round the coordinates' differences: a few ulps of |p| (7e-12 mm at 3e4 mm).
    EXPECT_NEAR(bvh.ClosestPoint(p).distance_mm, brute, 1e-12 * (1 + brute) + 1e-15 * p.norm()) << p.transpose();
  }
  // A query that is not finite finds nothing.
  EXPECT_FALSE(bvh.ClosestPoint(Eigen::Vector3d(std::nan(""), 0, 0)).found());
}

TEST(TriangleBvh, MaxDistanceAndHint) {
  const TriangleMesh mesh = BumpyBlob(3);
  const TriangleBvh bvh(mesh);
  std::mt19937_64 rng(2);
  for (const Eigen::Vector3d& p : RandomPoints(mesh, 3.0, 500, 3)) {
    const Closest full = bvh.ClosestPoint(p);
    // Within a cap above the distance the same answer; below it, none.
    const Closest capped = bvh.ClosestPoint(p, full.distance_mm * 1.01 + 1e-9);
    ASSERT_TRUE(capped.found());
    EXPECT_EQ(capped.distance_mm, full.distance_mm);
    const Closest none = bvh.ClosestPoint(p, full.distance_mm * 0.99);
    EXPECT_FALSE(none.found());
    EXPECT_TRUE(std::isinf(none.distance_mm));
    // Any hint gives the same distance (a far one only prunes less).
    const int32_t hint = static_cast<int32_t>(rng() % mesh.triangles.size());
    const Closest hinted = bvh.ClosestPointWithHint(p, hint);
    EXPECT_NEAR(hinted.distance_mm, full.distance_mm, 1e-12 * (1 + full.distance_mm));
    EXPECT_EQ(hinted.signed_distance_mm < 0, full.signed_distance_mm < 0);
    const Closest hinted_capped = bvh.ClosestPointWithHint(p, hint, full.distance_mm * 0.99);
    EXPECT_FALSE(hinted_capped.found());
  }
}

TEST(TriangleBvh, SignMatchesWindingNumber) {
  const TriangleMesh mesh = BumpyBlob(3);
  const TriangleBvh bvh(mesh);
  int inside = 0, outside = 0;
  for (const Eigen::Vector3d& p : RandomPoints(mesh, 2.0, 3000, 4)) {
    const double s = bvh.SignedDistance_mm(p);
    const double w = WindingNumber(mesh, p);
    // Away from the surface the winding number is 0 or 1 to round-off.
    if (std::abs(s) < 1e-6) continue;
    ASSERT_NEAR(w, std::round(w), 1e-6) << p.transpose();
    EXPECT_EQ(s < 0, w > 0.5) << p.transpose() << " s=" << s << " w=" << w;
    (s < 0 ? inside : outside)++;
  }
  EXPECT_GT(inside, 300);
  EXPECT_GT(outside, 300);
}

// Close to the surface near edges and corners the sign comes from the edge and vertex
// pseudo-normals; on a box those are the cases where a face normal alone would be wrong.
TEST(TriangleBvh, BoxSignAndDistanceNearEdgesAndCorners) {
  const Eigen::Vector3d centre(1.0, 2.0, 3.0), half(5.0, 4.0, 3.0);
  const TriangleMesh mesh = BoxMesh(centre, half);
  const TriangleBvh bvh(mesh);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 4000; ++i) {
    // A box corner or an edge point, offset by up to 0.5 mm in every direction.
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = centre[k] + (u(rng) < 0 ? -half[k] : half[k]);
    if (i % 2 == 0) p[i % 3] = centre[i % 3] + half[i % 3] * u(rng);
    p += 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const double exact = BoxSignedDistance(p, centre, half);
    EXPECT_NEAR(bvh.SignedDistance_mm(p), exact, 1e-12) << p.transpose();
  }
}

TEST(TriangleBvh, EmptyMeshFindsNothing) {
  const TriangleBvh bvh{TriangleMesh{}};
  EXPECT_EQ(bvh.triangle_count(), 0);
  EXPECT_FALSE(bvh.ClosestPoint(Eigen::Vector3d::Zero()).found());
}

TEST(TriangleBvh, ZeroAreaTriangleIsItsLongestEdge) {
  // A sliver with collinear corners: its closest points lie on the segment between the outer two.
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {3, 0, 0}};
  mesh.triangles = {{0, 1, 2}};
  const TriangleBvh bvh(mesh);
  const Closest c = bvh.ClosestPoint(Eigen::Vector3d(2.0, 1.0, 0.0));
  ASSERT_TRUE(c.found());
  EXPECT_NEAR(c.distance_mm, 1.0, 1e-15);
  EXPECT_NEAR(c.point.x(), 2.0, 1e-15);
  const Closest end = bvh.ClosestPoint(Eigen::Vector3d(4.0, 0.0, 0.0));
  EXPECT_NEAR(end.distance_mm, 1.0, 1e-15);
  EXPECT_EQ(end.feature, TriangleFeature::kVertex);
  EXPECT_EQ(end.feature_index, 2);
}

}  // namespace
}  // namespace jointsynth
