// See surface_export.h.
#include "sim/run/surface_export.h"

#include <charconv>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/run/body_surfaces.h"
#include "sim/run/contact_depth.h"
#include "sim/run/run_files.h"
#include "sim/run/transforms_csv.h"
#include "sim/scene/joint_coordinates.h"
#include "sim/search/contact_evaluator.h"
#include "voxel/geometry/mesh_clean.h"
#include "voxel/geometry/surface_io.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/format.h"
#include "voxel/support/input_file.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> SplitFields(std::string_view line) {
  std::vector<std::string> fields;
  size_t begin = 0;
  for (;;) {
    const size_t comma = line.find(',', begin);
    fields.emplace_back(line.substr(begin, comma == std::string_view::npos ? std::string_view::npos : comma - begin));
    if (comma == std::string_view::npos) return fields;
    begin = comma + 1;
  }
}

// The whole text is a number (std::from_chars: no leading space or '+'; path.csv's numbers are
// shortest round-trip text, so the double read is the one written).
std::optional<double> ParseNumber(const std::string& text) {
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

int Column(const PathCsvText& path, std::string_view name) {
  for (size_t c = 0; c < path.header.size(); ++c)
    if (path.header[c] == name) return static_cast<int>(c);
  return -1;
}

// The index.csv columns after frame,step,fixed_file,moving_file that path.csv has, in this order.
std::vector<int> IndexPoseColumns(const PathCsvText& path) {
  std::vector<int> columns;
  for (const char* name : kPoseColumns)
    if (const int c = Column(path, name); c >= 0) columns.push_back(c);
  for (const char* name : kJointCoordinateColumns)
    if (const int c = Column(path, name); c >= 0) columns.push_back(c);
  return columns;
}

// The feasible path.csv row (its pose fields filled) whose step equals `step`, or -1.
int RowOfStep(const PathCsvText& path, double step) {
  const int x = Column(path, kPoseColumns[0]);
  for (size_t r = 0; r < path.rows.size(); ++r) {
    const std::optional<double> s = ParseNumber(path.rows[r][0]);
    if (s && *s == step && (x < 0 || !path.rows[r][x].empty())) return static_cast<int>(r);
  }
  return -1;
}

// The triangles of `mesh` whose `triangle_flag` is non-zero, with the vertices they use (first-use
// order; *source gets each one's index in `mesh`), and `contact` 1 on all of them.
TriangleMesh PatchSubmesh(const TriangleMesh& mesh, std::span<const float> triangle_flag, std::vector<int32_t>* source) {
  TriangleMesh patch;
  source->clear();
  std::vector<int32_t> index_of(mesh.vertices.size(), -1);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (triangle_flag[t] == 0.0f) continue;
    std::array<int32_t, 3> tri{};
    for (int c = 0; c < 3; ++c) {
      int32_t& j = index_of[mesh.triangles[t][c]];
      if (j < 0) {
        j = static_cast<int32_t>(patch.vertices.size());
        patch.vertices.push_back(mesh.vertices[mesh.triangles[t][c]]);
        source->push_back(mesh.triangles[t][c]);
      }
      tri[c] = j;
    }
    patch.triangles.push_back(tri);
  }
  patch.vertex_scalar.assign(patch.vertices.size(), 1.0f);
  return patch;
}

std::string FrameName(const char* prefix, size_t frame, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%04zu.%s", prefix, frame, ext);
  return name;
}

// What a frame writes, and the totals.
struct FrameContext {
  const Scene& scene;
  const fs::path& out;
  const SurfaceExportOptions& options;
  const CleanedMesh (&clean)[2];
  const PathCsvText& path;
  SurfaceExport& result;
  std::vector<PvdDataSet>& datasets;
  std::string& index;
  std::string depth_name;  // the VTP depth array's name: penetration_mm or compression_mm

  void Add(const fs::path& file, int64_t bytes) {
    result.files.push_back(file);
    result.bytes += bytes;
  }
};

