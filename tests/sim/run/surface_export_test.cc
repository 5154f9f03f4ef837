// Tests for sim/run/surface_export.h: path.csv's row as a step's field data (names with units, types,
// exact values), path.csv read as text, and a whole export of a two-cube run read back by the
// independent reader (tests/sim/run/vtp_test_reader.h): the fixed body once and referenced by every
// step, the per-step field data equal to path.csv's row, each body's own patch equal to the
// contact-area module's BuildContactPatchMeshes with that body measured, and STL/PLY's index.csv.
#include "sim/run/surface_export.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <set>

#include "sim/run/simulation.h"
#include "sim/scene/scene_file.h"
#include "sim/run/transforms_csv.h"
#include "sim/search/contact_evaluator.h"
#include "tests/sim/run/vtp_test_reader.h"
#include "tests/support/plate_phantom.h"
#include "tests/voxel/distance/distance_reference.h"
#include "voxel/contact/contact_area.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;
using testing_vtp::ParsedVtp;
using testing_vtp::ParseVtp;

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) out.push_back(line);
  return out;
}

PathCsvText Table(const std::string& header, const std::vector<std::string>& rows) {
  PathCsvText t;
  t.header = Split(header);
  for (const std::string& r : rows) {
    t.rows.push_back(Split(r));
    t.header.resize(std::max(t.header.size(), t.rows.back().size()));
  }
  return t;
}

