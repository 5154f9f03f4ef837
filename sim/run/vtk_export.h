#pragma once
// ParaView export: VTK XML PolyData (.vtp) surfaces and a .pvd collection that makes them a time
// series (one DataSet per body per step, grouped by `part`). Formats as in VTK's "VTK File
// Formats" (XML, version 1.0, header_type UInt64): PolyData with one Piece of
//   - Points: Float32 × 3, world mm (a float's 24 bits keep 1e-5 mm at 100 mm, far below a voxel);
//   - PointData: `contact` (Float32, one value per vertex: the contact-patch scalar, 1 on the patch's
//     vertices, 0 elsewhere) and, unless switched off, `Normals` (Float32 × 3, unit, world frame: the
//     area-weighted mean of the faces' outward normals, (v1 − v0) × (v2 − v0) for CCW-from-outside
//     triangles; zero where no face of non-zero area meets), so that ParaView shades smoothly;
//     and, when the caller gives one, a named depth array (Float32, one value per vertex, mm:
//     `penetration_mm` or `compression_mm`, sim/run/contact_depth.h);
//   - CellData: `contact` (Float32, one value per triangle) when the caller gives one;
//   - Polys: connectivity and offsets, Int32 (Int64 once a count passes 2^31 − 1);
//   - FieldData (the dataset's own values, one tuple each, before the Piece): Float64 numbers (kept
//     double: a pose read back must equal path.csv's), Int64 counts, String text.
//
// Encodings: ASCII (readable, larger); appended binary data, raw, or zlib-compressed as VTK's
// vtkZLibDataCompressor writes it (the default: per array a header of UInt64 [blocks, 32768, the
// last block's size when partial else 0, each block's compressed size], then the blocks, each
// 32768 bytes of the little-endian array before compression). ParaView and VTK's readers read all
// three. Files appear atomically (temp + rename). The bytes depend on the input only.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include <Eigen/Geometry>

#include "voxel/base/error.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

/// ASCII text, raw appended binary, or zlib-compressed appended binary (the default).
enum class VtpEncoding { kAscii, kBinaryAppended, kZlibAppended };

/// One value of a dataset's field data: a number (Float64), a count (Int64) or text (String). The
/// name carries the unit (`x_mm`, `f_mm`) where the value has one.
struct VtpField {
  std::string name;
  std::variant<double, int64_t, std::string> value;
};

/// One body's surface to export, placed in world: p_W = X_WB · p_B. Built with the arguments in
/// member order, the later ones optional ({&mesh, X_WB, contact}).
struct VtpSurface {
  VtpSurface(const TriangleMesh* mesh, const Eigen::Isometry3d& X = Eigen::Isometry3d::Identity(),
             std::span<const float> contact_vertex = {}, std::span<const float> contact_cell = {},
             std::span<const VtpField> field_data = {}, bool with_normals = true)
      : mesh_B(mesh), X_WB(X), contact(contact_vertex), contact_cells(contact_cell), fields(field_data),
        normals(with_normals) {}

  const TriangleMesh* mesh_B = nullptr;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  /// Per-vertex contact scalar (V values). Empty: mesh_B->vertex_scalar if it has V values, else 0.
  std::span<const float> contact;
  /// Per-triangle contact scalar (F values), written as the cell array `contact`; empty: none.
  std::span<const float> contact_cells;
  /// The dataset's field data, in this order (names must be distinct and non-empty).
  std::span<const VtpField> fields;
  bool normals = true;  // write the point array `Normals`
  /// An extra per-vertex array (V values) named `depth_name` (non-empty, not `contact` or `Normals`);
  /// empty: none.
  std::span<const float> depth;
  std::string depth_name;
};

struct VtpResult {
  std::filesystem::path path;
  int64_t points = 0, cells = 0, contact_nonzero = 0;
  int64_t bytes = 0;
};

/// Writes one surface as a .vtp. Errors: a contact or depth array of the wrong length (field "contact",
/// "contact_cells" or "depth"; a depth array's name empty or taken also "depth"), a triangle index out of range (field "triangles"), an empty or repeated field
/// name (field "fields"), an unwritable file (file = path).
Expected<VtpResult> WriteVtp(const std::filesystem::path& path, const VtpSurface& surface,
                             VtpEncoding encoding = VtpEncoding::kZlibAppended);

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