// VTP: moving_NNNN.vtp and fixed_contact_NNNN.vtp, and the frame's three path.pvd entries.
Expected<bool> WriteVtpFrame(FrameContext& c, size_t k, int row, double timestep, const Eigen::Isometry3d (&X_WB)[2],
                             const BodyPatch (&patch)[2]) {
  const std::vector<VtpField> step_fields = StepFieldData(c.scene.spec.motion, c.path, row, static_cast<int64_t>(k));
  std::vector<VtpField> fields[2] = {step_fields, step_fields};
  fields[0].insert(fields[0].begin(), {"body", c.scene.fixed.name()});
  fields[1].insert(fields[1].begin(), {"body", c.scene.moving.name()});
  const std::string moving_name = FrameName("moving", k, "vtp"), patch_name = FrameName("fixed_contact", k, "vtp");
  VtpSurface moving_surface(&c.clean[1].mesh, X_WB[1], patch[1].vertex, patch[1].triangle, fields[1]);
  moving_surface.depth = patch[1].depth;
  moving_surface.depth_name = c.depth_name;
  Expected<VtpResult> moving = WriteVtp(c.out / moving_name, moving_surface, c.options.encoding);
  if (!moving.ok()) return moving.error();
  c.Add(moving->path, moving->bytes);
  std::vector<int32_t> source;
  const TriangleMesh fixed_patch = PatchSubmesh(c.clean[0].mesh, patch[0].triangle, &source);
  const std::vector<float> ones(fixed_patch.triangles.size(), 1.0f);
  std::vector<float> fixed_depth(source.size());
  for (size_t v = 0; v < source.size(); ++v) fixed_depth[v] = patch[0].depth[source[v]];
  VtpSurface contact_surface(&fixed_patch, X_WB[0], {}, ones, fields[0]);
  contact_surface.depth = fixed_depth;
  contact_surface.depth_name = c.depth_name;
  Expected<VtpResult> contact = WriteVtp(c.out / patch_name, contact_surface, c.options.encoding);
  if (!contact.ok()) return contact.error();
  c.Add(contact->path, contact->bytes);
  c.datasets.push_back({timestep, 0, c.scene.fixed.name(), "fixed.vtp"});
  c.datasets.push_back({timestep, 1, c.scene.moving.name(), moving_name});
  c.datasets.push_back({timestep, 2, c.scene.fixed.name() + " contact", patch_name});
  return true;
}

// STL or PLY: fixed_NNNN.EXT and moving_NNNN.EXT, and the frame's index.csv row.
Expected<bool> WriteMeshFrame(FrameContext& c, size_t k, int row, const Eigen::Isometry3d (&X_WB)[2],
                              const BodyPatch (&patch)[2]) {
  const bool stl = c.options.format == SurfaceFormat::kStl;
  std::string line = std::to_string(k) + "," + c.path.rows[row][0];
  for (int b = 0; b < 2; ++b) {
    if (stl && b == 0) {  // an STL has no per-vertex data: the fixed body is the same file every step
      line += ",fixed.stl";
      continue;
    }
    const std::string name = FrameName(b == 0 ? "fixed" : "moving", k, stl ? "stl" : "ply");
    TriangleMesh world = c.clean[b].mesh;
    for (Eigen::Vector3d& v : world.vertices) v = X_WB[b] * v;
    world.vertex_scalar = patch[b].vertex;
    const std::string file = (c.out / name).string();
    Expected<SurfaceWriteInfo> r = stl ? WriteStl(file, world) : WritePly(file, world);
    if (!r.ok()) return r.error();
    c.Add(file, r->bytes);
    line += "," + name;
  }
  for (int column : IndexPoseColumns(c.path)) line += "," + c.path.rows[row][column];
  c.index += line + "\n";
  return true;
}

}  // namespace

