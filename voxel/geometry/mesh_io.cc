#include "voxel/geometry/mesh_io.h"
#include "voxel/support/input_file.h"

#include <cctype>
#include <fstream>
#include <iterator>
#include <new>

#include "voxel/geometry/mesh_io_detail.h"

// One reader per format: mesh_io_stl.cc, mesh_io_obj.cc, mesh_io_ply.cc, mesh_io_vtk.cc, mesh_io_vtp.cc;
// their shared helpers in mesh_io_common.cc.

namespace jointsynth {

using namespace mesh_io_detail;

Expected<MeshFormat> MeshFormatFromPath(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".stl") return MeshFormat::kStl;
  if (ext == ".obj") return MeshFormat::kObj;
  if (ext == ".ply") return MeshFormat::kPly;
  if (ext == ".vtk") return MeshFormat::kVtk;
  if (ext == ".vtp") return MeshFormat::kVtp;
  return Error{file.string(), 0, "",
               "unknown mesh extension " + Quote(file.extension().string()) +
                   " (expected .stl, .obj, .ply, .vtk or .vtp)"};
}

Expected<TriangleMesh> ParseMesh(std::string_view bytes, MeshFormat format,
                                 const std::string& file_label) {
  try {
    TriangleMesh mesh;
    switch (format) {
      case MeshFormat::kStl: mesh = ParseStl(bytes, file_label); break;
      case MeshFormat::kObj: mesh = ParseObj(bytes, file_label); break;
      case MeshFormat::kPly: mesh = ParsePly(bytes, file_label); break;
      case MeshFormat::kVtk: mesh = ParseVtk(bytes, file_label); break;
      case MeshFormat::kVtp: mesh = ParseVtp(bytes, file_label); break;
    }
    ValidateMesh(mesh, file_label);
    return mesh;
  } catch (const InputError& e) {
    return e.error();
  } catch (const std::bad_alloc&) {
    return Error{file_label, 0, "", "out of memory while reading the mesh (corrupt counts?)"};
  }
}

Expected<TriangleMesh> ReadMesh(const std::filesystem::path& file) {
  const std::string label = file.string();
  const Expected<MeshFormat> format = MeshFormatFromPath(file);
  if (!format) return format.error();
  if (std::string problem = InputFileProblem(file, kMaxMeshFileBytes, "mesh file"); problem == "no such file")
    return Error{label, 0, "", "file not found"};
  Expected<std::string> read = ReadRegularFile(file, kMaxMeshFileBytes, "mesh file");
  if (!read) return read.error();
  const std::string& bytes = *read;
  if (bytes.empty()) return Error{label, 0, "", "empty file"};
  return ParseMesh(bytes, *format, label);
}

}  // namespace jointsynth
