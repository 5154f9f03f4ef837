#include "voxel/geometry/mesh_io.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "tests/voxel/geometry/mesh_fixtures.h"

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

// ---- Test meshes and writers (written here, independently of the readers) --------------------

// double → float → double. The volatile matters: GCC 12.2's SLP vectoriser at -O2 drops the
// round trip in `Vector3d(float(p.x()), float(p.y()), float(p.z()))` when p comes from packet
// arithmetic (checked on this machine: x and y stayed unrounded; -fno-tree-slp-vectorize fixes it).
double RoundToFloat(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

// Icosphere of radius r: the icosahedron subdivided `levels` times, outward (counter-clockwise)
// triangles. Vertices are renumbered in order of first appearance in the triangle list (the order an
// STL reader that welds vertices reproduces) and rounded to float, so that every format (binary STL
// holds float32) stores them exactly.
TriangleMesh Icosphere(int levels, double r) {
  mesh_test::SubdividedIcosahedron ico = mesh_test::SubdivideIcosahedron(levels);
  std::vector<Eigen::Vector3d>& v = ico.vertices;
  std::vector<std::array<int32_t, 3>>& f = ico.triangles;
  TriangleMesh mesh;
  std::vector<int32_t> renumber(v.size(), -1);
  for (auto& tri : f) {
    for (int32_t& index : tri) {
      if (renumber[index] < 0) {
        renumber[index] = static_cast<int32_t>(mesh.vertices.size());
        const Eigen::Vector3d p = v[index].normalized() * r;
        mesh.vertices.emplace_back(RoundToFloat(p.x()), RoundToFloat(p.y()), RoundToFloat(p.z()));
      }
      index = renumber[index];
    }
  }
  mesh.triangles = f;
  return mesh;
}

// Volume by the divergence theorem, written out here for the checks.
double TetraVolume(const TriangleMesh& m) {
  double six = 0;
  for (const auto& t : m.triangles)
    six += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]]));
  return six / 6;
}

std::string Fmt(const char* format, double a, double b, double c) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, format, a, b, c);
  return buffer;
}