Expected<PathCsvText> ReadPathCsvText(const fs::path& file) {
  Expected<std::string> text = ReadRegularFile(file, kMaxStateFileBytes, "path.csv file");
  if (!text.ok()) return text.error();
  PathCsvText path;
  size_t begin = 0;
  int line = 0;
  while (begin < text->size()) {
    size_t end = text->find('\n', begin);
    if (end == std::string::npos) end = text->size();
    std::string_view row(text->data() + begin, end - begin);
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    begin = end + 1;
    ++line;
    if (line == 1) {
      path.header = SplitFields(row);
      if (path.header.empty() || path.header[0] != "step")
        return Error{file.string(), 1, "", "unexpected header; expected one that starts with step"};
      continue;
    }
    if (row.empty()) continue;
    std::vector<std::string> fields = SplitFields(row);
    if (fields.size() != path.header.size())
      return Error{file.string(), line, "", "expected " + std::to_string(path.header.size()) + " fields, got " +
                                                std::to_string(fields.size())};
    path.rows.push_back(std::move(fields));
    path.lines.push_back(line);
  }
  if (line == 0) return Error{file.string(), 0, "", "empty file; expected path.csv's header"};
  return path;
}

std::vector<VtpField> StepFieldData(const MotionSpec& motion, const PathCsvText& path, size_t row, int64_t frame) {
  std::vector<VtpField> fields;
  fields.push_back({"frame", frame});
  const std::vector<std::string>& values = path.rows.at(row);
  for (size_t c = 0; c < path.header.size(); ++c) {
    const std::string& name = path.header[c];
    const std::string& text = values[c];
    if (text.empty() || name.empty() || name == "frame") continue;
    std::string field = name;
    if (name == "step") field = std::string("step_") + kPoseColumns[static_cast<int>(motion.step)];
    if (name == "f" && motion.criterion == Criterion::kHamilton) field = "f_mm";
    if (name == "f" && motion.criterion == Criterion::kContactArea) field = "f_mm2";
    const std::optional<double> number = ParseNumber(text);
    if (!number) fields.push_back({field, text});
    else if (name == "iterations" || name == "evaluations") fields.push_back({field, static_cast<int64_t>(*number)});
    else fields.push_back({field, *number});
  }
  return fields;
}

std::string SurfaceIndexHeader(const PathCsvText& path) {
  std::string header = "frame,step,fixed_file,moving_file";
  for (int c : IndexPoseColumns(path)) header += "," + path.header[c];
  return header;
}

