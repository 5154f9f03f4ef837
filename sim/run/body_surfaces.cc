// See body_surfaces.h.
#include "sim/run/body_surfaces.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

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

std::vector<int32_t> NearestVertexIndices(const TriangleMesh& mesh, const TriangleMesh& surface, double cell_mm) {
  JOINTSYNTH_DEMAND(cell_mm > 0);
  std::vector<int32_t> nearest(mesh.vertices.size(), -1);
  if (surface.vertices.empty()) return nearest;
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : surface.vertices) box.extend(p);
  const Eigen::Vector3d lo = box.min();
  Eigen::Vector3i dims;
  for (int a = 0; a < 3; ++a) dims[a] = static_cast<int>(std::floor((box.max()[a] - lo[a]) / cell_mm)) + 1;
  const auto cell_of = [&](const Eigen::Vector3d& p) {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a) c[a] = static_cast<int>(std::floor((p[a] - lo[a]) / cell_mm));
    return c;
  };
  const auto linear = [&](const Eigen::Vector3i& c) {
    return (static_cast<int64_t>(c.z()) * dims.y() + c.y()) * dims.x() + c.x();
  };
  // Counting sort of the surface's vertices by cell: cell k holds order[start[k] .. start[k+1]).
  std::vector<int64_t> start(static_cast<size_t>(dims.prod()) + 1, 0);
  std::vector<int64_t> cell(surface.vertices.size());
  for (size_t i = 0; i < surface.vertices.size(); ++i) ++start[(cell[i] = linear(cell_of(surface.vertices[i]))) + 1];
  for (size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  std::vector<int32_t> order(surface.vertices.size());
  std::vector<int64_t> fill(start.begin(), start.end() - 1);
  for (size_t i = 0; i < surface.vertices.size(); ++i) order[fill[cell[i]]++] = static_cast<int32_t>(i);  // ascending within a cell

  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3d& q = mesh.vertices[v];
    const Eigen::Vector3i c = cell_of(q);
    // Rings of cells at Chebyshev distance r around q's cell (q lies in its cell, so a vertex in ring
    // r + 1 is at least r·cell_mm away): the search stops after ring r when the best is nearer than
    // r·cell_mm (strictly, so that a tie further out still goes to the lower index), or at the ring
    // that reaches the grid's far side. Rings nearer than the grid's box hold no cell: the search
    // starts at the first one that meets it.
    int first_ring = 0, max_ring = 0;
    for (int a = 0; a < 3; ++a) {
      first_ring = std::max({first_ring, -c[a], c[a] - (dims[a] - 1)});
      max_ring = std::max({max_ring, std::abs(c[a]), std::abs(dims[a] - 1 - c[a])});
    }
    double best = std::numeric_limits<double>::infinity();
    int32_t best_index = -1;
    const auto visit = [&](int x, int y, int z) {
      const int64_t k = linear({x, y, z});
      for (int64_t at = start[k]; at < start[k + 1]; ++at) {
        const int32_t i = order[at];
        const double d = (surface.vertices[i] - q).squaredNorm();
        if (d < best || (d == best && i < best_index)) best = d, best_index = i;
      }
    };
    for (int r = first_ring; r <= max_ring; ++r) {
      // The ring's cells inside the grid: whole rows where y or z is on the shell, else its two ends.
      const int x0 = std::max(0, c.x() - r), x1 = std::min(dims.x() - 1, c.x() + r);
      for (int z = std::max(0, c.z() - r); z <= std::min(dims.z() - 1, c.z() + r); ++z)
        for (int y = std::max(0, c.y() - r); y <= std::min(dims.y() - 1, c.y() + r); ++y) {
          if (std::abs(z - c.z()) == r || std::abs(y - c.y()) == r) {
            for (int x = x0; x <= x1; ++x) visit(x, y, z);
          } else {
            if (c.x() - r >= 0 && c.x() - r < dims.x()) visit(c.x() - r, y, z);
            if (r > 0 && c.x() + r >= 0 && c.x() + r < dims.x()) visit(c.x() + r, y, z);
          }
        }
      if (best_index >= 0 && std::sqrt(best) < r * cell_mm) break;
    }
    nearest[v] = best_index;
  }
  return nearest;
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
