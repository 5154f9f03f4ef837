#pragma once
// CheckClosedMesh: does a triangle mesh bound a solid, so that "inside" means something? The signed
// distance (voxel/distance/triangle_bvh.h, signed_distance_field.h) needs a closed, consistently
// oriented 2-manifold: its pseudo-normal sign is exact only there (Bærentzen & Aanæs 2005).
// Meshes come from user files, so every failure is an Error naming what is wrong and where.

#include <cstdint>

#include "voxel/base/error.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

struct ClosedMeshSummary {
  int64_t vertices = 0;             // used by at least one triangle
  int64_t triangles = 0;
  int64_t edges = 0;                // undirected; 3F/2 on a closed mesh
  int64_t components = 0;           // connected through shared edges
  int64_t zero_area_triangles = 0;  // collinear corners (allowed: they add nothing to the normals)
  double volume_mm3 = 0;            // enclosed volume, Σ over triangles of the signed tetrahedra; > 0
};

/// Checks, in this order, and returns the first failure as an Error with field "mesh" (file and line
/// left empty for the caller to fill in):
///  - at least one triangle; vertex indices in range; coordinates finite;
///  - no triangle repeats a vertex;
///  - every edge shared by exactly two triangles ("open" when by one, "non-manifold" when by more),
///    which traverse it in opposite directions ("inconsistently oriented" otherwise);
///  - every vertex's triangles form one fan (not two cones touching at a point: "non-manifold vertex");
///  - the enclosed volume is positive ("inside out" otherwise: triangles clockwise seen from outside).
/// Self-intersections are not looked for.
Expected<ClosedMeshSummary> CheckClosedMesh(const TriangleMesh& mesh);

}  // namespace jointsynth
