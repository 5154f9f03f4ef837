#pragma once
// `jointsynth export`'s surfaces: both bodies' display surfaces (sim/run/body_surfaces.h; welded, no
// degenerate triangles, voxel/geometry/mesh_clean.h) at every feasible step of a run folder, placed
// in world mm, with each body's own contact patch (PatchBodies::kBoth: the talus's cells that meet
// the calcaneus, and the calcaneus's that meet the talus).
//
// The patch: for Hamilton's and the contact-area criterion each body's own thesis patch (its contact
// cells); for the congruence criterion, whose bones only compress the cartilage layer between them
// (the voxel rule sees no overlap), the vertices where the layer is compressed and the triangles whose
// three vertices are. The depth of the pressing (sim/run/contact_depth.h: the penetration into the
// other bone, or the layer's compression) goes with it as a point array in the VTP files.
//
// VTP (sim/run/vtk_export.h), a ParaView time series in path.pvd over the stepped value:
//   fixed.vtp                 the fixed body, once (it never moves): points, normals, no patch;
//   moving_NNNN.vtp           the moving body at frame NNNN, its patch as the point and cell array
//                             `contact`, its depth as the point array `penetration_mm` (or
//                             `compression_mm`), and the step's field data (StepFieldData);
//   fixed_contact_NNNN.vtp    the fixed body's patch at frame NNNN: its triangles of the fixed
//                             surface alone (the same points, `contact` 1, the depth array), and the
//                             step's field data;
//   path.pvd                  per frame: part 0 fixed.vtp, part 1 moving_NNNN.vtp, part 2
//                             fixed_contact_NNNN.vtp, each at timestep = the step as path.csv prints it.
// STL: fixed.stl once (an STL has no per-vertex data, so the fixed body's file never changes) and
// moving_NNNN.stl per frame. PLY: fixed_NNNN.ply and moving_NNNN.ply per frame, each body's patch as
// red vertex colours and the vertex property `quality`. Both: index.csv, a row per frame naming its
// files (fixed.stl on every STL row).
// NNNN is the frame: the row of transforms.csv (the k-th feasible step), from 0000.
//
// Every file appears atomically; the bytes depend on the run folder only.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "sim/run/vtk_export.h"
#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth {

enum class SurfaceFormat { kVtp, kStl, kPly };

/// path.csv as text: the header's names and each row's fields, as written (no number re-printed).
struct PathCsvText {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;  // each row's line in the file (from 2)
};

/// Reads `file` (path.csv) as text. Errors name the file and line: a missing or oversized file, no
/// header starting with `step`, a row with another number of fields than the header.
Expected<PathCsvText> ReadPathCsvText(const std::filesystem::path& file);

/// The field data of one step for its .vtp files: `frame` (Int64, NNNN), then every non-empty field
/// of path.csv's row in the header's order, named as the header names it, with the unit added where
/// the header has none: `step` becomes `step_` + the stepped DOF's pose column (`step_yaw_deg`), `f`
/// becomes `f_mm` (Hamilton's A/D) or `f_mm2` (the contact-area criterion); `iterations` and
/// `evaluations` are Int64, text (`stop_reason`, `decision`) String, every other field a Float64
/// that reads back to path.csv's value exactly.
std::vector<VtpField> StepFieldData(const MotionSpec& motion, const PathCsvText& path, size_t row, int64_t frame);

/// index.csv's header for STL and PLY: frame,step,fixed_file,moving_file, then path.csv's pose
/// columns and, when path.csv has them, the six joint coordinates (their text as path.csv has it).
std::string SurfaceIndexHeader(const PathCsvText& path);

struct SurfaceExportOptions {
  SurfaceFormat format = SurfaceFormat::kVtp;
  VtpEncoding encoding = VtpEncoding::kZlibAppended;  // VTP only
  /// Progress: called after each frame (done, total). May be empty.
  std::function<void(size_t done, size_t total)> on_frame;
  /// Asked after each frame's files are in place: true stops the export there (SurfaceExport::stopped)
  /// without the series file (path.pvd, index.csv), so that the folder does not read as finished.
  std::function<bool()> stop_requested;
};

struct SurfaceExport {
  std::vector<std::filesystem::path> files;  // every file written, in order; the series file last
  std::filesystem::path series;              // path.pvd (VTP) or index.csv (STL, PLY)
  size_t frames = 0;
  int64_t bytes = 0;                          // all files together
  int64_t patch_vertices[2] = {0, 0};         // [fixed, moving]: patch vertices summed over the frames
  bool stopped = false;                       // stop_requested ended it after `frames` frames; no series file
};

/// Writes the files listed at the top for the run folder `run_dir` (scene.toml loaded as `scene`,
/// transforms.csv, path.csv) into `out` (an existing folder). Errors: the run folder's files
/// (missing, malformed; a transforms.csv step without a feasible path.csv row, naming both), or an
/// unwritable file (each names the file).
Expected<SurfaceExport> ExportRunSurfaces(const Scene& scene, const std::filesystem::path& run_dir,
                                          const std::filesystem::path& out, const SurfaceExportOptions& options);

}  // namespace jointsynth
