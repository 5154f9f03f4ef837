// VTK XML PolyData and PVD writers. See vtk_export.h.
#include "sim/run/vtk_export.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "voxel/support/xml_escape.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/format.h"

namespace jointsynth {
namespace {

static_assert(std::endian::native == std::endian::little, "the binary .vtp writer assumes a little-endian host");

// Shortest round-trip text (voxel/support/format.h).
void AppendNumber(std::string& out, double v) { out += FormatDouble(v); }
void AppendNumber(std::string& out, float v) { out += FormatFloat(v); }
void AppendNumber(std::string& out, int64_t v) { out += std::to_string(v); }

template <class T>
void AppendBlock(std::string& appended, const std::vector<T>& values) {
  const uint64_t bytes = values.size() * sizeof(T);
  appended.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
  appended.append(reinterpret_cast<const char*>(values.data()), bytes);
}

}  // namespace

Expected<VtpResult> WriteVtp(const std::filesystem::path& path, const VtpSurface& surface, VtpEncoding encoding) {
  JOINTSYNTH_DEMAND(surface.mesh_B != nullptr);
  const TriangleMesh& mesh = *surface.mesh_B;
  const size_t nv = mesh.vertices.size(), nf = mesh.triangles.size();
  std::span<const float> contact = surface.contact;
  if (contact.empty() && mesh.vertex_scalar.size() == nv) contact = mesh.vertex_scalar;
  if (!contact.empty() && contact.size() != nv)
    return Error{path.string(), 0, "contact", "expected " + std::to_string(nv) + " values (one per vertex), got " +
                                                  std::to_string(contact.size())};
  for (size_t t = 0; t < nf; ++t)
    for (int32_t i : mesh.triangles[t])
      if (i < 0 || static_cast<size_t>(i) >= nv)
        return Error{path.string(), 0, "triangles", "triangle " + std::to_string(t) + " has vertex index " +
                                                        std::to_string(i) + ", expected 0.." + std::to_string(nv) +
                                                        " (exclusive)"};
  std::vector<double> points(3 * nv);
  for (size_t i = 0; i < nv; ++i) {
    const Eigen::Vector3d p = surface.X_WB * mesh.vertices[i];
    for (int k = 0; k < 3; ++k) points[3 * i + k] = p[k];
  }
  std::vector<float> scalar(nv, 0.0f);
  VtpResult result;
  result.path = path;
  result.points = static_cast<int64_t>(nv);
  result.cells = static_cast<int64_t>(nf);
  for (size_t i = 0; i < contact.size(); ++i) {
    scalar[i] = contact[i];
    result.contact_nonzero += contact[i] != 0.0f;
  }
  std::vector<int64_t> connectivity(3 * nf), offsets(nf);
  for (size_t t = 0; t < nf; ++t) {
    for (int c = 0; c < 3; ++c) connectivity[3 * t + c] = mesh.triangles[t][c];
    offsets[t] = static_cast<int64_t>(3 * (t + 1));
  }

  const bool ascii = encoding == VtpEncoding::kAscii;
  std::string out;
  out.reserve(ascii ? 64 * nv + 32 * nf + 1024 : 1024);
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  out += "  <PolyData>\n";
  out += "    <Piece NumberOfPoints=\"" + std::to_string(nv) + "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
         "NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(nf) + "\">\n";
  std::string appended;
  const auto data_array = [&](const char* type, const char* name, int components, const auto& values,
                              const char* indent) {
    out += indent;
    out += "<DataArray type=\"";
    out += type;
    out += "\" Name=\"";
    out += name;
    out += "\"";
    if (components > 1) out += " NumberOfComponents=\"" + std::to_string(components) + "\"";
    if (ascii) {
      out += " format=\"ascii\">\n";
      out += indent;
      size_t col = 0;
      for (const auto v : values) {
        AppendNumber(out, v);
        out += (++col % 12 == 0) ? "\n" : " ";
      }
      out += "\n";
      out += indent;
      out += "</DataArray>\n";
    } else {
      out += " format=\"appended\" offset=\"" + std::to_string(appended.size()) + "\"/>\n";
      AppendBlock(appended, values);
    }
  };
  out += "      <PointData Scalars=\"contact\">\n";
  data_array("Float32", "contact", 1, scalar, "        ");
  out += "      </PointData>\n";
  out += "      <Points>\n";
  data_array("Float64", "Points", 3, points, "        ");
  out += "      </Points>\n";
  out += "      <Polys>\n";
  data_array("Int64", "connectivity", 1, connectivity, "        ");
  data_array("Int64", "offsets", 1, offsets, "        ");
  out += "      </Polys>\n";
  out += "    </Piece>\n";
  out += "  </PolyData>\n";
  if (!ascii) {
    out += "  <AppendedData encoding=\"raw\">\n   _";
    out += appended;
    out += "\n  </AppendedData>\n";
  }
  out += "</VTKFile>\n";
  Expected<bool> written = WriteFileAtomic(path, out);
  if (!written) return written.error();
  result.bytes = static_cast<int64_t>(out.size());
  return result;
}

Expected<std::filesystem::path> WritePvd(const std::filesystem::path& path, std::span<const PvdDataSet> datasets) {
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <Collection>\n";
  for (const PvdDataSet& d : datasets) {
    out += "    <DataSet timestep=\"";
    AppendNumber(out, d.timestep);
    out += "\" group=\"\" part=\"" + std::to_string(d.part) + "\"";
    if (!d.name.empty()) out += " name=\"" + XmlEscape(d.name) + "\"";
    out += " file=\"" + XmlEscape(d.file) + "\"/>\n";
  }
  out += "  </Collection>\n";
  out += "</VTKFile>\n";
  Expected<bool> written = WriteFileAtomic(path, out);
  if (!written) return written.error();
  return path;
}

}  // namespace jointsynth
