#pragma once
// The thesis's contact area (docs/method.md#contact-area, thesis §4.3.3), measured over one body M ("measured")
// against the other body O:
//  1. Intersection set: the occupied voxels w of M that some transformed voxel centre of O lies
//     within field_vox of (inclusive, with ParabolicKernel::kReachTolerance = 1e-9 voxel).
//  2. Perimeter: the occupied voxels of M with at least one empty neighbour (6, 18 or 26; the
//     default 26 is the thesis's "six-connected perimeter"). Outside M's grid counts as empty.
//  3. Contact set K = perimeter ∩ intersection.
//  4. Marching cubes (voxel/geometry/marching_cubes.h) on M's 0/1 occupancy with one layer of zero padding at
//     `iso`. A cell's triangles count when *every inside corner of the cell* is in K, and
//     A = Σ triangle areas of the counted cells, in mm² (vox² · h²).
//
// The measure is not symmetric: the area over the moving body is the same function with
// M = moving, O = fixed and X_MO inverted (X_MO = X_WM⁻¹·X_WO in both cases).
//
// Cost: ContactSurface::Build does the M-only work once (perimeter classes, per-case cell areas).
// An evaluation scatters every O voxel centre into M's lattice neighbourhood (no scan of M), then
// visits only the 8 cells around each contact voxel. A ContactSurface is immutable and may be shared
// by threads; each thread passes its own ContactAreaScratch.
//
// Results are exact set computations plus a sum in a fixed order (counts per case, then Σ over the
// 256 cases), so they do not depend on the order O's voxels are visited in, or on skipped bricks
// that reach nothing: a culled evaluation is bitwise identical to the unculled one.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "voxel/base/body.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

struct ContactAreaOptions {
  double iso = 1.0;        // marching-cubes threshold on M's 0/1 field; 0 < iso ≤ 1
  double field_vox = 1.0;  // reach of the intersection set, voxels; > 0
  int perimeter = 26;      // neighbourhood of the perimeter test: 6, 18 or 26
};

/// A one-line message naming the bad field (e.g. "perimeter: expected 6, 18 or 26, got 8"), or
/// nothing when the options are valid. Scene loaders call it and wrap the message in an Error.
std::optional<std::string> CheckContactAreaOptions(const ContactAreaOptions& options);

/// What depends on M alone: its perimeter and the area of each marching-cubes case.
class ContactSurface {
 public:
  ContactSurface() = default;
  /// Pre: CheckContactAreaOptions(options) passes (demanded).
  static ContactSurface Build(const VoxelBody& measured, const ContactAreaOptions& options = {});

  const ContactAreaOptions& options() const { return options_; }
  const Eigen::Vector3i& dims() const { return dims_; }
  double voxel_mm() const { return voxel_mm_; }
  int64_t perimeter_voxels() const { return perimeter_voxels_; }
  /// True when ijk is an occupied voxel of M on its perimeter; false outside M's grid.
  bool IsPerimeter(const Eigen::Vector3i& ijk) const;
  /// Area in mm² of one cell of M's 0/1 field with the given case (MarchingCubesCell::inside_corners).
  double CaseArea_mm2(int case_index) const { return case_area_mm2_[case_index]; }

  // Internal layout, for ComputeContactArea: per padded voxel (VoxelBody::PaddedIndex order),
  // 0 = empty, 1 = occupied interior, 2 = occupied perimeter.
  static constexpr uint8_t kEmpty = 0, kInterior = 1, kPerimeter = 2;
  const std::vector<uint8_t>& padded_class() const { return class_; }
  const Eigen::Vector3i& padded_dims() const { return padded_dims_; }
  /// Inclusive index box of M's occupied voxels.
  const Eigen::Vector3i& occupied_lo() const { return occupied_lo_; }
  const Eigen::Vector3i& occupied_hi() const { return occupied_hi_; }
  bool CaseHasTriangles(int case_index) const { return case_has_triangles_[case_index] != 0; }

