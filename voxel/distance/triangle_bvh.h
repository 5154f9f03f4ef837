#pragma once
// TriangleBvh: exact closest points and signed distances to a triangle mesh, over an axis-aligned
// bounding-box tree.
//
//  - Closest point on one triangle: Ericson's Voronoi-region method ("Real-Time Collision
//    Detection", 2005, §5.1.5), which also says which feature holds the closest point: the face, one
//    of its three edges or one of its three corners.
//  - The tree: an AABB tree, built top-down by splitting each node's triangles at the median
//    centroid along the longest axis of their centroid bounds (ties broken by triangle index, so the
//    tree is the same on every run), leaves of at most kLeafSize triangles; O(n log n). It is then
//    collapsed to four children per node, whose four box distances a query computes together (in
//    float, with a margin that keeps them below the exact ones). A query descends the nearer children
//    first and prunes every box farther than the best distance so far.
//  - The sign: the angle-weighted pseudo-normal of the closest feature (Bærentzen & Aanæs, "Signed
//    distance computation using the angle weighted pseudonormal", IEEE TVCG 11(3), 2005): the face
//    normal for a face, the sum of the two face normals for an edge, Σ αᵢ nᵢ over the incident
//    triangles (αᵢ the triangle's angle at the vertex) for a vertex. The point is outside when
//    (p − closest)·pseudo_normal ≥ 0. This is exact for a closed, consistently oriented 2-manifold
//    mesh (CheckClosedMesh, voxel/distance/closed_mesh.h); on other meshes the distance stays exact
//    and the sign is the same rule without that guarantee.
//
// Units and frames: the mesh's (mm, in whatever frame F its vertices are given), counter-clockwise
// seen from outside (voxel/geometry/triangle_mesh.h). A zero-area triangle (collinear corners) has a
// zero normal: it adds nothing to its edges' and corners' pseudo-normals.
//
// The tree copies what it needs from the mesh; the mesh need not outlive it. Queries are const and
// may run concurrently.

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

/// Which part of a triangle holds a closest point.
enum class TriangleFeature : uint8_t {
  kFace,    // the interior
  kEdge,    // local edge e joins corners e and (e + 1) % 3
  kVertex,  // local corner c
};

/// A closest point on the mesh to a query point p.
struct Closest {
  double distance_mm = std::numeric_limits<double>::infinity();  // |p − point| ≥ 0; +inf when none
  /// distance_mm with the pseudo-normal's sign: < 0 inside, > 0 outside, 0 on the surface.
  double signed_distance_mm = std::numeric_limits<double>::infinity();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the mesh, frame F, mm
  int32_t triangle = -1;                            // mesh triangle index; −1: nothing found
  TriangleFeature feature = TriangleFeature::kFace;
  /// kFace: the triangle index; kEdge: the local edge 0..2; kVertex: the mesh vertex index.
  int32_t feature_index = -1;
  /// The feature's angle-weighted pseudo-normal (not normalised; unit for a face).
  Eigen::Vector3d pseudo_normal = Eigen::Vector3d::Zero();

  bool found() const { return triangle >= 0; }
};

class TriangleBvh {
 public:
  static constexpr int kLeafSize = 4;

  TriangleBvh() = default;
  /// The tree over `mesh` (F×3 triangles into V×3 vertices). Pre: every index in [0, V), coordinates
  /// finite (ReadMesh guarantees both). An empty mesh gives a tree that finds nothing.
  explicit TriangleBvh(const TriangleMesh& mesh);

  /// The closest point of the mesh to p_F (mm), searched within max_distance_mm: when no point of the
  /// mesh is closer than that, the result has found() false and distance_mm = +inf. Ties between
  /// equally close points go to the first one the (deterministic) descent meets.
  Closest ClosestPoint(const Eigen::Vector3d& p_F, double max_distance_mm =
                                                       std::numeric_limits<double>::infinity()) const;

  /// As ClosestPoint, starting from the distance to triangle `hint_triangle` (a mesh triangle index,
  /// e.g. the answer for a nearby point) as an upper bound, which prunes the descent from the start.
  /// The distance found is the same as without the hint (the closest point may differ where several
  /// are equally close). Pre: 0 ≤ hint_triangle < triangle_count().
  Closest ClosestPointWithHint(const Eigen::Vector3d& p_F, int32_t hint_triangle,
                               double max_distance_mm = std::numeric_limits<double>::infinity()) const;

  /// The exact signed distance (mm): negative inside, by the closest feature's pseudo-normal.
  /// Pre: triangle_count() > 0.
  double SignedDistance_mm(const Eigen::Vector3d& p_F) const;

  int32_t triangle_count() const { return static_cast<int32_t>(corners_.size()); }
  int32_t node_count() const { return static_cast<int32_t>(nodes_.size()); }
  /// Heap bytes held (triangles, pseudo-normals, nodes).
  int64_t MemoryBytes() const;

 private:
  // A triangle in tree order: its corners (read by every leaf test) apart from what only the final
  // sign needs.
  struct Corners {
    Eigen::Vector3d a, b, c;      // corners 0, 1, 2
    Eigen::Vector3d unit_normal;  // zero for a zero-area triangle
  };
  struct Normals {
    Eigen::Vector3d face;                    // unit, or zero for a zero-area triangle
    std::array<Eigen::Vector3d, 3> edge;     // local edge e: pseudo-normal of edge (e, e + 1)
    std::array<Eigen::Vector3d, 3> vertex;   // local corner c: angle-weighted pseudo-normal
    std::array<int32_t, 3> mesh_vertex;      // mesh vertex indices
    int32_t mesh_triangle = 0;               // index in the input mesh
  };
  // A node of the 4-wide tree: up to four children's boxes, one array per axis and bound so that
  // the four distances are computed together. Boxes are relative to origin_, in float, rounded
  // outwards; an empty slot has lo = +inf, hi = −inf.
  struct Node {
    float lo[3][4], hi[3][4];
    int32_t child[4];  // inner: node index; leaf: first tree-order triangle; empty: −1
    int32_t count[4];  // leaf: its triangle count (> 0); inner or empty: 0
  };
  struct Best {
    double distance2 = 0;
    int32_t slot = -1;  // tree-order triangle
  };

  struct Binary;  // a node of the binary tree the 4-wide one is collapsed from (triangle_bvh.cc)
  static std::vector<Binary> BuildBinaryTree(const TriangleMesh& mesh, std::vector<int32_t>* order);
  static std::vector<int32_t> FourChildren(const std::vector<Binary>& binary, int32_t b);
  void Collapse(const std::vector<Binary>& binary);
  void Descend(const Eigen::Vector3d& p, Best& best) const;
  Closest Finish(const Eigen::Vector3d& p, const Best& best) const;

  std::vector<Corners> corners_;              // tree order
  std::vector<Normals> normals_;              // tree order
  std::vector<int32_t> slot_of_mesh_triangle_;  // mesh triangle index -> index in triangles_
  std::vector<Node> nodes_;                      // nodes_[0] is the root
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // the mesh box's centre
  double box_extent_ = 0;                        // max |box coordinate| relative to origin_
};

}  // namespace jointsynth