void PutU32(std::string* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void PutF32(std::string* out, float f) { PutU32(out, std::bit_cast<uint32_t>(f)); }

std::string StlBinary(const TriangleMesh& m, std::string header = "jointsynth test") {
  header.resize(80, ' ');
  std::string out = header;
  PutU32(&out, static_cast<uint32_t>(m.triangles.size()));
  for (const auto& t : m.triangles) {
    for (int i = 0; i < 3; ++i) PutF32(&out, 0.0f);
    for (int32_t index : t)
      for (int c = 0; c < 3; ++c) PutF32(&out, static_cast<float>(m.vertices[index][c]));
    out.append(2, '\0');
  }
  return out;
}

std::string StlAscii(const TriangleMesh& m) {
  std::string out = "solid test\n";
  for (const auto& t : m.triangles) {
    out += "  facet normal 0 0 1\n    outer loop\n";
    for (int32_t index : t) {
      const Eigen::Vector3d& p = m.vertices[index];
      out += Fmt("      vertex %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    }
    out += "    endloop\n  endfacet\n";
  }
  return out + "endsolid test\n";
}

std::string Obj(const TriangleMesh& m) {
  std::string out = "# test\no sphere\n";
  for (const auto& p : m.vertices) out += Fmt("v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
  for (const auto& t : m.triangles) out += Fmt("f %.0f %.0f %.0f\n", t[0] + 1.0, t[1] + 1.0, t[2] + 1.0);
  return out;
}

std::string PlyAscii(const TriangleMesh& m) {
  std::string out = "ply\nformat ascii 1.0\ncomment test\nelement vertex " +
                    std::to_string(m.vertices.size()) +
                    "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\n"
                    "element face " +
                    std::to_string(m.triangles.size()) +
                    "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : m.vertices) out += Fmt("%.17g %.17g %.17g 255\n", p.x(), p.y(), p.z());
  for (const auto& t : m.triangles) out += Fmt("3 %.0f %.0f %.0f\n", t[0], t[1], t[2]);
  return out;
}

std::string PlyBinary(const TriangleMesh& m) {
  std::string out = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                    std::to_string(m.vertices.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\n"
                    "element face " +
                    std::to_string(m.triangles.size()) +
                    "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : m.vertices) {
    for (int c = 0; c < 3; ++c) PutF32(&out, static_cast<float>(p[c]));
    PutF32(&out, 0.5f);
  }
  for (const auto& t : m.triangles) {
    out.push_back(3);
    for (int32_t index : t) PutU32(&out, static_cast<uint32_t>(index));
  }
  return out;
}

std::string Vtk(const TriangleMesh& m) {
  std::string out = "# vtk DataFile Version 3.0\ntest mesh\nASCII\nDATASET POLYDATA\nPOINTS " +
                    std::to_string(m.vertices.size()) + " double\n";
  for (const auto& p : m.vertices) out += Fmt("%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
  out += "POLYGONS " + std::to_string(m.triangles.size()) + " " +
         std::to_string(4 * m.triangles.size()) + "\n";
  for (const auto& t : m.triangles) out += Fmt("3 %.0f %.0f %.0f\n", t[0], t[1], t[2]);
  out += "CELL_DATA " + std::to_string(m.triangles.size()) + "\nNORMALS Normals float\n";
  for (size_t i = 0; i < m.triangles.size(); ++i) out += "0 0 1\n";
  return out;
}

std::string Vtp(const TriangleMesh& m) {
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" "
      "byte_order=\"LittleEndian\" compressor=\"vtkZLibDataCompressor\">\n<PolyData>\n"
      "<Piece NumberOfPoints=\"" +
      std::to_string(m.vertices.size()) + "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
      "NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(m.triangles.size()) + "\">\n"
      "<PointData Normals=\"Normals\">\n<DataArray type=\"Float32\" Name=\"Normals\" "
      "NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (size_t i = 0; i < m.vertices.size(); ++i) out += "0 0 1\n";
  out += "</DataArray>\n</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
  for (const auto& p : m.vertices) out += Fmt("%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
  out += "</DataArray>\n</Points>\n<Polys>\n<DataArray type=\"Int32\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
  for (const auto& t : m.triangles) out += Fmt("%.0f %.0f %.0f\n", t[0], t[1], t[2]);
  out += "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (size_t i = 0; i < m.triangles.size(); ++i) out += std::to_string(3 * (i + 1)) + " ";
  out += "\n</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  return out;
}

struct Encoded {
  const char* name;  // file name, its extension picks the reader
  std::string bytes;
};

std::vector<Encoded> AllEncodings(const TriangleMesh& m) {
  return {{"a_binary.stl", StlBinary(m)}, {"a_ascii.stl", StlAscii(m)}, {"a.obj", Obj(m)},
          {"a_ascii.ply", PlyAscii(m)},   {"a_binary.ply", PlyBinary(m)}, {"a.vtk", Vtk(m)},
          {"a.vtp", Vtp(m)}};
}

class TempDir {
 public:
  TempDir() {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            (std::string("jointsynth_mesh_io_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path Write(const std::string& name, const std::string& bytes) const {
    const fs::path file = path_ / name;
    std::ofstream(file, std::ios::binary) << bytes;
    return file;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string ParseError(std::string_view bytes, MeshFormat format, const std::string& label) {
  const Expected<TriangleMesh> mesh = ParseMesh(bytes, format, label);
  if (mesh.ok()) return "(parsed without error)";
  return mesh.error().ToString();
}

// ---- Round trips -----------------------------------------------------------------------------

TEST(MeshIoTest, EveryFormatGivesTheSameMesh) {
  const TriangleMesh sphere = Icosphere(2, 10.0);
  ASSERT_EQ(sphere.triangles.size(), 320u);  // 20·4²
  ASSERT_EQ(sphere.vertices.size(), 162u);   // 10·4² + 2
  const TempDir dir;
  for (const Encoded& encoded : AllEncodings(sphere)) {
    SCOPED_TRACE(encoded.name);
    const Expected<TriangleMesh> mesh = ReadMesh(dir.Write(encoded.name, encoded.bytes));
    ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
    ASSERT_EQ(mesh->vertices.size(), sphere.vertices.size());
    ASSERT_EQ(mesh->triangles, sphere.triangles);
    for (size_t v = 0; v < sphere.vertices.size(); ++v)
      ASSERT_EQ(mesh->vertices[v], sphere.vertices[v]) << "vertex " << v;
    EXPECT_TRUE(mesh->vertex_scalar.empty());
  }
}

TEST(MeshIoTest, ExtensionIsCaseInsensitive) {
  const TempDir dir;
  const Expected<TriangleMesh> mesh = ReadMesh(dir.Write("UPPER.STL", StlBinary(Icosphere(0, 1))));
  ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
  EXPECT_EQ(mesh->triangles.size(), 20u);
  EXPECT_EQ(MeshFormatFromPath("a/b.Vtp").value(), MeshFormat::kVtp);
  EXPECT_EQ(MeshFormatFromPath("a/b.PlY").value(), MeshFormat::kPly);
}

TEST(MeshIoTest, BinaryStlStartingWithSolidIsReadAsBinary) {
  // Many exporters write "solid" into the binary header; the size 84 + 50·n decides.
  const TriangleMesh sphere = Icosphere(1, 3.0);
  const std::string bytes = StlBinary(sphere, "solid exported by some CAD tool");
  const Expected<TriangleMesh> mesh = ParseMesh(bytes, MeshFormat::kStl, "s.stl");
  ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
  EXPECT_EQ(mesh->triangles, sphere.triangles);
}

TEST(MeshIoTest, StlWeldsIdenticalVertices) {
  // Two triangles of a unit square, sharing an edge; −0 and +0 are the same vertex.
  const std::string text =
      "solid sq\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
      "endloop\nendfacet\nFACET NORMAL nan nan nan\nOUTER LOOP\nVERTEX -0 0 0\nVERTEX 1 1 0\n"
      "VERTEX 0 1 0\nENDLOOP\nENDFACET\nendsolid sq\n";
  const Expected<TriangleMesh> mesh = ParseMesh(text, MeshFormat::kStl, "sq.stl");
  ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
  EXPECT_EQ(mesh->vertices.size(), 4u);
  const std::vector<std::array<int32_t, 3>> expected = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_EQ(mesh->triangles, expected);
}

// A unit cube [0, 1]³ as 6 outward quads, for the polygon forms.
constexpr char kCubeVertices[] =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n";

TEST(MeshIoTest, ObjPolygonsNegativeIndicesAndSlashForms) {
  const std::string text = std::string("mtllib x.mtl\n") + kCubeVertices +
                           "vt 0 0\nvn 0 0 1\ng cube\ns off\n"
                           "f 1/1/1 4/1/1 3/1/1 2/1/1\n"  // z = 0, normal −z
                           "f 5//1 6//1 7//1 8//1\n"      // z = 1
                           "f 1/1 2/1 6/1 5/1   # y = 0\n"
                           "f -5 -1 -2 -6\n"  // 4 8 7 3: y = 1
                           "f 1 5 8 4\n"      // x = 0
                           "f 2 3 7 6\n";     // x = 1
  const Expected<TriangleMesh> mesh = ParseMesh(text, MeshFormat::kObj, "cube.obj");
  ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
  EXPECT_EQ(mesh->vertices.size(), 8u);
  EXPECT_EQ(mesh->triangles.size(), 12u);  // 6 quads, fan-triangulated
  EXPECT_DOUBLE_EQ(TetraVolume(*mesh), 1.0);  // outward orientation kept
  const std::array<int32_t, 3> first{0, 3, 2}, second{0, 2, 1};
  EXPECT_EQ(mesh->triangles[0], first);
  EXPECT_EQ(mesh->triangles[1], second);
  const std::array<int32_t, 3> negative{3, 7, 6};  // −5 −1 −2 with 8 vertices read
  EXPECT_EQ(mesh->triangles[6], negative);
}

TEST(MeshIoTest, PlyBigEndianExtraElementsAndQuads) {
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nobj_info made by hand\nelement vertex 4\n"
      "property double x\nproperty double y\nproperty double z\n"
      "element face 1\nproperty uchar flags\nproperty list uint8 uint16 vertex_index\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  auto put_be = [&](uint64_t v, int bytes_count) {
    for (int i = bytes_count - 1; i >= 0; --i) bytes.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  const double xyz[4][3] = {{0, 0, 0}, {2, 0, 0}, {2, 3, 0}, {0, 3, 0}};
  for (const auto& p : xyz)
    for (double c : p) put_be(std::bit_cast<uint64_t>(c), 8);
  put_be(7, 1);  // flags
  put_be(4, 1);  // quad
  for (int i = 0; i < 4; ++i) put_be(static_cast<uint64_t>(i), 2);
  put_be(0, 4);
  put_be(1, 4);
  const Expected<TriangleMesh> mesh = ParseMesh(bytes, MeshFormat::kPly, "q.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
  ASSERT_EQ(mesh->vertices.size(), 4u);
  EXPECT_EQ(mesh->vertices[2], Eigen::Vector3d(2, 3, 0));
  const std::vector<std::array<int32_t, 3>> expected = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_EQ(mesh->triangles, expected);
}

TEST(MeshIoTest, VtkTriangleStripsAndNewLayout) {
  // A strip 0 1 2 3 over the square (0,0) (0,1) (1,0) (1,1) gives (0 1 2) and (2 1 3): one
  // orientation, both normals along −z here.
  const std::string classic =
      "# vtk DataFile Version 2.0\nstrip\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n"
      "0 0 0  0 1 0\n1 0 0  1 1 0\nLINES 1 3\n2 0 3\nTRIANGLE_STRIPS 1 5\n4 0 1 2 3\n";
  const Expected<TriangleMesh> strip = ParseMesh(classic, MeshFormat::kVtk, "s.vtk");
  ASSERT_TRUE(strip.ok()) << strip.error().ToString();
  const std::vector<std::array<int32_t, 3>> expected = {{0, 1, 2}, {2, 1, 3}};
  EXPECT_EQ(strip->triangles, expected);

  // VTK 5.1 writes OFFSETS and CONNECTIVITY arrays.
  const std::string modern =
      "# vtk DataFile Version 5.1\nquad\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n"
      "0 0 0 1 0 0 1 1 0 0 1 0\nMETADATA\nINFORMATION 0\n\n"
      "POLYGONS 2 4\nOFFSETS vtktypeint64\n0 4\nCONNECTIVITY vtktypeint64\n0 1 2 3\n";
  const Expected<TriangleMesh> quad = ParseMesh(modern, MeshFormat::kVtk, "q.vtk");
  ASSERT_TRUE(quad.ok()) << quad.error().ToString();
  const std::vector<std::array<int32_t, 3>> fan = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_EQ(quad->triangles, fan);
}

TEST(MeshIoTest, VtpStripsAndTwoPieces) {
  const std::string text =
      "<?xml version=\"1.0\"?>\n<!-- two pieces -->\n<VTKFile type='PolyData' version='0.1'>\n"
      "<PolyData>\n<Piece NumberOfPoints=\"3\" NumberOfPolys=\"1\">\n<Points>\n"
      "<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0"
      "</DataArray>\n</Points>\n<Polys>\n<DataArray type=\"Int32\" Name=\"connectivity\" "
      "format=\"ascii\">0 1 2</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" "
      "format=\"ascii\">3</DataArray>\n</Polys>\n</Piece>\n"
      "<Piece NumberOfPoints=\"4\" NumberOfStrips=\"1\">\n<Points>\n"
      "<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 1 0 1 1 1 0 1 1 1 1"
      "</DataArray>\n</Points>\n<Strips>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
      "format=\"ascii\">0 1 2 3</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" "
      "format=\"ascii\">4</DataArray>\n</Strips>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  const Expected<TriangleMesh> mesh = ParseMesh(text, MeshFormat::kVtp, "t.vtp");
  ASSERT_TRUE(mesh.ok()) << mesh.error().ToString();
  EXPECT_EQ(mesh->vertices.size(), 7u);
  const std::vector<std::array<int32_t, 3>> expected = {{0, 1, 2}, {3, 4, 5}, {5, 4, 6}};
  EXPECT_EQ(mesh->triangles, expected);
}

// ---- Malformed input: one line, file, line and what was wrong --------------------------------

TEST(MeshIoTest, MalformedBinaryStl) {
  std::string valid = StlBinary(Icosphere(0, 1));                    // 20 triangles, 1084 bytes
  ASSERT_EQ(valid.size(), 1084u);
  EXPECT_EQ(ParseError(valid.substr(0, 1000), MeshFormat::kStl, "t.stl"),
            "t.stl: binary STL size mismatch: the header says 20 triangles (1084 bytes), the file "
            "has 1000 bytes");
  std::string wrong_count = valid;
  wrong_count[80] = 21;
  EXPECT_EQ(ParseError(wrong_count, MeshFormat::kStl, "t.stl"),
            "t.stl: binary STL size mismatch: the header says 21 triangles (1134 bytes), the file "
            "has 1084 bytes");
  EXPECT_EQ(ParseError(valid.substr(0, 40), MeshFormat::kStl, "t.stl"),
            "t.stl: binary STL too short: 40 bytes, expected at least 84 (80-byte header and "
            "triangle count)");
  std::string nan = valid;
  const float quiet_nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&nan[84 + 50 * 3 + 12 + 4], &quiet_nan, 4);  // triangle 3, vertex 0, y
  EXPECT_EQ(ParseError(nan, MeshFormat::kStl, "t.stl"),
            "t.stl: non-finite coordinate (NaN or infinity) in triangle 3 of the binary STL");
  // A header with a zero count is a valid file with no triangles: an empty mesh.
  std::string empty = valid.substr(0, 84);
  empty[80] = 0;
  EXPECT_EQ(ParseError(empty, MeshFormat::kStl, "t.stl"), "t.stl: empty mesh: no triangles (0 vertices)");
}

TEST(MeshIoTest, MalformedAsciiStl) {
  const std::string head = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n";
  EXPECT_EQ(ParseError(head + "vertex 1 nan 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n",
                       MeshFormat::kStl, "a.stl"),
            "a.stl:5: non-finite coordinate 'nan' (NaN or infinity)");
  EXPECT_EQ(ParseError(head + "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n", MeshFormat::kStl,
                       "a.stl"),
            "a.stl:8: file ends early: expected 'facet' or 'endsolid'");
  EXPECT_EQ(ParseError(head + "vertex 1 0x 0\n", MeshFormat::kStl, "a.stl"),
            "a.stl:5: expected a number, got '0x'");
  EXPECT_EQ(ParseError(head + "vertex 1 0 0\nendloop\nendfacet\nendsolid\n", MeshFormat::kStl,
                       "a.stl"),
            "a.stl:6: facet has 2 vertices, expected at least 3");
  EXPECT_EQ(ParseError(head + "vertex 1e999 0 0\n", MeshFormat::kStl, "a.stl"),
            "a.stl:5: coordinate '1e999' is out of the range of a double");
}

TEST(MeshIoTest, MalformedObj) {
  EXPECT_EQ(ParseError("v 0 0 0\nv 1 abc 0\n", MeshFormat::kObj, "m.obj"),
            "m.obj:2: expected a number, got 'abc'");
  EXPECT_EQ(ParseError("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 9\n", MeshFormat::kObj, "m.obj"),
            "m.obj:5: vertex index 9 out of range (the file has 4 vertices)");
  EXPECT_EQ(ParseError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", MeshFormat::kObj, "m.obj"),
            "m.obj:4: vertex index 0 in face (OBJ indices start at 1)");
  EXPECT_EQ(ParseError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", MeshFormat::kObj, "m.obj"),
            "m.obj:4: relative vertex index -4 points before the first vertex (3 vertices so far)");
  EXPECT_EQ(ParseError("v 0 0 0\nv 1 0 0\nf 1 2\n", MeshFormat::kObj, "m.obj"),
            "m.obj:3: face has 2 vertices, expected at least 3");
  EXPECT_EQ(ParseError("v 0 0 0\nv 1 0 0\nv 0 1 0\n", MeshFormat::kObj, "m.obj"),
            "m.obj: empty mesh: no triangles (3 vertices)");
  // Collinear and repeated vertices: every triangle has zero area.
  EXPECT_EQ(ParseError("v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\nf 1 1 2\n", MeshFormat::kObj, "m.obj"),
            "m.obj: degenerate mesh: all 2 triangles have zero area");
  EXPECT_EQ(ParseError("v 0 0 inf\n", MeshFormat::kObj, "m.obj"),
            "m.obj:1: non-finite coordinate 'inf' (NaN or infinity)");
}

TEST(MeshIoTest, MalformedPly) {
  EXPECT_EQ(ParseError("ply\nformat ascii 1.0\nelement vertex -4\n", MeshFormat::kPly, "p.ply"),
            "p.ply:3: negative element count -4");
  EXPECT_EQ(ParseError("plx\n", MeshFormat::kPly, "p.ply"),
            "p.ply:1: not a PLY file: the first line must be 'ply'");
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  EXPECT_EQ(ParseError(header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", MeshFormat::kPly, "p.ply"),
            "p.ply:13: vertex index 3 out of range (the mesh has 3 vertices)");
  EXPECT_EQ(ParseError(header + "0 0 0\n1 0 0\n0 1 0\n", MeshFormat::kPly, "p.ply"),
            "p.ply:12: file ends early: expected list count");
  EXPECT_EQ(ParseError("ply\nformat binary_middle_endian 1.0\n", MeshFormat::kPly, "p.ply"),
            "p.ply:2: unknown PLY format 'binary_middle_endian' (expected ascii, "
            "binary_little_endian or binary_big_endian)");
  EXPECT_EQ(ParseError("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float "
                       "y\nproperty float z\nend_header\n0 0 0\n",
                       MeshFormat::kPly, "p.ply"),
            "p.ply:7: PLY file has no 'face' element (a point cloud is not a mesh)");
  const std::string binary = PlyBinary(Icosphere(0, 1));
  EXPECT_EQ(ParseError(binary.substr(0, binary.size() - 20), MeshFormat::kPly, "p.ply"),
            "p.ply: binary PLY data ends early in element 'face' 18 of 20");
}

TEST(MeshIoTest, MalformedVtk) {
  const std::string head = "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n";
  EXPECT_EQ(ParseError(head + "POLYGONS 1 4\n3 0 1 2\n", MeshFormat::kVtk, "v.vtk"),
            "v.vtk:5: missing POINTS section before POLYGONS");
  EXPECT_EQ(ParseError(head, MeshFormat::kVtk, "v.vtk"), "v.vtk: missing POINTS section");
  EXPECT_EQ(ParseError(head + "POINTS -3 float\n", MeshFormat::kVtk, "v.vtk"),
            "v.vtk:5: negative point count -3");
  EXPECT_EQ(ParseError(head + "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1\n7\n",
                       MeshFormat::kVtk, "v.vtk"),
            "v.vtk:9: vertex index 7 out of range (the mesh has 3 vertices)");
  EXPECT_EQ(ParseError(head + "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 5\n3 0 1 2\n",
                       MeshFormat::kVtk, "v.vtk"),
            "v.vtk:7: POLYGONS declares size 5 but its 1 cells hold 4 integers");
  EXPECT_EQ(ParseError(head + "POINTS 3 float\n0 0 0 1 0 0 0 one 0\n", MeshFormat::kVtk, "v.vtk"),
            "v.vtk:6: expected a number, got 'one'");
  EXPECT_EQ(ParseError("# vtk DataFile Version 3.0\nx\nBINARY\nDATASET POLYDATA\n", MeshFormat::kVtk,
                       "v.vtk"),
            "v.vtk:3: binary legacy VTK is not supported (save as ASCII or as .vtp)");
  EXPECT_EQ(ParseError("# vtk DataFile Version 3.0\nx\nASCII\nDATASET STRUCTURED_POINTS\n",
                       MeshFormat::kVtk, "v.vtk"),
            "v.vtk:4: only DATASET POLYDATA is supported, got 'STRUCTURED_POINTS'");
}

TEST(MeshIoTest, MalformedVtp) {
  const TriangleMesh tet = Icosphere(0, 1);
  std::string text = Vtp(tet);
  std::string base64 = text;
  base64.replace(base64.find("<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\""),
                 std::strlen("<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\""),
                 "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\"");
  EXPECT_EQ(ParseError(base64, MeshFormat::kVtp, "b.vtp"),
            "b.vtp:22: DataArray format=\"binary\" is not supported (only format=\"ascii\"; "
            "re-save the .vtp without binary or appended data)");
  std::string count = text;
  count.replace(count.find("NumberOfPoints=\"12\""), 19, "NumberOfPoints=\"13\"");
  EXPECT_EQ(ParseError(count, MeshFormat::kVtp, "b.vtp"),
            "b.vtp:4: <Piece> NumberOfPoints=\"13\" but <Points> holds 36 numbers (expected 39)");
  // Lines: 22 <DataArray> of the points, 23–34 the 12 points, 35 </DataArray>, 36 </Points>.
  EXPECT_EQ(ParseError(text.substr(0, text.find("</Points>")), MeshFormat::kVtp, "b.vtp"),
            "b.vtp:35: file ends inside <Points>");
  EXPECT_EQ(ParseError("<VTKFile type=\"UnstructuredGrid\">\n</VTKFile>\n", MeshFormat::kVtp, "b.vtp"),
            "b.vtp:1: VTKFile type=\"UnstructuredGrid\" is not PolyData");
}

TEST(MeshIoTest, MissingFileAndUnknownExtension) {
  const TempDir dir;
  const fs::path missing = dir.path() / "nope.stl";
  const Expected<TriangleMesh> mesh = ReadMesh(missing);
  ASSERT_FALSE(mesh.ok());
  EXPECT_EQ(mesh.error().ToString(), missing.string() + ": file not found");
  const Expected<TriangleMesh> other = ReadMesh("bones/talus.xyz");
  ASSERT_FALSE(other.ok());
  EXPECT_EQ(other.error().ToString(),
            "bones/talus.xyz: unknown mesh extension '.xyz' (expected .stl, .obj, .ply, .vtk or .vtp)");
  const Expected<TriangleMesh> empty = ReadMesh(dir.Write("empty.obj", ""));
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().message, "empty file");
}

// ---- Robustness: random truncations and byte flips never crash, and every mesh that does load is
// valid (finite coordinates, indices in range, at least one triangle of non-zero area).

TEST(MeshIoTest, FuzzedFilesNeverCrash) {
  const TriangleMesh sphere = Icosphere(1, 5.0);
  std::mt19937_64 rng(20240611);
  int loaded = 0, rejected = 0;
  for (const Encoded& encoded : AllEncodings(sphere)) {
    const MeshFormat format = MeshFormatFromPath(encoded.name).value();
    for (int trial = 0; trial < 300; ++trial) {
      std::string bytes = encoded.bytes;
      const int kind = static_cast<int>(rng() % 3);
      if (kind != 1) bytes.resize(rng() % (bytes.size() + 1));  // truncate
      if (kind != 0 && !bytes.empty()) {                        // flip 1..8 bytes
        const int flips = 1 + static_cast<int>(rng() % 8);
        for (int f = 0; f < flips; ++f) bytes[rng() % bytes.size()] = static_cast<char>(rng() & 0xff);
      }
      const Expected<TriangleMesh> mesh = ParseMesh(bytes, format, encoded.name);
      if (!mesh.ok()) {
        ++rejected;
        const std::string message = mesh.error().ToString();
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
        EXPECT_EQ(message.rfind(encoded.name, 0), 0u) << message;
        continue;
      }
      ++loaded;
      ASSERT_FALSE(mesh->triangles.empty());
      for (const auto& p : mesh->vertices) ASSERT_TRUE(p.allFinite());
      for (const auto& t : mesh->triangles)
        for (int32_t v : t) ASSERT_TRUE(v >= 0 && static_cast<size_t>(v) < mesh->vertices.size());
    }
  }
  // Both outcomes happen (a flipped digit still parses; a truncation mostly does not).
  EXPECT_GT(loaded, 0);
  EXPECT_GT(rejected, 0);
}

// Found by fuzz_mesh_ply: a header with a second `element vertex` (after the faces) was read, and
// the faces' indices, checked against one vertex count, reached an internal check (abort).
TEST(MeshIoTest, PlyWithASecondVertexOrFaceElementIsAnErrorFoundByFuzzing) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\n";
  EXPECT_EQ(ParseError(head + "element vertex 4\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", MeshFormat::kPly, "p.ply"),
            "p.ply:9: a second 'element vertex' (the first is on line 3)");
  EXPECT_EQ(ParseError(head + "element face 1\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", MeshFormat::kPly, "p.ply"),
            "p.ply:9: a second 'element face' (the first is on line 7)");
  // Other repeated elements are still skipped as before.
  const Expected<TriangleMesh> ok = ParseMesh(
      head + "element edge 1\nproperty int a\nelement edge 1\nproperty int a\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n5\n6\n",
      MeshFormat::kPly, "p.ply");
  ASSERT_TRUE(ok.ok()) << ok.error().ToString();
  EXPECT_EQ(ok->triangles.size(), 1u);
}

}  // namespace
}  // namespace jointsynth
