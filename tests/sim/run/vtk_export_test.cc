// Tests for sim/run/vtk_export.h, read back by an independent reader (tests/sim/run/vtp_test_reader.h,
// zlib's own uncompress for the compressed blocks): in every encoding the declared point and cell
// counts match the arrays, the points are the placed vertices as floats, the normals the faces'
// outward normals, connectivity the triangles, the contact arrays and the field data the values
// given (Float64 exactly); the zlib blocks have VTK's layout; the .pvd lists every dataset.
#include "sim/run/vtk_export.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "tests/sim/run/vtp_test_reader.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;
using testing_vtp::ParsedVtp;
using testing_vtp::ParseVtp;

std::string ReadAll(const fs::path& p) { return testing_vtp::ReadAll(p.string()); }

// Attribute `key` of the first tag starting at or after `from` whose name is `tag`.
std::string Attribute(const std::string& s, const std::string& tag, const std::string& key, size_t from = 0) {
  const size_t t = s.find("<" + tag, from);
  if (t == std::string::npos) return "";
  return testing_vtp::TagAttribute(s, t, key);
}

// A flat n×n grid of quads in the x–z plane (2n² triangles, (n+1)² vertices).
TriangleMesh Plate(int n) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back(i, 0, j);
  const auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  return m;
}

class VtkExportTest : public ::testing::TestWithParam<VtpEncoding> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("jointsynth_vtk_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(static_cast<int>(GetParam())));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(VtkExportTest, CountsPointsNormalsAndContactMatchTheMesh) {
  TriangleMesh mesh = Plate(6);
  // The patch: the vertices with 2 ≤ i ≤ 4 and 1 ≤ j ≤ 3 (3×3 = 9), carried in vertex_scalar.
  mesh.vertex_scalar.assign(mesh.vertices.size(), 0.0f);
  int patch_vertices = 0;
  for (size_t k = 0; k < mesh.vertices.size(); ++k) {
    const Eigen::Vector3d& p = mesh.vertices[k];
    if (p.x() >= 2 && p.x() <= 4 && p.z() >= 1 && p.z() <= 3) {
      mesh.vertex_scalar[k] = 1;
      ++patch_vertices;
    }
  }
  ASSERT_EQ(patch_vertices, 9);
  std::vector<float> cells(mesh.triangles.size(), 0.0f);
  cells[5] = 1.0f;
  cells[70] = 0.5f;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X_WB.translation() = Eigen::Vector3d(10.25, -3.5, 0.125);
  VtpSurface surface{&mesh, X_WB, {}, cells, {}};
  Expected<VtpResult> r = WriteVtp(dir_ / "moving_0000.vtp", surface, GetParam());
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->contact_nonzero, 9);

  const std::string text = ReadAll(dir_ / "moving_0000.vtp");
  EXPECT_EQ(r->bytes, static_cast<int64_t>(text.size()));
  const ParsedVtp v = ParseVtp(text);
  EXPECT_EQ(v.header_type, "UInt64");
  EXPECT_EQ(v.compressor, GetParam() == VtpEncoding::kZlibAppended ? "vtkZLibDataCompressor" : "");
  EXPECT_EQ(v.points, 49);
  EXPECT_EQ(v.polys, 72);
  const auto& points = v.Get("Points", "Points");
  EXPECT_EQ(points.type, "Float32");
  EXPECT_EQ(points.components, 3);
  ASSERT_EQ(points.values.size(), 3u * 49u);
  const auto& connectivity = v.Get("Polys", "connectivity");
  EXPECT_EQ(connectivity.type, "Int32");
  ASSERT_EQ(connectivity.values.size(), 3u * 72u);
  ASSERT_EQ(v.Get("Polys", "offsets").values.size(), 72u);
  EXPECT_EQ(v.Get("Polys", "offsets").values.back(), 3 * 72);
  const auto& contact = v.Get("PointData", "contact");
  ASSERT_EQ(contact.values.size(), 49u);
  EXPECT_EQ(contact.type, "Float32");
  EXPECT_EQ(std::count_if(contact.values.begin(), contact.values.end(), [](double c) { return c != 0; }),
            patch_vertices);
  for (size_t k = 0; k < mesh.vertices.size(); ++k) EXPECT_EQ(contact.values[k], mesh.vertex_scalar[k]) << k;
  const auto& cell_contact = v.Get("CellData", "contact");
  ASSERT_EQ(cell_contact.values.size(), 72u);
  for (size_t t = 0; t < cells.size(); ++t) EXPECT_EQ(cell_contact.values[t], cells[t]) << t;
  // Points are the placed vertices rounded to float (the nearest float: ASCII prints it exactly).
  for (size_t k = 0; k < mesh.vertices.size(); ++k) {
    const Eigen::Vector3d p = X_WB * mesh.vertices[k];
    for (int c = 0; c < 3; ++c) ASSERT_EQ(points.values[3 * k + c], static_cast<float>(p[c])) << k;
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(connectivity.values[3 * t + c], mesh.triangles[t][c]);
  // Every face of the plate has (b − a) × (c − a) along +y in the body frame: so has every vertex
  // normal, rotated into world (to a float's precision).
  const auto& normals = v.Get("PointData", "Normals");
  EXPECT_EQ(normals.type, "Float32");
  ASSERT_EQ(normals.values.size(), 3u * 49u);
  const Eigen::Vector3d n_W = X_WB.linear() * Eigen::Vector3d::UnitY();
  for (size_t k = 0; k < mesh.vertices.size(); ++k)
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(normals.values[3 * k + c], n_W[c], 1e-7) << k;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1) << "no temporary left";
}

