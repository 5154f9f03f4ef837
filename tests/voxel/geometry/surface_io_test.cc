// Tests voxel/geometry/surface_io.h by reading the written bytes back with a parser written here from the
// STL and PLY format descriptions.
#include "voxel/geometry/surface_io.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("jointsynth_surface_io_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

float F32(const std::string& s, size_t at) {
  float f;
  std::memcpy(&f, s.data() + at, 4);  // the test machine is little-endian, as the files are
  return f;
}
uint32_t U32(const std::string& s, size_t at) {
  uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

// A unit right tetrahedron with outward faces.
TriangleMesh Tetrahedron() {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

TEST(SurfaceIo, StlRoundTrip) {
  const fs::path path = FreshDir("stl") / "tet.stl";
  const TriangleMesh mesh = Tetrahedron();
  const Expected<SurfaceWriteInfo> info = WriteStl(path.string(), mesh);
  ASSERT_TRUE(info.ok()) << info.error().ToString();
  const std::string s = ReadAll(path);
  ASSERT_EQ(s.size(), 84u + 50u * 4u);
  EXPECT_EQ(info->bytes, static_cast<int64_t>(s.size()));
  EXPECT_EQ(U32(s, 80), 4u);
  for (int t = 0; t < 4; ++t) {
    const size_t at = 84 + 50 * t;
    for (int q = 0; q < 3; ++q)
      for (int a = 0; a < 3; ++a)
        EXPECT_EQ(F32(s, at + 12 + 12 * q + 4 * a), static_cast<float>(mesh.vertices[mesh.triangles[t][q]][a]));
  }
  // The first face (0, 2, 1) lies in z = 0 and faces −z; the last faces (1, 1, 1)/√3.
  EXPECT_EQ(F32(s, 84 + 8), -1.0f);
  EXPECT_NEAR(F32(s, 84 + 150), 1 / std::sqrt(3.0), 1e-6);
  // Nothing left beside it.
  EXPECT_EQ(std::distance(fs::directory_iterator(path.parent_path()), fs::directory_iterator()), 1);
}

TEST(SurfaceIo, PlyRoundTripWithAndWithoutScalar) {
  const fs::path dir = FreshDir("ply");
  TriangleMesh mesh = Tetrahedron();
  for (bool scalar : {false, true}) {
    if (scalar) mesh.vertex_scalar = {0.0f, 1.0f, 0.25f, 1.0f};
    const fs::path path = dir / (scalar ? "with.ply" : "without.ply");
    const Expected<SurfaceWriteInfo> info = WritePly(path.string(), mesh);
    ASSERT_TRUE(info.ok()) << info.error().ToString();
    const std::string s = ReadAll(path);
    const size_t end = s.find("end_header\n");
    ASSERT_NE(end, std::string::npos);
    const std::string header = s.substr(0, end);
    EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
    EXPECT_NE(header.find("element vertex 4\n"), std::string::npos);
    EXPECT_NE(header.find("element face 4\n"), std::string::npos);
    // The scalar as RGB vertex colours (what VTK's reader and ParaView keep) and as MeshLab's `quality`.
    EXPECT_EQ(header.find("property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float quality\n") !=
                  std::string::npos,
              scalar);
    size_t at = end + std::strlen("end_header\n");
    const size_t stride = scalar ? 19 : 12;
    ASSERT_EQ(s.size(), at + stride * 4 + 13 * 4);
    const PlyOptions defaults;
    for (int v = 0; v < 4; ++v) {
      for (int a = 0; a < 3; ++a) EXPECT_EQ(F32(s, at + stride * v + 4 * a), mesh.vertices[v][a]);
      if (scalar) {
        const auto& rgb = mesh.vertex_scalar[v] >= 0.5f ? defaults.marked_rgb : defaults.base_rgb;
        for (int k = 0; k < 3; ++k) EXPECT_EQ(static_cast<uint8_t>(s[at + stride * v + 12 + k]), rgb[k]) << v;
        EXPECT_EQ(F32(s, at + stride * v + 15), mesh.vertex_scalar[v]);
      }
    }
    at += stride * 4;
    for (int t = 0; t < 4; ++t) {
      EXPECT_EQ(s[at + 13 * t], 3);
      for (int q = 0; q < 3; ++q) EXPECT_EQ(U32(s, at + 13 * t + 1 + 4 * q), static_cast<uint32_t>(mesh.triangles[t][q]));
    }
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);
}

TEST(SurfaceIo, ReplacesAnExistingFileWhole) {
  const fs::path path = FreshDir("replace") / "mesh.stl";
  { std::ofstream(path) << std::string(10000, 'x'); }
  ASSERT_TRUE(WriteStl(path.string(), Tetrahedron()).ok());
  EXPECT_EQ(fs::file_size(path), 84u + 50u * 4u);
}

TEST(SurfaceIo, UnwritableFileIsAnErrorNamingIt) {
  const fs::path path = FreshDir("error") / "no_such_dir" / "mesh.ply";
  for (int format = 0; format < 2; ++format) {
    const Expected<SurfaceWriteInfo> r =
        format == 0 ? WriteStl(path.string(), Tetrahedron()) : WritePly(path.string(), Tetrahedron());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().file, path.string());
    EXPECT_FALSE(r.error().message.empty());
    EXPECT_NE(r.error().ToString().find("mesh.ply"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(path.parent_path()));
}

}  // namespace
}  // namespace jointsynth
