#pragma once
// ParaView export: VTK XML PolyData (.vtp) surfaces and a .pvd collection that makes them a time
// series (one DataSet per body per step, grouped by `part`). Formats as in VTK's "VTK File
// Formats" (XML, version 1.0): PolyData with one Piece of Points (Float64, world mm) and Polys
// (Int64 connectivity and offsets), plus point data `contact` (Float32, one value per vertex: the
// contact-patch scalar, 1 on the patch's vertices, 0 elsewhere).
//
// Encodings: ASCII (readable, larger) or raw binary appended data (little-endian, UInt64 block
// headers), which ParaView reads fastest. Files appear atomically (temp + rename).

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "voxel/base/error.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

enum class VtpEncoding { kAscii, kBinaryAppended };

/// One body's surface to export, placed in world: p_W = X_WB · p_B.
struct VtpSurface {
  const TriangleMesh* mesh_B = nullptr;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  /// Per-vertex contact scalar (V values). Empty: mesh_B->vertex_scalar if it has V values, else 0.
  std::span<const float> contact;
};

struct VtpResult {
  std::filesystem::path path;
  int64_t points = 0, cells = 0, contact_nonzero = 0;
  int64_t bytes = 0;
};

/// Writes one surface as a .vtp. Errors: a contact array of the wrong length (field "contact"), a
/// triangle index out of range (field "triangles"), an unwritable file (file = path).
Expected<VtpResult> WriteVtp(const std::filesystem::path& path, const VtpSurface& surface,
                             VtpEncoding encoding = VtpEncoding::kBinaryAppended);

/// One entry of a .pvd collection.
struct PvdDataSet {
  double timestep = 0;   // the step value (mm or deg), shown as ParaView's time
  int part = 0;          // 0 the fixed body, 1 the moving body (any small integers)
  std::string name;      // the part's name (ParaView shows it in the block list); may be empty
  std::string file;      // relative to the .pvd's folder (forward slashes)
};

/// Writes a .pvd Collection of `datasets` (in the given order). Errors: an unwritable file.
Expected<std::filesystem::path> WritePvd(const std::filesystem::path& path, std::span<const PvdDataSet> datasets);

}  // namespace jointsynth
