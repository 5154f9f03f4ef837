// One mesh reader (voxel/geometry/mesh_io.h), chosen at build time by JOINTSYNTH_FUZZ_MESH_FORMAT
// (kStl covers binary and ASCII STL). On success the mesh must keep mesh_io.h's promises: at least
// one triangle, every index in range, every coordinate finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_check.h"
#include "voxel/geometry/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const jointsynth::Expected<jointsynth::TriangleMesh> mesh =
      jointsynth::ParseMesh(bytes, jointsynth::MeshFormat::JOINTSYNTH_FUZZ_MESH_FORMAT, "fuzz");
  if (!mesh.ok()) {
    JOINTSYNTH_FUZZ_CHECK(!mesh.error().ToString().empty(), "an error has a message");
    return 0;
  }
  JOINTSYNTH_FUZZ_CHECK(!mesh->triangles.empty(), "a mesh has triangles");
  const int64_t n = static_cast<int64_t>(mesh->vertices.size());
  for (const auto& t : mesh->triangles)
    for (int32_t i : t) JOINTSYNTH_FUZZ_CHECK(i >= 0 && i < n, "a triangle's index is in range");
  for (const auto& v : mesh->vertices) JOINTSYNTH_FUZZ_CHECK(v.allFinite(), "a coordinate is finite");
  JOINTSYNTH_FUZZ_CHECK(mesh->vertex_scalar.empty() || mesh->vertex_scalar.size() == mesh->vertices.size(),
                        "vertex scalars are absent or one per vertex");
  return 0;
}
