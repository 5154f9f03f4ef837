#include "voxel/geometry/surface_io.h"

#include <bit>

#include <Eigen/Geometry>

#include "voxel/support/atomic_file.h"
#include "voxel/base/demand.h"

namespace jointsynth {
namespace {

void PutU32(std::string& out, uint32_t v) {
  for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}
void PutU16(std::string& out, uint16_t v) {
  out.push_back(static_cast<char>(v & 0xff));
  out.push_back(static_cast<char>(v >> 8));
}
void PutF32(std::string& out, double v) { PutU32(out, std::bit_cast<uint32_t>(static_cast<float>(v))); }
void PutVec(std::string& out, const Eigen::Vector3d& p) {
  PutF32(out, p.x());
  PutF32(out, p.y());
  PutF32(out, p.z());
}

void DemandValidIndices(const TriangleMesh& mesh) {
  const int64_t n = static_cast<int64_t>(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    for (int32_t v : t) JOINTSYNTH_DEMAND(v >= 0 && v < n);
}

// The whole file is built in memory, then written through voxel/support/atomic_file.h (temp + rename).
Expected<SurfaceWriteInfo> Commit(const std::string& path, const std::string& bytes, int64_t triangles) {
  Expected<bool> written = WriteFileAtomic(path, bytes);
  if (!written) return written.error();
  return SurfaceWriteInfo{path, static_cast<int64_t>(bytes.size()), triangles};
}

}  // namespace

Expected<SurfaceWriteInfo> WriteStl(const std::string& path, const TriangleMesh& mesh) {
  DemandValidIndices(mesh);
  JOINTSYNTH_DEMAND(mesh.triangles.size() <= 0xffffffffu);
  std::string out;
  out.reserve(84 + 50 * mesh.triangles.size());
  std::string header = "jointsynth binary STL";
  header.resize(80, ' ');
  out += header;
  PutU32(out, static_cast<uint32_t>(mesh.triangles.size()));
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    n = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
    PutVec(out, n);
    PutVec(out, a);
    PutVec(out, b);
    PutVec(out, c);
    PutU16(out, 0);
  }
  return Commit(path, out, static_cast<int64_t>(mesh.triangles.size()));
}

Expected<SurfaceWriteInfo> WritePly(const std::string& path, const TriangleMesh& mesh,
                                    const PlyOptions& options) {
  DemandValidIndices(mesh);
  const bool scalar = !mesh.vertex_scalar.empty();
  JOINTSYNTH_DEMAND(!scalar || mesh.vertex_scalar.size() == mesh.vertices.size());
  JOINTSYNTH_DEMAND(!options.scalar_name.empty() &&
                    options.scalar_name.find_first_of(" \t\r\n") == std::string::npos);
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment jointsynth\n";
  out += "element vertex " + std::to_string(mesh.vertices.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  const bool colours = scalar && options.colours;
  if (colours) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (scalar) out += "property float " + options.scalar_name + "\n";
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + (scalar ? 19 : 12) * mesh.vertices.size() + 13 * mesh.triangles.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    PutVec(out, mesh.vertices[v]);
    if (colours) {
      const std::array<uint8_t, 3>& rgb = mesh.vertex_scalar[v] >= 0.5f ? options.marked_rgb : options.base_rgb;
      out.append(reinterpret_cast<const char*>(rgb.data()), 3);
    }
    if (scalar) PutF32(out, mesh.vertex_scalar[v]);
  }
  for (const auto& t : mesh.triangles) {
    out.push_back(3);
    for (int32_t v : t) PutU32(out, static_cast<uint32_t>(v));
  }
  return Commit(path, out, static_cast<int64_t>(mesh.triangles.size()));
}

}  // namespace jointsynth
