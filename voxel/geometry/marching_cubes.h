#pragma once
// Marching cubes (Lorensen & Cline 1987) with the full 256-case table, on a scalar lattice. It is
// the polygonisation step of the thesis's contact area (docs/method.md#contact-area, thesis §4.3.3), and it is general:
// 0/1 occupancy or smooth (float) fields at any iso threshold.
//
// Conventions:
//  - The lattice holds dims.x × dims.y × dims.z values, x fastest (the VoxelGrid linear index), and
//    lattice point ijk sits at ijk·spacing_mm in the grid frame G (voxel/base/grid.h: voxel centres).
//  - One layer of zero padding surrounds the lattice: values at indices −1 and dims are 0, so a body
//    touching its lattice boundary still gives a closed surface (as long as iso > 0).
//  - A lattice point is *inside* when its value ≥ iso. A vertex lies on every lattice edge whose ends
//    are one inside and one outside, linearly interpolated from the inside end p_in:
//    p = p_in + (iso − v_in)/(v_out − v_in)·(p_out − p_in). On a 0/1 field at iso 1 every vertex
//    therefore sits exactly on an inside voxel centre (docs/method.md#contact-area.5: a whole n³ cube has area 6(n−1)²).
//  - Cells are the unit cubes between lattice points, including the padding layer: cell ijk has its
//    lower corner at lattice point ijk, each coordinate in [−1, dims − 1].
//  - Cube corner c (0..7) is at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1) from the cell's lower
//    corner. The case index of a cell has bit c set when corner c is inside. Cube edge e (0..11)
//    joins corners kMcEdgeCorners[e] and runs along axis e / 4 (0..3: x, 4..7: y, 8..11: z).
//  - The output mesh is welded: one vertex per crossed lattice edge (identified by lattice edge, not
//    by position, so coincident positions on a 0/1 field at iso 1 stay distinct vertices). It is
//    closed (every edge shared by exactly two triangles) and consistently oriented, counter-
//    clockwise seen from outside (normals point from inside to outside, voxel/geometry/triangle_mesh.h).
//
// The table is generated once (at first use), not typed in: on each cube face the contour segments
// are fixed by the face's corner signs alone, and an ambiguous face (two diagonal corners inside) is
// always resolved by *separating* its inside corners. Neighbouring cells therefore agree on every
// shared face, so the surface has no cracks. The face segments chain into loops that are
// triangulated without a diagonal across an ambiguous face (which would be shared with the
// neighbour), choosing the least-area triangulation of the loop at edge midpoints (ties: the first).
//
// Measured bias on spheres (tests/voxel/geometry/marching_cubes_test.cc): on the 0/1 occupancy of a voxelised
// sphere of radius r voxels at iso 1, A / 4πr² is 1.05 at r = 16, 1.07 at r = 32, 1.083 at r = 64 and
// 1.088 at r = 128, settling near 1.09: the staircase of the voxel surface is polygonised, not
// smoothed away (+9%), while the surface runs ≈ 0.3 voxel inside the sphere (−0.6/r). On smooth
// fields the area converges to the true one (within 1.5% for a radius of 6 voxels).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "voxel/base/grid.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

inline constexpr int kMcEdgeCorners[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                              {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

/// The triangles of one case: triangle t joins the vertices on cube edges triangles[t][0..2],
/// counter-clockwise seen from outside.
struct MarchingCubesCase {
  int triangle_count = 0;
  std::array<std::array<int8_t, 3>, 12> triangles{};
};

/// The table entry of case_index (0..255). Case 0 and 255 have no triangles.
const MarchingCubesCase& MarchingCubesTableCase(int case_index);

struct MarchingCubesOptions {
  double iso = 1.0;  // inside when value ≥ iso; must be > 0 so that the zero padding is outside
};

/// One cell of the output that holds at least one triangle.
struct MarchingCubesCell {
  Eigen::Vector3i cell_ijk = Eigen::Vector3i::Zero();  // lower corner; each in [−1, dims − 1]
  uint8_t inside_corners = 0;    // the case index: bit c set when corner c is inside
  int32_t first_triangle = 0;    // its triangles are mesh.triangles[first, first + count)
  int32_t triangle_count = 0;
  double area_mm2 = 0;           // Σ |cross|/2 over its triangles; may be 0 (degenerate triangles)
};

struct MarchingCubesResult {
  TriangleMesh mesh;                      // grid frame G, mm; vertex_scalar empty
  std::vector<MarchingCubesCell> cells;   // cells with ≥ 1 triangle, in CellLinearIndex order
  double area_mm2 = 0;                    // Σ cells[i].area_mm2
};

/// The linear index of cell ijk (each coordinate in [−1, dims − 1]), x fastest.
inline int64_t CellLinearIndex(const Eigen::Vector3i& dims, const Eigen::Vector3i& cell_ijk) {
  return (cell_ijk.x() + 1) +
         static_cast<int64_t>(dims.x() + 1) *
             ((cell_ijk.y() + 1) + static_cast<int64_t>(dims.y() + 1) * (cell_ijk.z() + 1));
}

/// Marching cubes of a float field. Pre: dims ≥ 1 each, values.size() == dims product,
/// spacing_mm > 0, options.iso > 0 (else the padding would be inside and the surface open).
MarchingCubesResult RunMarchingCubes(const Eigen::Vector3i& dims, std::span<const float> values,
                                     double spacing_mm, const MarchingCubesOptions& options = {});
/// The same on 0/1 (or any uint8) values.
MarchingCubesResult RunMarchingCubes(const Eigen::Vector3i& dims, std::span<const uint8_t> values,
                                     double spacing_mm, const MarchingCubesOptions& options = {});
/// The same on a grid's 0/1 occupancy, with spacing grid.voxel_mm().
MarchingCubesResult RunMarchingCubes(const VoxelGrid& grid, const MarchingCubesOptions& options = {});

/// The triangle area, in voxel² (spacing 1), of one cell of a 0/1 field with the given case at iso
/// (0 < iso ≤ 1). On a 0/1 field every crossed edge has the same interpolation parameter 1 − iso, so a
/// cell's area depends on its case alone: RunMarchingCubes gives cells[i].area_mm2 =
/// BinaryCellArea_vox2(case, iso)·h² up to round-off.
double BinaryCellArea_vox2(int case_index, double iso);

}  // namespace jointsynth