const VtpField* Find(const std::vector<VtpField>& fields, const std::string& name) {
  for (const VtpField& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

TEST(StepFieldData, NamesCarryUnitsAndValuesAreExact) {
  const PathCsvText path = Table(
      "step,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,volume_mm3,D_mm,area_mm2,f,iterations,evaluations,stop_reason,"
      "seconds,decision,energy_mm4,dorsi_plantar_deg",
      {"-11,0.25,-10.999999999999998,0,1e-300,0,-11,2.165911,0.5,1,2,7,31,converged,0.125,warm_start,,-0.5"});
  MotionSpec motion;
  motion.step = Dof::kYaw;
  motion.criterion = Criterion::kHamilton;
  const std::vector<VtpField> fields = StepFieldData(motion, path, 0, 4);
  ASSERT_FALSE(fields.empty());
  EXPECT_EQ(fields[0].name, "frame");
  EXPECT_EQ(std::get<int64_t>(fields[0].value), 4);
  EXPECT_EQ(std::get<double>(Find(fields, "step_yaw_deg")->value), -11.0);
  EXPECT_EQ(std::get<double>(Find(fields, "y_mm")->value), -10.999999999999998);
  EXPECT_EQ(std::get<double>(Find(fields, "roll_deg")->value), 1e-300);
  EXPECT_EQ(std::get<double>(Find(fields, "f_mm")->value), 2.0);
  EXPECT_EQ(Find(fields, "f"), nullptr);
  EXPECT_EQ(std::get<int64_t>(Find(fields, "iterations")->value), 7);
  EXPECT_EQ(std::get<int64_t>(Find(fields, "evaluations")->value), 31);
  EXPECT_EQ(std::get<std::string>(Find(fields, "stop_reason")->value), "converged");
  EXPECT_EQ(std::get<std::string>(Find(fields, "decision")->value), "warm_start");
  EXPECT_EQ(std::get<double>(Find(fields, "dorsi_plantar_deg")->value), -0.5);
  EXPECT_EQ(Find(fields, "energy_mm4"), nullptr) << "an empty field is left out";
  EXPECT_EQ(fields.size(), 1u + 17u);
  // The header's order after `frame`.
  EXPECT_EQ(fields[1].name, "step_yaw_deg");
  EXPECT_EQ(fields[2].name, "x_mm");
  EXPECT_EQ(fields.back().name, "dorsi_plantar_deg");
  // f's unit follows the criterion.
  motion.criterion = Criterion::kContactArea;
  motion.step = Dof::kX;
  const std::vector<VtpField> area = StepFieldData(motion, path, 0, 0);
  EXPECT_NE(Find(area, "f_mm2"), nullptr);
  EXPECT_NE(Find(area, "step_x_mm"), nullptr);
}

TEST(ReadPathCsvText, RowsAsWrittenAndErrorsNameTheLine) {
  const fs::path dir = fs::temp_directory_path() / ("jointsynth_pathtext_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "path.csv") << "step,x_mm,f\n-0.7,0.10000000000000009,\n0.1,2,3\n";
  Expected<PathCsvText> t = ReadPathCsvText(dir / "path.csv");
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  EXPECT_EQ(t->header, (std::vector<std::string>{"step", "x_mm", "f"}));
  ASSERT_EQ(t->rows.size(), 2u);
  EXPECT_EQ(t->rows[0], (std::vector<std::string>{"-0.7", "0.10000000000000009", ""}));
  EXPECT_EQ(t->lines, (std::vector<int>{2, 3}));
  std::ofstream(dir / "bad.csv") << "step,x_mm,f\n1,2,3\n1,2\n";
  Expected<PathCsvText> bad = ReadPathCsvText(dir / "bad.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().line, 3);
  EXPECT_NE(bad.error().message.find("expected 3 fields, got 2"), std::string::npos) << bad.error().message;
  std::ofstream(dir / "header.csv") << "frame,x\n";
  EXPECT_EQ(ReadPathCsvText(dir / "header.csv").error().line, 1);
  EXPECT_FALSE(ReadPathCsvText(dir / "missing.csv").ok());
  fs::remove_all(dir);
}

class SurfaceExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("jointsynth_surface_export_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    Expected<Scene> scene = LoadScene(fs::path(JOINTSYNTH_SOURCE_DIR) / "scenes" / "two_cubes.toml");
    ASSERT_TRUE(scene.ok()) << scene.error().ToString();
    scene_ = std::make_unique<Scene>(std::move(*scene));
    SimulationOptions options;
    options.out = dir_ / "run";
    ASSERT_TRUE(Simulate(*scene_, options).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The reference patch on `measured` (the contact-area module's own, re-running marching cubes):
  // its triangle count at the step with motion `motion_W`.
  size_t ReferencePatchTriangles(bool moving_measured, const Eigen::Isometry3d& motion_W) const {
    const VoxelBody& measured = moving_measured ? scene_->moving : scene_->fixed;
    const VoxelBody& other = moving_measured ? scene_->fixed : scene_->moving;
    const Eigen::Isometry3d X_WF = scene_->fixed.grid().X_WG(), X_WM = motion_W * scene_->moving.grid().X_WG();
    const ContactSurface surface = ContactSurface::Build(measured, ThesisAreaOptions(scene_->spec));
    const Eigen::Isometry3d X_MO = moving_measured ? X_WM.inverse() * X_WF : X_WF.inverse() * X_WM;
    return BuildContactPatchMeshes(measured, surface, other, X_MO).patch.triangles.size();
  }

  fs::path dir_;
  std::unique_ptr<Scene> scene_;
};

TEST_F(SurfaceExportTest, VtpSeriesFixedOnceFieldDataAndBothPatches) {
  const fs::path out = dir_ / "vtp";
  fs::create_directories(out);
  SurfaceExportOptions options;
  size_t progress = 0;
  options.on_frame = [&](size_t done, size_t) { progress = done; };
  Expected<SurfaceExport> e = ExportRunSurfaces(*scene_, dir_ / "run", out, options);
  ASSERT_TRUE(e.ok()) << e.error().ToString();
  Expected<std::vector<StepTransform>> steps = ReadTransformsCsv(dir_ / "run" / "transforms.csv");
  ASSERT_TRUE(steps.ok());
  const size_t n = steps->size();
  ASSERT_EQ(n, 5u);
  EXPECT_EQ(e->frames, n);
  EXPECT_EQ(progress, n);
  EXPECT_EQ(e->series, out / "path.pvd");
  EXPECT_EQ(e->files.size(), 1 + 2 * n + 1);
  // The folder holds exactly the files reported; one fixed-body surface.
  std::set<std::string> names;
  for (const fs::directory_entry& f : fs::directory_iterator(out)) names.insert(f.path().filename().string());
  std::set<std::string> reported;
  int64_t bytes = 0;
  for (const fs::path& f : e->files) {
    reported.insert(f.filename().string());
    bytes += static_cast<int64_t>(fs::file_size(f));
  }
  EXPECT_EQ(names, reported);
  EXPECT_EQ(e->bytes, bytes);
  EXPECT_EQ(std::count_if(names.begin(), names.end(), [](const std::string& s) { return s.rfind("fixed", 0) == 0 && s.find("contact") == std::string::npos; }), 1);
  // path.pvd: per step the fixed body's one file, the moving body's and the fixed patch's.
  const std::vector<std::string> pvd = Lines(testing_vtp::ReadAll((out / "path.pvd").string()));
  std::vector<std::string> fixed_files;
  for (const std::string& line : pvd)
    if (line.find("part=\"0\"") != std::string::npos) fixed_files.push_back(testing_vtp::TagAttribute(line, line.find("<DataSet"), "file"));
  EXPECT_EQ(fixed_files, std::vector<std::string>(n, "fixed.vtp"));

  const ParsedVtp fixed = ParseVtp(testing_vtp::ReadAll((out / "fixed.vtp").string()));
  EXPECT_EQ(fixed.compressor, "vtkZLibDataCompressor");
  EXPECT_EQ(fixed.Get("FieldData", "body").texts, std::vector<std::string>{"lower"});
  EXPECT_FALSE(fixed.Has("FieldData", "frame")) << "the fixed body carries no step";
  Expected<PathCsvText> path = ReadPathCsvText(dir_ / "run" / "path.csv");
  ASSERT_TRUE(path.ok());
  TriangleMesh fixed_mesh;
  const std::vector<double>& fixed_points = fixed.Get("Points", "Points").values;
  for (size_t v = 0; v + 2 < fixed_points.size(); v += 3)
    fixed_mesh.vertices.push_back({fixed_points[v], fixed_points[v + 1], fixed_points[v + 2]});
  const std::vector<double>& corners = fixed.Get("Polys", "connectivity").values;
  for (size_t t = 0; t + 2 < corners.size(); t += 3)
    fixed_mesh.triangles.push_back({static_cast<int32_t>(corners[t]), static_cast<int32_t>(corners[t + 1]),
                                    static_cast<int32_t>(corners[t + 2])});
  int moving_patches = 0, fixed_patches = 0;
  for (size_t k = 0; k < n; ++k) {
    char moving_name[64], patch_name[64];
    std::snprintf(moving_name, sizeof moving_name, "moving_%04zu.vtp", k);
    std::snprintf(patch_name, sizeof patch_name, "fixed_contact_%04zu.vtp", k);
    const ParsedVtp moving = ParseVtp(testing_vtp::ReadAll((out / moving_name).string()));
    const ParsedVtp patch = ParseVtp(testing_vtp::ReadAll((out / patch_name).string()));
    // Field data: path.csv's row k (every feasible step, in order), the numbers exactly.
    for (const ParsedVtp* v : {&moving, &patch}) {
      EXPECT_EQ(v->Get("FieldData", "frame").values, std::vector<double>{static_cast<double>(k)});
      for (size_t c = 0; c < path->header.size(); ++c) {
        const std::string& h = path->header[c];
        const std::string& text = path->rows[k][c];
        if (text.empty() || h == "stop_reason" || h == "decision") continue;
        const std::string name = h == "step" ? "step_x_mm" : h == "f" ? "f_mm" : h;
        ASSERT_TRUE(v->Has("FieldData", name)) << name;
        EXPECT_EQ(v->Get("FieldData", name).values, std::vector<double>{std::stod(text)}) << name;
      }
      EXPECT_EQ(v->Get("FieldData", "stop_reason").texts.at(0), path->rows[k][13]);
    }
    EXPECT_EQ(moving.Get("FieldData", "body").texts, std::vector<std::string>{"upper"});
    EXPECT_EQ(patch.Get("FieldData", "body").texts, std::vector<std::string>{"lower"});
    // Each body's own patch, against the contact-area module's with that body measured.
    const auto& cells = moving.Get("CellData", "contact").values;
    const size_t moving_triangles = static_cast<size_t>(std::count(cells.begin(), cells.end(), 1.0));
    EXPECT_EQ(moving_triangles, ReferencePatchTriangles(true, (*steps)[k].motion_W)) << k;
    EXPECT_EQ(static_cast<size_t>(patch.polys), ReferencePatchTriangles(false, (*steps)[k].motion_W)) << k;
    EXPECT_EQ(patch.Get("CellData", "contact").values, std::vector<double>(patch.polys, 1.0));
    const auto& point_contact = moving.Get("PointData", "contact").values;
    EXPECT_EQ(std::count(point_contact.begin(), point_contact.end(), 1.0) > 0, moving_triangles > 0);
    moving_patches += moving_triangles > 0;
    fixed_patches += patch.polys > 0;
    // penetration_mm: how far each moving point lies inside the fixed cube's surface (fixed.vtp's own
    // triangles), against brute force: the distance to every triangle, the sign by the winding number.
    const std::vector<double>& p_W = moving.Get("Points", "Points").values;
    const std::vector<double>& depth = moving.Get("PointData", "penetration_mm").values;
    ASSERT_EQ(depth.size() * 3, p_W.size());
    double deepest = 0;
    for (size_t v = 0; v < depth.size(); ++v) {
      const Eigen::Vector3d q(p_W[3 * v], p_W[3 * v + 1], p_W[3 * v + 2]);
      const double s = distance_test::BruteSignedDistance(fixed_mesh, q);
      EXPECT_NEAR(depth[v], std::max(0.0, -s), 1e-4) << k << " " << v;  // the points are floats
      deepest = std::max(deepest, depth[v]);
    }
    EXPECT_GT(deepest, 0) << k;
    EXPECT_EQ(patch.Get("PointData", "penetration_mm").values.size(), static_cast<size_t>(patch.points));
  }
  EXPECT_EQ(moving_patches, static_cast<int>(n)) << "the cubes touch at every step: a patch on the moving cube";
  EXPECT_EQ(fixed_patches, static_cast<int>(n));
  EXPECT_GT(e->patch_vertices[0], 0);
  EXPECT_GT(e->patch_vertices[1], 0);
}

// A congruence run: the bones only compress the cartilage layer, so the voxel rule finds no patch;
// the export's patch is where the layer is compressed, with its compression as `compression_mm`,
// which for an ellipsoid on a flat plate (top at y = 4 mm, its distance field y − 4) is 1.5 − (y − 4)
// at each moving point the layer reaches.
TEST(SurfaceExportCongruence, ThePatchIsTheCompressedLayerWithItsCompression) {
  const fs::path dir = fs::temp_directory_path() / ("jointsynth_surface_export_layer_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  Expected<SceneSpec> spec =
      ParseSceneString(testing::PlatePhantomToml("0.0", "5.0", "5.0", "", "direction = [0.0, -1.0, 0.0]\n"), "plate.toml");
  ASSERT_TRUE(spec.ok()) << spec.error().ToString();
  Expected<Scene> scene = BuildScene(*std::move(spec), 2);
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  SimulationOptions run;
  run.out = dir / "run";
  run.threads = 2;
  ASSERT_TRUE(Simulate(*scene, run).ok());
  fs::create_directories(dir / "vtp");
  Expected<SurfaceExport> e = ExportRunSurfaces(*scene, dir / "run", dir / "vtp", {});
  ASSERT_TRUE(e.ok()) << e.error().ToString();
  ASSERT_EQ(e->frames, 2u);
  EXPECT_GT(e->patch_vertices[0], 0);
  EXPECT_GT(e->patch_vertices[1], 0);
  for (const char* name : {"moving_0000.vtp", "moving_0001.vtp"}) {
    const ParsedVtp moving = ParseVtp(testing_vtp::ReadAll((dir / "vtp" / name).string()));
    ASSERT_FALSE(moving.Has("PointData", "penetration_mm"));
    const std::vector<double>& p_W = moving.Get("Points", "Points").values;
    const std::vector<double>& c = moving.Get("PointData", "compression_mm").values;
    const std::vector<double>& contact = moving.Get("PointData", "contact").values;
    int compressed = 0;
    for (size_t v = 0; v < c.size(); ++v) {
      EXPECT_EQ(contact[v], c[v] > 0 ? 1.0 : 0.0) << v;
      if (c[v] == 0) continue;
      ++compressed;
      EXPECT_NEAR(c[v], 1.5 - (p_W[3 * v + 1] - 4.0), 0.03) << name << " " << v;
    }
    EXPECT_GT(compressed, 10) << name;
    const ParsedVtp patch = ParseVtp(testing_vtp::ReadAll((dir / "vtp" / ("fixed_contact_" + std::string(name).substr(7))).string()));
    EXPECT_GT(patch.polys, 0) << name;
    for (double d : patch.Get("PointData", "compression_mm").values) EXPECT_GT(d, 0) << name;
  }
  fs::remove_all(dir);
}

TEST_F(SurfaceExportTest, StlAndPlyWriteAnIndex) {
  for (SurfaceFormat format : {SurfaceFormat::kStl, SurfaceFormat::kPly}) {
    const std::string ext = format == SurfaceFormat::kStl ? "stl" : "ply";
    const fs::path out = dir_ / ext;
    fs::create_directories(out);
    SurfaceExportOptions options;
    options.format = format;
    Expected<SurfaceExport> e = ExportRunSurfaces(*scene_, dir_ / "run", out, options);
    ASSERT_TRUE(e.ok()) << e.error().ToString();
    EXPECT_EQ(e->series, out / "index.csv");
    // STL: fixed.stl once (it carries no patch, so it never changes), moving_NNNN.stl per frame; PLY:
    // both bodies per frame (the patch's colours change).
    const bool stl = format == SurfaceFormat::kStl;
    EXPECT_EQ(e->files.size(), stl ? e->frames + 2 : 2 * e->frames + 1);
    const std::vector<std::string> index = Lines(testing_vtp::ReadAll((out / "index.csv").string()));
    ASSERT_EQ(index.size(), 1 + e->frames);
    EXPECT_EQ(index[0],
              "frame,step,fixed_file,moving_file,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,dorsi_plantar_deg,"
              "inversion_eversion_deg,internal_external_deg,medial_lateral_mm,anterior_posterior_mm,superior_inferior_mm");
    Expected<PathCsvText> path = ReadPathCsvText(dir_ / "run" / "path.csv");
    ASSERT_TRUE(path.ok());
    for (size_t k = 0; k < e->frames; ++k) {
      const std::vector<std::string> row = Split(index[k + 1]);
      ASSERT_EQ(row.size(), 16u) << index[k + 1];
      EXPECT_EQ(row[0], std::to_string(k));
      EXPECT_EQ(row[1], path->rows[k][0]);
      EXPECT_TRUE(fs::exists(out / row[2])) << row[2];
      EXPECT_TRUE(fs::exists(out / row[3])) << row[3];
      EXPECT_EQ(row[2].substr(row[2].size() - 3), ext);
      if (stl) EXPECT_EQ(row[2], "fixed.stl");
      else EXPECT_EQ(row[2], "fixed_" + std::string(4 - std::to_string(k).size(), '0') + std::to_string(k) + ".ply");
      // The pose as path.csv prints it, character for character.
      for (int c = 0; c < 6; ++c) EXPECT_EQ(row[4 + c], path->rows[k][1 + c]);
      EXPECT_EQ(row[15], path->rows[k][path->header.size() - 1]);
    }
  }
}

TEST_F(SurfaceExportTest, ATransformsStepWithoutAPathRowIsAnError) {
  // path.csv without its last row: transforms.csv's last step has no row (named with both files).
  std::vector<std::string> lines = Lines(testing_vtp::ReadAll((dir_ / "run" / "path.csv").string()));
  lines.pop_back();
  std::ofstream csv(dir_ / "run" / "path.csv");
  for (const std::string& l : lines) csv << l << "\n";
  csv.close();
  fs::create_directories(dir_ / "out");
  Expected<SurfaceExport> e = ExportRunSurfaces(*scene_, dir_ / "run", dir_ / "out", {});
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().file, (dir_ / "run" / "transforms.csv").string());
  EXPECT_EQ(e.error().line, 6);
  EXPECT_NE(e.error().message.find("path.csv"), std::string::npos) << e.error().message;
}

}  // namespace
}  // namespace jointsynth
