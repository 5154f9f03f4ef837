#pragma once
// Export of a TriangleMesh (voxel/geometry/triangle_mesh.h) as binary STL or binary PLY, for ParaView,
// MeshLab, Blender and the like. Coordinates are written as 32-bit little-endian floats in whatever
// frame and unit the mesh holds (mm by convention); nothing is transformed.
//
// Files are written atomically: into a temporary file next to the target, renamed over it only once
// complete, so a failure never leaves a half-written file. An existing file at `path` is replaced
// (callers that must not overwrite user files check first, docs/commands.md#conventions). Failures (a missing directory,
// no permission, a full disk) return an Error naming the file.

#include <array>
#include <cstdint>
#include <string>

#include "voxel/base/error.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

struct SurfaceWriteInfo {
  std::string path;       // as given
  int64_t bytes = 0;      // size of the written file
  int64_t triangles = 0;
};

/// Binary STL: an 80-byte header, the triangle count, then per triangle its unit normal
/// ((v1 − v0) × (v2 − v0), normalised; zero for a degenerate triangle), its three vertices and a zero
/// attribute word. STL has no shared vertices and no per-vertex values; vertex_scalar is ignored.
/// Pre (demanded): every triangle index is a valid vertex.
Expected<SurfaceWriteInfo> WriteStl(const std::string& path, const TriangleMesh& mesh);

struct PlyOptions {
  /// Name of the per-vertex float property written from mesh.vertex_scalar when that is non-empty
  /// (one value per vertex, demanded). An empty vertex_scalar writes positions only.
  std::string scalar_name = "quality";
  /// With a vertex_scalar, also write it as vertex colours (uchar red, green, blue): `marked_rgb`
  /// where the scalar is ≥ 0.5, `base_rgb` elsewhere. VTK's PLY reader (and so ParaView) reads the
  /// colours as the point array "RGB" and drops any other vertex property; MeshLab reads both the
  /// colours and `quality`, its standard per-vertex scalar.
  bool colours = true;
  std::array<uint8_t, 3> marked_rgb{230, 38, 26};
  std::array<uint8_t, 3> base_rgb{217, 209, 184};
};

/// Binary little-endian PLY: `element vertex` with float x, y, z (then, with a scalar, uchar red,
/// green, blue and the float scalar property), and `element face` with
/// `property list uchar int vertex_indices`.
Expected<SurfaceWriteInfo> WritePly(const std::string& path, const TriangleMesh& mesh,
                                    const PlyOptions& options = {});

}  // namespace jointsynth
