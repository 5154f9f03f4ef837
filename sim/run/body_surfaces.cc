// See body_surfaces.h.
#include "sim/run/body_surfaces.h"

#include "voxel/base/demand.h"
#include "voxel/geometry/marching_cubes.h"

namespace jointsynth {

BodySurfaces::BodySurfaces(const VoxelBody& fixed, const VoxelBody& moving, const ContactAreaOptions& options,
                           bool measure_moving, PatchBodies patches)
    : fixed_(&fixed), moving_(&moving), measure_moving_(measure_moving) {
  // The display surface: the occupancy's 0.5 level, i.e. the body's boundary (half-way between an
  // inside and an outside voxel centre). The thesis's contact-area surface (surface_, at options.iso)
  // is a measurement and stays as it is; on a 0/1 field both levels cross the same lattice edges, so
  // the two meshes have the same cells, triangles and vertex order, only the positions differ.
  MarchingCubesOptions mc;
  mc.iso = kDisplayIso;
  MarchingCubesResult f = RunMarchingCubes(fixed.grid(), mc);
  MarchingCubesResult m = RunMarchingCubes(moving.grid(), mc);
  fixed_mesh_ = std::move(f.mesh);
  moving_mesh_ = std::move(m.mesh);
  cells_[0] = std::move(f.cells);
  cells_[1] = std::move(m.cells);
  for (int b = 0; b < 2; ++b)
    if (patches == PatchBodies::kBoth || (b == 1) == measure_moving)
      surface_[b] = ContactSurface::Build(b == 0 ? fixed : moving, options);
}

std::vector<float> BodySurfaces::PatchScalar(const Eigen::Isometry3d& motion_W, ContactAreaScratch& scratch) const {
  return Patch(measure_moving_ ? SurfaceBody::kMoving : SurfaceBody::kFixed, motion_W, scratch).vertex;
}

BodyPatch BodySurfaces::Patch(SurfaceBody body, const Eigen::Isometry3d& motion_W, ContactAreaScratch& scratch) const {
  const int b = body == SurfaceBody::kMoving ? 1 : 0;
  JOINTSYNTH_DEMAND(surface_[b].has_value());
  const VoxelBody& measured = b == 1 ? *moving_ : *fixed_;
  const VoxelBody& other = b == 1 ? *fixed_ : *moving_;
  const Eigen::Isometry3d X_WM = b == 1 ? X_WMoving(motion_W) : X_WFixed();
  const Eigen::Isometry3d X_WO = b == 1 ? X_WFixed() : X_WMoving(motion_W);
  const std::vector<int64_t> counted =
      ComputeContactCells(measured, *surface_[b], other, X_WM.inverse() * X_WO, scratch);
  const TriangleMesh& mesh = b == 1 ? moving_mesh_ : fixed_mesh_;
  BodyPatch patch;
  patch.vertex.assign(mesh.vertices.size(), 0.0f);
  patch.triangle.assign(mesh.triangles.size(), 0.0f);
  const Eigen::Vector3i& dims = measured.grid().dims();
  size_t next = 0;  // both lists are in CellLinearIndex order
  for (const MarchingCubesCell& cell : cells_[b]) {
    const int64_t id = CellLinearIndex(dims, cell.cell_ijk);
    while (next < counted.size() && counted[next] < id) ++next;
    if (next == counted.size()) break;
    if (counted[next] != id) continue;
    for (int32_t t = cell.first_triangle; t < cell.first_triangle + cell.triangle_count; ++t) {
      patch.triangle[t] = 1.0f;
      for (int32_t v : mesh.triangles[t]) patch.vertex[v] = 1.0f;
    }
  }
  return patch;
}

Eigen::AlignedBox3d BodySurfaces::WorldBounds(const std::vector<Eigen::Isometry3d>& motions_W) const {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : fixed_mesh_.vertices) box.extend(X_WFixed() * p);
  Eigen::AlignedBox3d moving_G;
  for (const Eigen::Vector3d& p : moving_mesh_.vertices) moving_G.extend(p);
  if (moving_G.isEmpty()) return box;
  for (const Eigen::Isometry3d& motion : motions_W)
    for (int c = 0; c < 8; ++c)
      box.extend(X_WMoving(motion) * moving_G.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  return box;
}

}  // namespace jointsynth
