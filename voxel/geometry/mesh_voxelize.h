#pragma once
// Mesh checks (closedness, volume, bounds), placing a mesh in the world, and voxelising a closed
// triangle mesh onto the world lattice.
//
// Voxelisation (VoxelizeMesh):
//  - The lattice is the *world* lattice: voxel centres at integer multiples of h in world mm, so
//    X_WG is a pure translation by h·(an integer vector). Two meshes voxelised separately at the same
//    h share one lattice, like two labels of one scan, and a mesh moved by whole voxels gives the
//    same occupancy with X_WG moved by the same amount.
//  - The grid covers every centre that can be inside plus one empty voxel of margin on each side.
//  - A voxel is occupied when its centre is inside the mesh. Inside is decided by casting a ray
//    along +x through each (y, z) row of centres and counting crossings, with *exact* integer
//    predicates on vertices snapped to 2⁻²⁰ voxel (about 5e-7 mm at h = 0.5 mm; vertices closer than
//    that merge) and Simulation-of-Simplicity tie-breaking (Edelsbrunner & Mücke 1990): a centre
//    exactly on the surface, or a ray exactly through an edge or a vertex, is decided as if the
//    centre were moved by (ε₁, ε₂, ε₃), ε₁ ≫ ε₂ ≫ ε₃ > 0. So for each axis the inside is half-open,
//    [min, max): a cube [0, n·h]³ holds exactly n³ voxels, and every ray sees a consistent crossing
//    sequence (a closed mesh gives no streaks, whatever its vertices line up with).
//  - Fill rule: even-odd (parity; independent of triangle orientation, the default) or non-zero
//    winding (needs consistently oriented triangles).
//  - Speed: O(triangles × rows each one covers + voxels); rows are split across threads by z
//    slab; the result does not depend on the thread count.
//
// Failure: Error (with options.mesh_name as the file) for a non-positive or non-finite voxel size,
// an empty mesh, non-finite coordinates, a grid larger than the limits in VoxelizeOptions, or an
// open mesh (the message gives the boundary-edge count) unless options.allow_open is set.

#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "voxel/base/error.h"
#include "voxel/base/grid.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

/// Edge topology after welding vertices with bitwise-equal coordinates. Triangles that repeat a
/// welded vertex are counted as collapsed and left out of the edges.
struct MeshTopology {
  int64_t welded_vertices = 0;
  int64_t collapsed_triangles = 0;
  int64_t edges = 0;              // distinct undirected edges
  int64_t boundary_edges = 0;     // used by exactly 1 triangle
  int64_t nonmanifold_edges = 0;  // used by 3 or more triangles
  int64_t odd_edges = 0;          // used by an odd number of triangles (parity voxelising needs 0)
  int64_t misoriented_edges = 0;  // used by 2 triangles that traverse it in the same direction
  /// Watertight and 2-manifold along every edge.
  bool closed() const { return boundary_edges == 0 && nonmanifold_edges == 0; }
};

MeshTopology AnalyzeMeshTopology(const TriangleMesh& mesh);

/// Volume enclosed by the mesh by the divergence theorem, Σ v0·(v1 × v2) / 6, in (mesh units)³.
/// Positive for a closed mesh oriented outwards (voxel/geometry/triangle_mesh.h). Meaningless if open.
double SignedVolume_mm3(const TriangleMesh& mesh);

/// Sum of triangle areas, (mesh units)².
double SurfaceArea_mm2(const TriangleMesh& mesh);

/// Axis-aligned bounding box of the vertices used by triangles (empty box for an empty mesh).
Eigen::AlignedBox3d MeshBounds(const TriangleMesh& mesh);

/// The mesh with every vertex mapped by the affine 4×4 matrix X_WF (p_W = X_WF · [p_F; 1]). When
/// det of its 3×3 part is negative (a mirror), each triangle's winding is reversed so that normals
/// still point outwards. Pre: the bottom row of X_WF is (0, 0, 0, 1). vertex_scalar is kept.
TriangleMesh TransformMesh(const TriangleMesh& mesh_F, const Eigen::Matrix4d& X_WF);

enum class FillRule { kEvenOdd, kNonZero };

struct VoxelizeOptions {
  std::string mesh_name;          // names the mesh in errors (the file it came from)
  bool allow_open = false;        // voxelise open meshes too (rows may then streak)
  FillRule fill_rule = FillRule::kEvenOdd;
  int num_threads = 0;            // 0: std::thread::hardware_concurrency()
  int max_dim = 1 << 16;          // most voxels along one axis; at most 2^16 (exact arithmetic)
  int64_t max_voxels = int64_t{1} << 31;  // most voxels in the grid (uint8 each, plus 4 per slab row)
};

/// Occupancy of the closed mesh_W (world mm) on the world lattice of edge voxel_mm (see above).
Expected<VoxelGrid> VoxelizeMesh(const TriangleMesh& mesh_W, double voxel_mm,
                                 const VoxelizeOptions& options = {});

}  // namespace jointsynth
