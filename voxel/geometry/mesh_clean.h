#pragma once
// Clean meshes for export: one vertex per position and no degenerate triangle, as ParaView, Slicer
// and MeshLab expect (their filters treat duplicated points as cracks and zero-area cells as errors).

#include <cstdint>
#include <span>
#include <vector>

#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

struct CleanedMesh {
  TriangleMesh mesh;                // welded, without degenerate triangles or unused vertices
  std::vector<int32_t> new_index;   // per input vertex: its vertex in `mesh`, −1 when it was dropped
  std::vector<int32_t> new_triangle;  // per input triangle: its triangle in `mesh`, −1 when it was dropped
  int64_t welded_vertices = 0;      // input vertices merged into an earlier one at the same position
  int64_t dropped_triangles = 0;    // triangles with a repeated vertex or zero area
  /// A per-input-vertex scalar carried over to `mesh` (welded vertices keep the largest value).
  std::vector<float> MapScalar(std::span<const float> per_input_vertex) const;
  /// A per-input-triangle scalar carried over to `mesh` (dropped triangles' values are lost).
  std::vector<float> MapTriangleScalar(std::span<const float> per_input_triangle) const;
};

/// Welds vertices at exactly the same position (in first-use order), then drops every triangle whose
/// three vertices are not distinct or whose area is zero (|(v1 − v0) × (v2 − v0)| ≤ 1e-12 × the
/// longest edge², collinear), then drops vertices no triangle uses. Triangle order and orientation
/// are kept. mesh.vertex_scalar, when it has one value per vertex, is carried over (MapScalar).
CleanedMesh CleanMesh(const TriangleMesh& mesh);

}  // namespace jointsynth