// A closed surface: a tetrahedron with its faces counter-clockwise seen from outside. Every vertex
// normal points away from the centroid (the mean of its three faces' outward normals).
TEST_P(VtkExportTest, NormalsPointOutOfAClosedSurface) {
  TriangleMesh tet;
  tet.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  ASSERT_TRUE(WriteVtp(dir_ / "tet.vtp", {&tet, Eigen::Isometry3d::Identity(), {}, {}, {}}, GetParam()).ok());
  const ParsedVtp v = ParseVtp(ReadAll(dir_ / "tet.vtp"));
  const auto& n = v.Get("PointData", "Normals").values;
  const Eigen::Vector3d centroid(0.25, 0.25, 0.25);
  for (size_t k = 0; k < 4; ++k) {
    const Eigen::Vector3d normal(n[3 * k], n[3 * k + 1], n[3 * k + 2]);
    EXPECT_NEAR(normal.norm(), 1.0, 1e-6);
    EXPECT_GT(normal.dot(tet.vertices[k] - centroid), 0) << k;
  }
  // The origin's three faces have normals −x, −y, −z with equal areas: their mean is −(1,1,1)/√3.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(n[c], -1 / std::sqrt(3.0), 1e-7);
  // Without normals: no array, and the PointData names no Normals attribute.
  ASSERT_TRUE(WriteVtp(dir_ / "bare.vtp", {&tet, Eigen::Isometry3d::Identity(), {}, {}, {}, false}, GetParam()).ok());
  const std::string bare = ReadAll(dir_ / "bare.vtp");
  EXPECT_FALSE(ParseVtp(bare).Has("PointData", "Normals"));
  EXPECT_EQ(bare.find("Normals"), std::string::npos);
}