Expected<SurfaceExport> ExportRunSurfaces(const Scene& scene, const fs::path& run_dir, const fs::path& out,
                                          const SurfaceExportOptions& options) {
  Expected<std::vector<StepTransform>> steps = ReadTransformsCsv(run_dir / "transforms.csv");
  if (!steps.ok()) return steps.error();
  Expected<PathCsvText> path = ReadPathCsvText(run_dir / "path.csv");
  if (!path.ok()) return path.error();
  std::vector<int> rows;
  for (size_t k = 0; k < steps->size(); ++k) {
    const int row = RowOfStep(*path, (*steps)[k].step);
    if (row < 0)
      return Error{(run_dir / "transforms.csv").string(), static_cast<int>(k) + 2, "step",
                   FormatDouble((*steps)[k].step) + " has no feasible row in " + (run_dir / "path.csv").string()};
    rows.push_back(row);
  }

  const BodySurfaces surfaces(scene.fixed, scene.moving, ThesisAreaOptions(scene.spec),
                              scene.spec.motion.area_over == AreaOver::kMoving, PatchBodies::kBoth);
  // Clean meshes for other tools: one point per position, no zero-area triangle.
  const CleanedMesh clean[2] = {CleanMesh(surfaces.fixed_G()), CleanMesh(surfaces.moving_G())};
  SurfaceExport result;
  std::vector<PvdDataSet> datasets;
  std::string index = SurfaceIndexHeader(*path) + "\n";
  const ContactDepth depth(scene, surfaces);
  FrameContext c{scene, out, options, clean, *path, result, datasets, index, std::string(depth.quantity()) + "_mm"};
  if (options.format == SurfaceFormat::kVtp) {
    const VtpField body[] = {{"body", scene.fixed.name()}};
    Expected<VtpResult> r = WriteVtp(out / "fixed.vtp", {&clean[0].mesh, surfaces.X_WFixed(), {}, {}, body},
                                     options.encoding);
    if (!r.ok()) return r.error();
    c.Add(r->path, r->bytes);
  }
  if (options.format == SurfaceFormat::kStl) {
    TriangleMesh world = clean[0].mesh;
    for (Eigen::Vector3d& v : world.vertices) v = surfaces.X_WFixed() * v;
    const std::string file = (out / "fixed.stl").string();
    Expected<SurfaceWriteInfo> r = WriteStl(file, world);
    if (!r.ok()) return r.error();
    c.Add(file, r->bytes);
  }
  // Each body's clean vertices in world at the zero motion, where ContactDepth takes them.
  std::vector<Eigen::Vector3d> clean_W0[2];
  for (int b = 0; b < 2; ++b) {
    const Eigen::Isometry3d X_WG = b == 0 ? surfaces.X_WFixed() : surfaces.X_WMoving(Eigen::Isometry3d::Identity());
    for (const Eigen::Vector3d& v : clean[b].mesh.vertices) clean_W0[b].push_back(X_WG * v);
  }
  const bool layer_patch = depth.measure() == DepthMeasure::kCompression;
  ContactAreaScratch scratch;
  for (size_t k = 0; k < steps->size(); ++k) {
    const StepTransform& s = (*steps)[k];
    BodyPatch patch[2];
    for (int b = 0; b < 2; ++b) {
      const SurfaceBody body = b == 0 ? SurfaceBody::kFixed : SurfaceBody::kMoving;
      patch[b].depth = depth.Depth_mm(body, clean_W0[b], s.motion_W);
      if (layer_patch) {  // the congruence layer's patch: where it is compressed (the voxel rule sees no overlap)
        patch[b].vertex.resize(patch[b].depth.size());
        for (size_t v = 0; v < patch[b].depth.size(); ++v) patch[b].vertex[v] = patch[b].depth[v] > 0 ? 1.0f : 0.0f;
        patch[b].triangle.assign(clean[b].mesh.triangles.size(), 0.0f);
        for (size_t t = 0; t < clean[b].mesh.triangles.size(); ++t) {
          const std::array<int32_t, 3>& tri = clean[b].mesh.triangles[t];
          patch[b].triangle[t] = patch[b].vertex[tri[0]] * patch[b].vertex[tri[1]] * patch[b].vertex[tri[2]];
        }
      } else {
        const BodyPatch raw = surfaces.Patch(body, s.motion_W, scratch);
        patch[b].vertex = clean[b].MapScalar(raw.vertex);
        patch[b].triangle = clean[b].MapTriangleScalar(raw.triangle);
      }
      for (float v : patch[b].vertex) result.patch_vertices[b] += v != 0;
    }
    const Eigen::Isometry3d X_WB[2] = {surfaces.X_WFixed(), surfaces.X_WMoving(s.motion_W)};
    // ParaView's time: the step as the scene writes it (−7.5, not −7.499999999999999).
    const double timestep = RoundToDecimals(s.step, scene.spec.motion.StepDecimals());
    Expected<bool> written = options.format == SurfaceFormat::kVtp ? WriteVtpFrame(c, k, rows[k], timestep, X_WB, patch)
                                                                    : WriteMeshFrame(c, k, rows[k], X_WB, patch);
    if (!written.ok()) return written.error();
    if (options.on_frame) options.on_frame(k + 1, steps->size());
    if (options.stop_requested && options.stop_requested() && k + 1 < steps->size()) {
      result.frames = k + 1;
      result.stopped = true;
      return result;
    }
  }
  result.frames = steps->size();
  if (options.format == SurfaceFormat::kVtp) {
    Expected<fs::path> pvd = WritePvd(out / "path.pvd", datasets);
    if (!pvd.ok()) return pvd.error();
    std::error_code ec;
    c.Add(*pvd, static_cast<int64_t>(fs::file_size(*pvd, ec)));
  } else {
    Expected<bool> written = WriteFileAtomic(out / "index.csv", index);
    if (!written.ok()) return written.error();
    c.Add(out / "index.csv", static_cast<int64_t>(index.size()));
  }
  result.series = result.files.back();
  return result;
}

}  // namespace jointsynth
