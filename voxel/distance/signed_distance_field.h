#pragma once
// SignedDistanceField: the signed distance s(p) to a closed triangle mesh, sampled exactly on a
// lattice in a narrow band around the surface and interpolated with a C¹ tricubic, for queries of
// value, gradient and Hessian in ~100 ns.
//
// What it is:
//  - s < 0 inside, > 0 outside, |s| the distance to the mesh (mm) in the mesh's frame F. Lattice
//    nodes sit at ijk·h in F (ijk integers, h = spacing_mm); their values are the exact signed
//    distances of TriangleBvh (voxel/distance/triangle_bvh.h: Ericson's closest point, Bærentzen &
//    Aanæs's pseudo-normal sign), rounded to float.
//  - Between nodes: Catmull-Rom (cubic convolution with a = −½, Keys 1981) along each axis, the
//    tensor product over the 4×4×4 nodes around the point's cell. It interpolates the nodes, is C¹
//    everywhere (its gradient is continuous across cell faces) and reproduces quadratics exactly.
//    gradient_F is its analytic gradient; hessian_F its exact second derivative, cell by cell (the
//    second derivative jumps across cell faces: use it for implicit derivatives, not for a Newton
//    step's continuity).
//  - The band: wherever −band_inside_mm ≤ s ≤ band_outside_mm the field is the interpolant of exact
//    nodes, all 64 of them (the nodes one cell below and two above the band's cells are exact too).
//    Where the interpolant leaves the band the sample is clamped: distance_mm = −band_inside_mm or
//    +band_outside_mm, gradient and Hessian zero, in_band false. The clamp keeps s continuous.
//  - Accuracy: the interpolant is within O(h³) of the exact distance where the distance is smooth.
//    Where it has a kink at the lattice's scale (the medial axis: the bisector inside a convex edge,
//    the ridge outside a concave one, the middle of a thin wall; and around a sharp edge or corner
//    of the mesh itself) it rounds the kink off by up to ~0.19·h·|jump of ∇s|. Measured at the
//    default 0.5 mm on the Norm_01 calcaneus (voxel/README.md): max 0.014 mm, RMS 0.002 mm where the
//    exact gradient turns by less than 30° over the 4×4×4 nodes read; max 0.08 mm near kinks.
//
// Storage: the lattice is cut into bricks of kBrickCells³ cells; only bricks that can hold band
// points are kept (a dense table of brick slots over the mesh's box grown by the outer band; a
// brick wholly beyond the band is marked outside or inside). A kept brick stores its
// (kBrickCells + 3)³ node values as floats (cells 0..7 read nodes −1..9, so a query reads one
// brick), one flag per cell: exact (its 64 nodes are exact) or beyond the band on one side, and one
// float per cell: a lower bound of the interpolant over the cell. Along each axis a cell's
// Catmull-Rom cubic through nodes v₋₁, v₀, v₁, v₂ has the Bézier control points
//   v₀,  v₀ + (v₁ − v₋₁)/6,  v₁ − (v₂ − v₀)/6,  v₁
// (its end values and end slopes (v₁ − v₋₁)/2, (v₂ − v₀)/2 per cell); the tensor product's 4³
// control points bound it over the cell (the convex hull property), so their minimum, rounded down
// to float, is the bound. On the Norm_01 calcaneus at the default options: 2,022 bricks, 16 MB.
//
// Build: (1) the exact distance at every brick's centre chooses the bricks (s is 1-Lipschitz);
// (2) exact distances at every other node of a kept brick bound s over each cell (from the eight
// around it), which chooses the exact cells; (3) the nodes those cells read are computed, each once,
// by the brick that owns it; (4) each exact cell's lower bound from its nodes. Deterministic and
// bitwise independent of the thread count.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "voxel/base/error.h"
#include "voxel/base/grid.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

struct SignedDistanceFieldOptions {
  double spacing_mm = 0.5;       // lattice spacing h (> 0)
  double band_inside_mm = 2.0;   // the band reaches this far inside (≥ 0)
  double band_outside_mm = 3.0;  // ... and this far outside (≥ 0)
};

/// One query of the field at a point p_F.
struct DistanceSample {
  double distance_mm = 0;                                 // s(p); clamped to the band (see in_band)
  Eigen::Vector3d gradient_F = Eigen::Vector3d::Zero();   // ∇s (dimensionless, ~unit in the band); 0 off it
  Eigen::Matrix3d hessian_F = Eigen::Matrix3d::Zero();    // ∇∇s (1/mm); only when asked for; 0 off the band
  bool in_band = false;  // false: p is beyond the band and distance_mm is the clamp value
};

/// What a build did (for benchmarks and reports).
struct SignedDistanceFieldStats {
  int64_t bricks_in_table = 0;   // the dense brick table's size
  int64_t bricks_kept = 0;       // bricks that can hold band points
  int64_t nodes_computed = 0;    // exact distances at lattice nodes (the coarse ones that choose the
                                 // exact cells included; a node is computed once, but for a coarse node
                                 // of a brick that is not kept, once per kept neighbour)
  int64_t brick_queries = 0;     // exact distances at brick centres, to choose the bricks
};

class SignedDistanceField {
  friend class SignedDistanceFieldBuilder;  // FromMesh's steps (signed_distance_field_build.cc)

 public:
  static constexpr int kBrickCells = 8;
  static constexpr int kBrickNodes = kBrickCells + 3;  // nodes per axis of a kept brick: −1 .. 9