// Field data: one tuple per array, before the Piece, in the order given, numbers exact.
TEST_P(VtkExportTest, FieldDataReadsBackExactly) {
  const TriangleMesh mesh = Plate(1);
  const VtpField fields[] = {{"body", std::string("talus & co")},
                             {"frame", int64_t{12}},
                             {"x_mm", -10.999999999999998},
                             {"f_mm", 417.0195140409101},
                             {"iterations", int64_t{-3}},
                             {"stop_reason", std::string("line_search_stalled")},
                             {"empty", std::string()}};
  ASSERT_TRUE(WriteVtp(dir_ / "f.vtp", {&mesh, Eigen::Isometry3d::Identity(), {}, {}, fields}, GetParam()).ok());
  const std::string text = ReadAll(dir_ / "f.vtp");
  EXPECT_LT(text.find("<FieldData>"), text.find("<Piece"));
  const ParsedVtp v = ParseVtp(text);
  ASSERT_EQ(v.sections.at("FieldData").size(), 7u);
  EXPECT_EQ(v.Get("FieldData", "body").texts, std::vector<std::string>{"talus & co"});
  EXPECT_EQ(v.Get("FieldData", "body").type, "String");
  EXPECT_EQ(v.Get("FieldData", "frame").type, "Int64");
  EXPECT_EQ(v.Get("FieldData", "frame").values, std::vector<double>{12});
  EXPECT_EQ(v.Get("FieldData", "x_mm").type, "Float64");
  EXPECT_EQ(v.Get("FieldData", "x_mm").values, std::vector<double>{-10.999999999999998});
  EXPECT_EQ(v.Get("FieldData", "f_mm").values, std::vector<double>{417.0195140409101});
  EXPECT_EQ(v.Get("FieldData", "iterations").values, std::vector<double>{-3});
  EXPECT_EQ(v.Get("FieldData", "stop_reason").texts, std::vector<std::string>{"line_search_stalled"});
  EXPECT_EQ(v.Get("FieldData", "empty").texts, std::vector<std::string>{""});
  for (const auto& [name, array] : v.sections.at("FieldData")) EXPECT_EQ(array.tuples, 1) << name;
  // The names in the order given.
  size_t at = 0;
  for (const VtpField& f : fields) {
    const size_t next = text.find("Name=\"" + f.name + "\"", at);
    ASSERT_NE(next, std::string::npos) << f.name;
    at = next;
  }
}

TEST_P(VtkExportTest, ExplicitContactOverridesAndBadInputsAreErrors) {
  const TriangleMesh mesh = Plate(2);
  std::vector<float> contact(mesh.vertices.size(), 0.0f);
  contact[4] = 1.0f;
  Expected<VtpResult> r = WriteVtp(dir_ / "a.vtp", {&mesh, Eigen::Isometry3d::Identity(), contact}, GetParam());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->contact_nonzero, 1);
  // No scalar at all: the array is still there, all zero.
  Expected<VtpResult> none = WriteVtp(dir_ / "b.vtp", {&mesh, Eigen::Isometry3d::Identity(), {}}, GetParam());
  ASSERT_TRUE(none.ok());
  const ParsedVtp v = ParseVtp(ReadAll(dir_ / "b.vtp"));
  EXPECT_EQ(v.Get("PointData", "contact").values, std::vector<double>(9, 0.0));
  EXPECT_FALSE(v.Has("CellData", "contact")) << "no cell array unless one is given";

  std::vector<float> wrong(3, 1.0f);
  Expected<VtpResult> bad = WriteVtp(dir_ / "c.vtp", {&mesh, Eigen::Isometry3d::Identity(), wrong}, GetParam());
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "contact");
  EXPECT_EQ(WriteVtp(dir_ / "c.vtp", {&mesh, Eigen::Isometry3d::Identity(), {}, wrong}, GetParam()).error().field,
            "contact_cells");
  const VtpField twice[] = {{"x_mm", 1.0}, {"x_mm", 2.0}};
  EXPECT_EQ(WriteVtp(dir_ / "c.vtp", {&mesh, Eigen::Isometry3d::Identity(), {}, {}, twice}, GetParam()).error().field,
            "fields");
  const VtpField unnamed[] = {{"", 1.0}};
  EXPECT_EQ(WriteVtp(dir_ / "c.vtp", {&mesh, Eigen::Isometry3d::Identity(), {}, {}, unnamed}, GetParam()).error().field,
            "fields");
  TriangleMesh broken = mesh;
  broken.triangles[0][1] = 99;
  EXPECT_EQ(WriteVtp(dir_ / "d.vtp", {&broken, Eigen::Isometry3d::Identity(), {}}, GetParam()).error().field,
            "triangles");
  EXPECT_FALSE(WriteVtp(dir_ / "missing" / "e.vtp", {&mesh, Eigen::Isometry3d::Identity(), {}}, GetParam()).ok());
  EXPECT_FALSE(fs::exists(dir_ / "c.vtp"));
  EXPECT_FALSE(fs::exists(dir_ / "d.vtp"));
}

