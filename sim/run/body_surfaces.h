#pragma once
// The two bodies' surfaces for rendering and export (render/export commands): each voxel body's
// display surface, marching cubes (voxel/geometry/marching_cubes.h) of its occupancy at 0.5, i.e. on the
// body's boundary (the thesis's contact-area surface at iso 1 runs through the boundary voxels'
// centres, h/2 inside), computed once; and the contact patch per pose as a per-vertex scalar on the
// measured body's display surface, computed with the thesis's contact-cell rule
// (voxel/contact/contact_area.h, on its own unchanged surface) without re-running marching cubes.
//
// With PatchBodies::kBoth it also gives each body's own patch: the same rule with that body as the
// measured one and the other as the other (the patch on the talus is the talus's cells that meet the
// calcaneus), for exports that colour both bones.
//
// BodySurfaces builds and owns the thesis ContactSurfaces it needs, whatever area model the scene's
// method measures with: the robust method's smooth area (voxel/contact/smooth_contact_area.h) has no
// voxel-set surface, and the display must not depend on which model the run used.
//
// Frames: surfaces are in each body's grid frame G (mm); the fixed one is placed by X_WG(fixed),
// the moving one at a step by motion_W · X_WG(moving), where motion_W is the step's rigid motion
// (transforms.csv, world → world).

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "voxel/base/body.h"
#include "voxel/contact/contact_area.h"
#include "voxel/geometry/marching_cubes.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

enum class SurfaceBody { kFixed, kMoving };
/// Which bodies' patches a BodySurfaces can give: the measured body's only, or both.
enum class PatchBodies { kMeasured, kBoth };

/// One body's contact patch at a step, on its display surface: per triangle 1 when the triangle
/// belongs to a counted cell, else 0; per vertex 1 on every vertex of those triangles, else 0.
struct BodyPatch {
  std::vector<float> vertex, triangle;
  std::vector<float> depth;  // per vertex (mm), when the caller adds one (sim/run/contact_depth.h); else empty
};

/// For every vertex of `mesh`, the index of the nearest vertex of `surface` (Euclidean distance,
/// ties to the lower index; both in one frame, mm): how a mesh body's drawing takes the contact patch
/// of its display surface (a mesh vertex is in the patch when its nearest display vertex is). Exact,
/// by a uniform grid of cells of `cell_mm` (> 0) searched ring by ring. All −1 when `surface` has no
/// vertex.
std::vector<int32_t> NearestVertexIndices(const TriangleMesh& mesh, const TriangleMesh& surface, double cell_mm);

class BodySurfaces {
 public:
  static constexpr double kDisplayIso = 0.5;  // the occupancy level of the display surface

  /// `options` are the contact-area options of the thesis surface built over the measured body
  /// (fixed unless measure_moving), and over the other one too with PatchBodies::kBoth. Both bodies
  /// must outlive this object.
  BodySurfaces(const VoxelBody& fixed, const VoxelBody& moving, const ContactAreaOptions& options,
               bool measure_moving, PatchBodies patches = PatchBodies::kMeasured);

  const TriangleMesh& fixed_G() const { return fixed_mesh_; }
  const TriangleMesh& moving_G() const { return moving_mesh_; }
  Eigen::Isometry3d X_WFixed() const { return fixed_->grid().X_WG(); }
  Eigen::Isometry3d X_WMoving(const Eigen::Isometry3d& motion_W) const { return motion_W * moving_->grid().X_WG(); }
  bool measure_moving() const { return measure_moving_; }

  /// The measured body's per-vertex contact scalar at the step with motion `motion_W`: 1 on every
  /// vertex of a counted cell's triangles, 0 elsewhere (the same values as
  /// BuildContactPatchMeshes(...).surface.vertex_scalar). One value per measured-surface vertex.
  std::vector<float> PatchScalar(const Eigen::Isometry3d& motion_W, ContactAreaScratch& scratch) const;

  /// `body`'s own patch at the step with motion `motion_W` (for the measured body, its vertex values
  /// are PatchScalar's). Pre: `body` is the measured one, or PatchBodies::kBoth (demanded).
  BodyPatch Patch(SurfaceBody body, const Eigen::Isometry3d& motion_W, ContactAreaScratch& scratch) const;

  /// World bounds of the fixed surface and of the moving surface at every motion in `motions_W`.
  Eigen::AlignedBox3d WorldBounds(const std::vector<Eigen::Isometry3d>& motions_W) const;

 private:
  const VoxelBody* fixed_;
  const VoxelBody* moving_;
  bool measure_moving_;
  std::optional<ContactSurface> surface_[2];  // the thesis surface over [fixed, moving], built here when needed
  TriangleMesh fixed_mesh_, moving_mesh_;
  std::vector<MarchingCubesCell> cells_[2];   // [fixed, moving], in CellLinearIndex order
};

}  // namespace jointsynth