  SignedDistanceField() = default;

  /// The field of `mesh_F` (mm, frame F, counter-clockwise seen from outside). Errors (field "mesh"
  /// or the option's name): a mesh that does not bound a solid (CheckClosedMesh,
  /// voxel/distance/closed_mesh.h: empty, open, non-manifold, inconsistently oriented, inside out),
  /// a spacing that is not positive and finite, a negative band, or a lattice too large
  /// (GridSizeProblem, voxel/support/size_limits.h). threads ≥ 1.
  static Expected<SignedDistanceField> FromMesh(const TriangleMesh& mesh_F, const SignedDistanceFieldOptions& options,
                                                int threads = 1);

  /// The field of a voxel body's occupancy, in its grid frame G: of OccupancySurface_G(grid).
  /// Errors: as FromMesh; a grid with no occupied voxel has no surface ("mesh: has no triangles").
  static Expected<SignedDistanceField> FromOccupancy(const VoxelGrid& grid, const SignedDistanceFieldOptions& options,
                                                     int threads = 1);

  /// The sample at p_F (any point; non-finite coordinates give the outside clamp). The Hessian is
  /// computed only when want_hessian (else left zero).
  DistanceSample Evaluate(const Eigen::Vector3d& p_F, bool want_hessian = false) const;
  /// Evaluate(p_F).distance_mm, without the derivatives.
  double Distance_mm(const Eigen::Vector3d& p_F) const;
  /// A lower bound of Distance_mm over p_F's whole lattice cell, read from one stored float: for a
  /// cell of exact nodes the smallest Bézier control point of its tricubic (above), else the clamp
  /// value. Distance_mm(p) ≥ DistanceLowerBound_mm(p) for every p; the bound is within about the
  /// cell's diagonal √3·h times |∇s| of Distance_mm (it holds over the cell, not at the point). For
  /// culling samples that cannot reach a threshold without interpolating (voxel/contact/winkler_layer.h).
  double DistanceLowerBound_mm(const Eigen::Vector3d& p_F) const;
  /// A bound on |∇s| over the whole field, from the interpolant's weights alone: along an axis the
  /// Catmull-Rom derivative is a combination of the three node differences it spans with absolute
  /// coefficients summing to at most 3/2 (at mid-cell), the other two axes' weights have absolute sums
  /// at most 5/4 each, and the nodes are distances (1-Lipschitz, so a difference is at most h): each
  /// partial derivative is at most 3/2 · (5/4)² = 2.34, |∇s| at most √3 times that, 4.06, rounded up
  /// to 4.1 for the nodes' float rounding. The clamp can only lower it; where a cell beyond the band
  /// meets an exact one, s steps by at most the interpolation error (header).
  static constexpr double kGradientBound = 4.1;

  const SignedDistanceFieldOptions& options() const { return options_; }
  double spacing_mm() const { return options_.spacing_mm; }
  double band_inside_mm() const { return options_.band_inside_mm; }
  double band_outside_mm() const { return options_.band_outside_mm; }
  const SignedDistanceFieldStats& stats() const { return stats_; }
  /// Heap bytes held (node values and the brick table).
  int64_t MemoryBytes() const;

 private:
  // A sample beyond the band on the given side.
  DistanceSample Clamped(bool inside) const;

  SignedDistanceFieldOptions options_;
  double inverse_spacing_ = 2.0;
  Eigen::Vector3i origin_cell_ = Eigen::Vector3i::Zero();  // lattice index of cell 0 of brick 0
  Eigen::Vector3i brick_dims_ = Eigen::Vector3i::Zero();   // bricks per axis in the table
  std::vector<int32_t> brick_slot_;  // x fastest; ≥ 0: kept brick, kOutside / kInside: beyond the band
  std::vector<float> values_;        // kept brick b's nodes at [b·kBrickNodes³, (b + 1)·kBrickNodes³), x fastest
  std::vector<uint8_t> cell_flags_;  // kept brick b's cells at [b·kCellsPerBrick, ...), x fastest
  std::vector<float> cell_lower_mm_;  // ... and each cell's lower bound (DistanceLowerBound_mm), clamped
  SignedDistanceFieldStats stats_;

  static constexpr int kCellsPerBrick = kBrickCells * kBrickCells * kBrickCells;
  static constexpr int32_t kOutside = -1;  // brick slots beyond the band
  static constexpr int32_t kInside = -2;
  static constexpr uint8_t kCellExact = 0;  // cell flags: its 64 nodes are exact
  static constexpr uint8_t kCellOutside = 1;  // wholly beyond the band, outside
  static constexpr uint8_t kCellInside = 2;   // ... inside
};

/// A voxel body's surface for its distance field: marching cubes (voxel/geometry/marching_cubes.h)
/// of the occupancy at 0.5, i.e. on the voxels' boundary (through the midpoints between inside and
/// outside voxel centres), in the grid frame G (mm). Closed, welded, consistently oriented and
/// without zero-area triangles; empty when no voxel is occupied.
TriangleMesh OccupancySurface_G(const VoxelGrid& grid);

namespace internal {
/// For tests: whether the tricubic may use AVX where the processor has it (it does by default; the
/// SSE2 and the AVX sums give the same bits). Returns the previous setting.
bool SetTricubicAvx(bool enabled);
}  // namespace internal

}  // namespace jointsynth