INSTANTIATE_TEST_SUITE_P(Encodings, VtkExportTest,
                         ::testing::Values(VtpEncoding::kAscii, VtpEncoding::kBinaryAppended,
                                           VtpEncoding::kZlibAppended));

// The zlib encoding on an array of several blocks: VTK's header (blocks, 32768, the partial last
// block's size, each block's compressed size), every block but the last 32768 bytes before
// compression, the arrays equal to the raw encoding's; and the file much smaller than raw.
TEST(VtkExportZlib, BlocksAsVtkWritesThemAndSmallerThanRaw) {
  const fs::path dir = fs::temp_directory_path() / ("jointsynth_vtk_zlib_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const TriangleMesh mesh = Plate(60);  // 3721 points, 7200 triangles: connectivity 86400 bytes as Int32
  ASSERT_TRUE(WriteVtp(dir / "z.vtp", {&mesh, Eigen::Isometry3d::Identity()}, VtpEncoding::kZlibAppended).ok());
  ASSERT_TRUE(WriteVtp(dir / "r.vtp", {&mesh, Eigen::Isometry3d::Identity()}, VtpEncoding::kBinaryAppended).ok());
  const ParsedVtp z = ParseVtp(ReadAll(dir / "z.vtp")), r = ParseVtp(ReadAll(dir / "r.vtp"));
  const auto& header = z.Get("Polys", "connectivity").header;
  ASSERT_GE(header.size(), 3u);
  const uint64_t bytes = 3 * 7200 * 4;
  EXPECT_EQ(header[0], (bytes + 32767) / 32768);
  EXPECT_EQ(header[1], 32768u);
  EXPECT_EQ(header[2], bytes % 32768);
  EXPECT_EQ(header.size(), 3 + header[0]);
  for (const auto& [section, arrays] : r.sections)
    for (const auto& [name, array] : arrays) EXPECT_EQ(z.Get(section, name).values, array.values) << section << "/" << name;
  EXPECT_LT(fs::file_size(dir / "z.vtp"), fs::file_size(dir / "r.vtp") / 2);
  fs::remove_all(dir);
}

TEST(PvdTest, ListsEveryDataSetWithItsTimeAndPart) {
  const fs::path dir = fs::temp_directory_path() / ("jointsynth_pvd_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const PvdDataSet sets[] = {{-2.5, 0, "calcaneus", "frames/fixed_0000.vtp"},
                             {-2.5, 1, "talus", "frames/moving_0000.vtp"},
                             {0.0, 0, "calcaneus", "frames/fixed_0001.vtp"},
                             {0.0, 1, "talus & co", "frames/moving_0001.vtp"}};
  ASSERT_TRUE(WritePvd(dir / "path.pvd", sets).ok());
  const std::string s = ReadAll(dir / "path.pvd");
  EXPECT_NE(s.find("<VTKFile type=\"Collection\""), std::string::npos);
  size_t count = 0, pos = 0;
  while ((pos = s.find("<DataSet ", pos)) != std::string::npos) {
    EXPECT_EQ(Attribute(s, "DataSet", "file", pos), sets[count].file);
    EXPECT_EQ(std::stod(Attribute(s, "DataSet", "timestep", pos)), sets[count].timestep);
    EXPECT_EQ(std::stoi(Attribute(s, "DataSet", "part", pos)), sets[count].part);
    ++count;
    ++pos;
  }
  EXPECT_EQ(count, 4u);
  EXPECT_NE(s.find("name=\"talus &amp; co\""), std::string::npos);
  EXPECT_NE(s.find("</Collection>"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace jointsynth
