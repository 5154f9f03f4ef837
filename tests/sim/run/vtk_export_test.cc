// Tests for sim/run/vtk_export.h: the .vtp parses (ASCII and binary appended), its declared point
// and cell counts match the arrays, the points are the placed vertices, and the contact scalar's
// non-zero count equals the patch's vertex count; the .pvd lists every dataset.
#include "sim/run/vtk_export.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Attribute `key` of the first tag starting at or after `from` whose name is `tag`.
std::string Attribute(const std::string& s, const std::string& tag, const std::string& key, size_t from = 0) {
  const size_t t = s.find("<" + tag, from);
  if (t == std::string::npos) return "";
  const size_t end = s.find('>', t);
  const size_t k = s.find(" " + key + "=\"", t);
  if (k == std::string::npos || k > end) return "";
  const size_t v = k + key.size() + 3;
  return s.substr(v, s.find('"', v) - v);
}

// The arrays of a .vtp, read independently of the writer: ASCII text or raw appended blocks with
// UInt64 byte counts.
struct Vtp {
  int64_t declared_points = -1, declared_polys = -1;
  std::map<std::string, std::vector<double>> arrays;  // by Name
  std::map<std::string, std::string> types;
};

Vtp ParseVtp(const std::string& s) {
  Vtp v;
  EXPECT_EQ(s.rfind("<?xml", 0), 0u);
  EXPECT_NE(s.find("<VTKFile type=\"PolyData\""), std::string::npos);
  EXPECT_EQ(Attribute(s, "VTKFile", "byte_order"), "LittleEndian");
  v.declared_points = std::stoll(Attribute(s, "Piece", "NumberOfPoints"));
  v.declared_polys = std::stoll(Attribute(s, "Piece", "NumberOfPolys"));
  const size_t appended_at = s.find("<AppendedData");
  const size_t data_start = appended_at == std::string::npos ? std::string::npos : s.find('_', appended_at) + 1;
  size_t pos = 0;
  while ((pos = s.find("<DataArray", pos)) != std::string::npos && pos < appended_at) {
    const std::string name = Attribute(s, "DataArray", "Name", pos);
    const std::string type = Attribute(s, "DataArray", "type", pos);
    const std::string format = Attribute(s, "DataArray", "format", pos);
    v.types[name] = type;
    std::vector<double>& out = v.arrays[name];
    const size_t tag_end = s.find('>', pos);
    if (format == "ascii") {
      const size_t close = s.find("</DataArray>", tag_end);
      std::istringstream ss(s.substr(tag_end + 1, close - tag_end - 1));
      double d;
      while (ss >> d) out.push_back(d);
      EXPECT_TRUE(ss.eof()) << name;
    } else {
      EXPECT_EQ(format, "appended");
      const size_t at = data_start + std::stoull(Attribute(s, "DataArray", "offset", pos));
      uint64_t bytes = 0;
      std::memcpy(&bytes, &s[at], 8);
      const char* p = &s[at + 8];
      const size_t size = type == "Float32" ? 4 : 8;
      EXPECT_EQ(bytes % size, 0u);
      for (uint64_t i = 0; i < bytes / size; ++i) {
        if (type == "Float32") {
          float f;
          std::memcpy(&f, p + 4 * i, 4);
          out.push_back(f);
        } else if (type == "Float64") {
          double d;
          std::memcpy(&d, p + 8 * i, 8);
          out.push_back(d);
        } else {
          int64_t n;
          std::memcpy(&n, p + 8 * i, 8);
          out.push_back(static_cast<double>(n));
        }
      }
    }
    pos = tag_end;
  }
  return v;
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

TEST_P(VtkExportTest, CountsPointsAndContactScalarMatch) {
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
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X_WB.translation() = Eigen::Vector3d(10.25, -3.5, 0.125);
  VtpSurface surface{&mesh, X_WB, {}};
  Expected<VtpResult> r = WriteVtp(dir_ / "moving_0000.vtp", surface, GetParam());
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->contact_nonzero, 9);

  const std::string text = ReadAll(dir_ / "moving_0000.vtp");
  EXPECT_EQ(r->bytes, static_cast<int64_t>(text.size()));
  const Vtp v = ParseVtp(text);
  EXPECT_EQ(v.declared_points, 49);
  EXPECT_EQ(v.declared_polys, 72);
  ASSERT_EQ(v.arrays.at("Points").size(), 3u * 49u);
  ASSERT_EQ(v.arrays.at("connectivity").size(), 3u * 72u);
  ASSERT_EQ(v.arrays.at("offsets").size(), 72u);
  ASSERT_EQ(v.arrays.at("contact").size(), 49u);
  EXPECT_EQ(v.types.at("contact"), "Float32");
  EXPECT_EQ(v.arrays.at("offsets").back(), 3 * 72);
  EXPECT_EQ(std::count_if(v.arrays.at("contact").begin(), v.arrays.at("contact").end(), [](double c) { return c != 0; }),
            patch_vertices);
  // Points are the placed vertices, exactly (Float64; ASCII uses shortest round-trip text).
  for (size_t k = 0; k < mesh.vertices.size(); ++k) {
    const Eigen::Vector3d p = X_WB * mesh.vertices[k];
    for (int c = 0; c < 3; ++c) ASSERT_EQ(v.arrays.at("Points")[3 * k + c], p[c]) << k;
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(v.arrays.at("connectivity")[3 * t + c], mesh.triangles[t][c]);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1) << "no temporary left";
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
  const Vtp v = ParseVtp(ReadAll(dir_ / "b.vtp"));
  EXPECT_EQ(v.arrays.at("contact"), std::vector<double>(9, 0.0));

  std::vector<float> wrong(3, 1.0f);
  Expected<VtpResult> bad = WriteVtp(dir_ / "c.vtp", {&mesh, Eigen::Isometry3d::Identity(), wrong}, GetParam());
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "contact");
  TriangleMesh broken = mesh;
  broken.triangles[0][1] = 99;
  EXPECT_EQ(WriteVtp(dir_ / "d.vtp", {&broken, Eigen::Isometry3d::Identity(), {}}, GetParam()).error().field,
            "triangles");
  EXPECT_FALSE(WriteVtp(dir_ / "missing" / "e.vtp", {&mesh, Eigen::Isometry3d::Identity(), {}}, GetParam()).ok());
  EXPECT_FALSE(fs::exists(dir_ / "c.vtp"));
  EXPECT_FALSE(fs::exists(dir_ / "d.vtp"));
}

INSTANTIATE_TEST_SUITE_P(Encodings, VtkExportTest,
                         ::testing::Values(VtpEncoding::kAscii, VtpEncoding::kBinaryAppended));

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
