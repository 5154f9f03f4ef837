#pragma once
// Surface-mesh import into a TriangleMesh (voxel/geometry/triangle_mesh.h). Coordinates are returned exactly
// as the file stores them (file units, file frame): scale and place them with TransformMesh
// (voxel/geometry/mesh_voxelize.h) and the scene's file_to_world matrix.
//
// Formats, chosen by the file extension (case-insensitive):
//  - .stl  binary or ASCII. Binary is recognised by its size, 80 + 4 + 50·n bytes for the n in the
//          header, not by the "solid" prefix (many binary files start with "solid" too). An ASCII
//          file starts with "solid"; it may hold several solids, and a facet may hold more than three
//          vertices (fan-triangulated). STL is a triangle soup: vertices with bitwise-equal
//          coordinates are welded into one (in order of first appearance; −0 equals +0).
//  - .obj  `v x y z [w ...]` and `f` with 3 or more references `a`, `a/b`, `a//c`, `a/b/c`, 1-based
//          or negative (relative) indices; polygons are fan-triangulated. Other statements (vt, vn,
//          g, o, s, usemtl, l, ...) are ignored.
//  - .ply  ascii, binary_little_endian or binary_big_endian; element `vertex` with properties x y z
//          of any scalar type, element `face` with a list property `vertex_indices` (or
//          `vertex_index`) of any integer types. Other elements and properties are skipped.
//  - .vtk  legacy VTK, ASCII, DATASET POLYDATA: POINTS plus POLYGONS and/or TRIANGLE_STRIPS, in the
//          classic layout (`POLYGONS n size`) or the 5.x OFFSETS/CONNECTIVITY layout. VERTICES and
//          LINES are read and dropped; POINT_DATA/CELL_DATA end the geometry.
//  - .vtp  VTK XML PolyData with format="ascii" DataArrays: Points, and Polys and/or Strips
//          (connectivity + offsets). Several <Piece>s are merged.
//
// Failure: every malformed input gives an Error naming the file, the line (text formats; 0 for
// binary data) and what was found against what was expected: a missing file, an unknown extension,
// truncated or mis-sized binary data, a negative or wrong count, a non-numeric token, a NaN or
// infinite coordinate, an index out of range, a mesh with no triangles, or one whose triangles all
// have zero area. Parsing never crashes and never returns a partial mesh.

#include <filesystem>
#include <string>
#include <string_view>

#include "voxel/base/error.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

enum class MeshFormat { kStl, kObj, kPly, kVtk, kVtp };

/// The format named by the file's extension, or an Error listing the supported extensions.
Expected<MeshFormat> MeshFormatFromPath(const std::filesystem::path& file);

/// Reads the mesh in `file` (format from the extension). Error::file is `file` as given.
Expected<TriangleMesh> ReadMesh(const std::filesystem::path& file);

/// Parses the file contents `bytes` in `format`; `file_label` names the input in errors.
Expected<TriangleMesh> ParseMesh(std::string_view bytes, MeshFormat format,
                                 const std::string& file_label);

}  // namespace jointsynth
