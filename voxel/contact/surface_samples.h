#pragma once
// SurfaceSamples: a body's surface as points with area weights and outward normals, the quadrature of
// the congruence criterion's elastic layer (voxel/contact/winkler_layer.h).
//
// From a closed triangle mesh (CCW seen from outside; a mesh body's own file, or the marching-cubes
// surface of a label map's occupancy) each vertex v becomes one sample with
//   area a_v = Σ over the triangles t that use v of area(t)/3   (so Σ_v a_v is the mesh's area), and
//   normal n_v = Σ_t area(t)·n_t / |Σ_t area(t)·n_t|           (the area-weighted vertex normal).
// Samples with a_v = 0 (unused vertices) are dropped.
//
// Frames: points and normals are in the body's grid frame G (mm), the frame its VoxelBody's grid and
// brick index use, so that the broad phase's moving-brick mask (bridge/collision/broad_phase.h) culls
// samples: each sample belongs to one brick of `body.bricks()`, and the samples are stored brick by
// brick (BrickIndex order), sample order inside a brick by vertex index. A sample lies inside its
// brick's box [(lo − ½)·h, (hi + ½)·h] grown by slack_mm() (the largest distance of a sample from its
// brick's box: mesh vertices lie within about a voxel of the voxelised body's occupied cubes), which
// the broad phase's reach must add.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "voxel/base/body.h"
#include "voxel/base/error.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

class SurfaceSamples {
 public:
  SurfaceSamples() = default;
  /// Samples of `mesh_G` (the body's surface in its grid frame G, mm), grouped by the bricks of
  /// `body`. An Error when the mesh has no triangle of positive area, or when a vertex lies farther
  /// than max_slack_mm from every brick of `body` (the mesh and the voxel body do not match).
  /// Triangles with an edge longer than max_edge_mm are first bisected (RefineForSampling), so that the
  /// samples are never farther apart than that however coarse the mesh: vertex quadrature of a layer
  /// about 1–3 mm thick needs samples closer than the layer is thick (a box written as 12 triangles
  /// would otherwise be 8 samples, each carrying a third of the long side faces beside it).
  static Expected<SurfaceSamples> Build(const TriangleMesh& mesh_G, const VoxelBody& body,
                                        double max_slack_mm, double max_edge_mm = kMaxSampleEdge_mm);
  /// The default sample spacing (mm): below the thinnest layer (the scanned gap less the stability
  /// variants' 0.5 mm, or a uniform cartilage_mm ≥ 1 mm). Segmented bone surfaces (marching cubes at
  /// 0.5–1 mm voxels, or the data sets' STL meshes, edges ≤ 0.9 mm) are left as they are.
  static constexpr double kMaxSampleEdge_mm = 1.0;

  int64_t size() const { return static_cast<int64_t>(areas_mm2_.size()); }
  const std::vector<Eigen::Vector3d>& points_G_mm() const { return points_G_mm_; }
  const std::vector<Eigen::Vector3d>& normals_G() const { return normals_G_; }
  const std::vector<double>& areas_mm2() const { return areas_mm2_; }
  /// Samples of brick b (BrickIndex order) are [brick_first()[b], brick_first()[b + 1]).
  const std::vector<int32_t>& brick_first() const { return brick_first_; }
  double slack_mm() const { return slack_mm_; }
  double total_area_mm2() const { return total_area_mm2_; }
  /// Optional per-sample layer thicknesses (mm, ≥ 0; the congruence layer that fills the scanned joint
  /// space): empty, or one per sample in sample order. Pre: thickness_mm.size() == size(), each ≥ 0.
  void SetLayerThickness(std::vector<double> thickness_mm);
  const std::vector<double>& layer_thickness_mm() const { return layer_thickness_mm_; }
  bool has_layer_thickness() const { return !layer_thickness_mm_.empty(); }

 private:
  std::vector<Eigen::Vector3d> points_G_mm_;
  std::vector<Eigen::Vector3d> normals_G_;
  std::vector<double> areas_mm2_;
  std::vector<int32_t> brick_first_;  // size bricks + 1
  std::vector<double> layer_thickness_mm_;
  double slack_mm_ = 0;
  double total_area_mm2_ = 0;
};

/// The mesh with every triangle whose longest edge exceeds max_edge_mm split at that edge's midpoint,
/// repeatedly, until no edge is longer (longest-edge bisection: the children's angles stay bounded
/// below). A midpoint is shared by the triangles that split the same edge; a neighbour that does not
/// split it leaves a T-junction, which the area quadrature does not mind. The total area is unchanged,
/// and a mesh with no edge over max_edge_mm is returned as it is (same vertices, same order).
/// Pre: max_edge_mm > 0.
TriangleMesh RefineForSampling(const TriangleMesh& mesh, double max_edge_mm);

/// The largest distance of a vertex of `mesh_G` (grid frame mm) from the boxes of `body`'s bricks:
/// how far the mesh can stick out of the voxel body's occupied cubes (a broad-phase slack).
double MeshSlackFromBricks_mm(const TriangleMesh& mesh_G, const VoxelBody& body);

}  // namespace jointsynth