 private:
  ContactAreaOptions options_;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i padded_dims_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i occupied_lo_ = Eigen::Vector3i::Zero(), occupied_hi_ = Eigen::Vector3i::Zero();
  double voxel_mm_ = 1.0;
  int64_t perimeter_voxels_ = 0;
  std::vector<uint8_t> class_;
  std::array<double, 256> case_area_mm2_{};
  std::array<uint8_t, 256> case_has_triangles_{};
};

/// Mutable per-thread buffers of an evaluation (a bit per voxel of M and the lists of marked voxels).
/// Reusable across evaluations and across bodies; not shared between threads.
class ContactAreaScratch {
 public:
  ContactAreaScratch() = default;

 private:
  friend class ContactAreaEvaluation;  // contact_area.cc
  std::vector<uint64_t> bits_;         // one bit per padded voxel of M; all zero between calls
  std::vector<int64_t> intersection_;  // padded indices of the intersection set (unordered)
  std::vector<int64_t> contact_;       // padded indices of K (unordered)
};

struct ContactAreaResult {
  double area_mm2 = 0;              // A ≥ 0; 0 when no contact cell counts
  int64_t intersection_voxels = 0;  // |intersection set|
  int64_t contact_voxels = 0;       // |K|
  int64_t cells_counted = 0;        // counted cells holding ≥ 1 triangle (some may have area 0)
  int64_t voxels_visited = 0;       // O voxels whose centre was transformed (in unmasked bricks)
};

/// The contact area over `measured` (M) against `other` (O) placed by X_MO (O's grid frame mm → M's
/// grid frame mm, i.e. X_WM⁻¹·X_WO). Pre: surface was built from `measured`; equal voxel_mm.
///
/// other_brick_mask, when non-empty, has one entry per O.bricks().bricks() entry; bricks with 0 are
/// skipped. As for ComputeOverlapVolume, the caller guarantees that skipped bricks reach no voxel of
/// M, and the result is then bitwise identical to the unmasked one.
ContactAreaResult ComputeContactArea(const VoxelBody& measured, const ContactSurface& surface,
                                     const VoxelBody& other, const Eigen::Isometry3d& X_MO,
                                     ContactAreaScratch& scratch,
                                     std::span<const uint8_t> other_brick_mask = {});

/// M's intersection set as sorted grid linear indices (VoxelGrid::LinearIndex). For tests and culling.
std::vector<int64_t> ComputeIntersectionSet(const VoxelBody& measured, const ContactSurface& surface,
                                            const VoxelBody& other, const Eigen::Isometry3d& X_MO,
                                            ContactAreaScratch& scratch,
                                            std::span<const uint8_t> other_brick_mask = {});

/// The counted cells as sorted CellLinearIndex values (voxel/geometry/marching_cubes.h), including cells
/// whose triangles have zero area.
std::vector<int64_t> ComputeContactCells(const VoxelBody& measured, const ContactSurface& surface,
                                         const VoxelBody& other, const Eigen::Isometry3d& X_MO,
                                         ContactAreaScratch& scratch,
                                         std::span<const uint8_t> other_brick_mask = {});

/// For rendering and export, in M's grid frame (mm).
struct ContactPatchMeshes {
  TriangleMesh surface;  // M's whole surface at options().iso; vertex_scalar 1 on the vertices of
                         // counted cells' triangles, 0 elsewhere
  TriangleMesh patch;    // the counted cells' triangles alone (re-indexed, no vertex_scalar)
  double area_mm2 = 0;   // the patch's area (equals ComputeContactArea's up to round-off)
};
ContactPatchMeshes BuildContactPatchMeshes(const VoxelBody& measured, const ContactSurface& surface,
                                           const VoxelBody& other, const Eigen::Isometry3d& X_MO,
                                           std::span<const uint8_t> other_brick_mask = {});

}  // namespace jointsynth
