#pragma once
// Brute-force references for the distance tests (tests/voxel/distance/*_test.cc), written here
// independently of voxel/distance: the point–triangle distance by projection onto the plane and the
// three edge segments (not Ericson's region tests), the nearest triangle by a loop over all of them,
// the sign by the generalised winding number (Jacobson, Kavan & Sorkine-Hornung, "Robust
// inside-outside segmentation using generalized winding numbers", SIGGRAPH 2013: the sum of the
// triangles' signed solid angles over 4π, each by Van Oosterom & Strackee's formula), and the
// closed-form signed distance of an axis-aligned box. Also the test meshes: a box of 12 triangles
// and an icosphere.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "tests/voxel/geometry/mesh_fixtures.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth::distance_test {

// The distance from p to segment [a, b].
inline double SegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// The distance from p to triangle abc: to its plane when the projection falls inside (all three
// edge half-planes), else to the nearest edge segment.
inline double TriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 0) {
    const Eigen::Vector3d q = p - n * (n.dot(p - a) / n2);  // the projection onto the plane
    const bool inside = n.dot((b - a).cross(q - a)) >= 0 && n.dot((c - b).cross(q - b)) >= 0 &&
                        n.dot((a - c).cross(q - c)) >= 0;
    if (inside) return std::abs(n.dot(p - a)) / std::sqrt(n2);
  }
  return std::min({SegmentDistance(p, a, b), SegmentDistance(p, b, c), SegmentDistance(p, c, a)});
}

// The unsigned distance from p to the mesh, by a loop over every triangle.
inline double BruteDistance(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    best = std::min(best, TriangleDistance(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]));
  }
  return best;
}

// The generalised winding number of the mesh at p: 1 inside a closed outward-oriented surface, 0
// outside (up to round-off away from the surface).
inline double WindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double sum = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - p, b = mesh.vertices[t[1]] - p, c = mesh.vertices[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    sum += 2 * std::atan2(numerator, denominator);
  }
  return sum / (4 * std::numbers::pi);
}

// The signed distance by brute force: negative where the winding number is above ½.
inline double BruteSignedDistance(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  const double d = BruteDistance(mesh, p);
  return WindingNumber(mesh, p) > 0.5 ? -d : d;
}

// The exact signed distance to the axis-aligned box |x − centre| ≤ half (componentwise): outside the
// length of the excess (rounded edges and corners), inside minus the distance to the nearest face.
inline double BoxSignedDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
  const Eigen::Vector3d q = (p - centre).cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// The box |x − centre| ≤ half as 12 triangles, counter-clockwise seen from outside.
inline TriangleMesh BoxMesh(const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.push_back(centre + Eigen::Vector3d((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                                                     (i & 4) ? half.z() : -half.z()));
  }
  // Each face as a quad a, b, c, d counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.push_back({q[0], q[1], q[2]});
    mesh.triangles.push_back({q[0], q[2], q[3]});
  }
  return mesh;
}

// The icosahedron subdivided `levels` times, projected onto the sphere of `radius` about `centre`.
inline TriangleMesh IcoSphere(int levels, double radius, const Eigen::Vector3d& centre) {
  mesh_test::SubdividedIcosahedron ico = mesh_test::SubdivideIcosahedron(levels);
  TriangleMesh mesh;
  for (const Eigen::Vector3d& v : ico.vertices) mesh.vertices.push_back(centre + radius * v.normalized());
  mesh.triangles = ico.triangles;
  return mesh;
}

// How far the icosphere's triangles lie inside its sphere at most: radius minus the smallest
// distance from the centre to a triangle. Every mesh point is within [radius − this, radius] of the
// centre, so the mesh's distance and the sphere's differ by at most this.
inline double IcoSphereTessellation(const TriangleMesh& mesh, double radius, const Eigen::Vector3d& centre) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    nearest = std::min(nearest, TriangleDistance(centre, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]));
  }
  return radius - nearest;
}

}  // namespace jointsynth::distance_test
