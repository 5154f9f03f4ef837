// VTK XML PolyData and PVD writers. See vtk_export.h.
#include "sim/run/vtk_export.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include <zlib.h>

#include "voxel/support/xml_escape.h"
#include "voxel/support/atomic_file.h"
#include "voxel/support/format.h"

namespace jointsynth {
namespace {

static_assert(std::endian::native == std::endian::little, "the binary .vtp writer assumes a little-endian host");

// vtkZLibDataCompressor's block size (vtkXMLWriter's default): readers allocate one block at a time.
constexpr uint64_t kZlibBlockBytes = 32768;
// zlib's level: 1, its fastest. On the real Norm_01 bones (25 steps, 22 MB in all) level 6 made the
// files 1.5% smaller and the export about 0.5 s (10%) slower.
constexpr int kZlibLevel = 1;

// Shortest round-trip text (voxel/support/format.h).
void AppendNumber(std::string& out, double v) { out += FormatDouble(v); }
void AppendNumber(std::string& out, float v) { out += FormatFloat(v); }
void AppendNumber(std::string& out, int64_t v) { out += std::to_string(v); }
void AppendNumber(std::string& out, int32_t v) { out += std::to_string(v); }

template <class T>
constexpr const char* VtkType() {
  if constexpr (std::is_same_v<T, float>) return "Float32";
  else if constexpr (std::is_same_v<T, double>) return "Float64";
  else if constexpr (std::is_same_v<T, int32_t>) return "Int32";
  else if constexpr (std::is_same_v<T, int64_t>) return "Int64";
  else return "String";  // bytes: every string followed by its NUL
}

void AppendUInt64(std::string& out, uint64_t v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }

// One array's bytes in the appended section: raw (a UInt64 byte count, then the bytes) or zlib
// blocks (vtk_export.h's header, then the compressed blocks).
void AppendBlock(std::string& appended, std::string_view bytes, bool compress) {
  if (!compress) {
    AppendUInt64(appended, bytes.size());
    appended.append(bytes);
    return;
  }
  const uint64_t blocks = (bytes.size() + kZlibBlockBytes - 1) / kZlibBlockBytes;
  const size_t header_at = appended.size();
  AppendUInt64(appended, blocks);
  AppendUInt64(appended, kZlibBlockBytes);
  AppendUInt64(appended, bytes.size() % kZlibBlockBytes);
  for (uint64_t b = 0; b < blocks; ++b) AppendUInt64(appended, 0);  // filled in below
  std::vector<Bytef> buffer(compressBound(kZlibBlockBytes));
  for (uint64_t b = 0; b < blocks; ++b) {
    const size_t begin = b * kZlibBlockBytes;
    const size_t size = std::min<size_t>(kZlibBlockBytes, bytes.size() - begin);
    uLongf out_size = static_cast<uLongf>(buffer.size());
    const int rc = compress2(buffer.data(), &out_size, reinterpret_cast<const Bytef*>(bytes.data() + begin),
                             static_cast<uLong>(size), kZlibLevel);
    JOINTSYNTH_DEMAND(rc == Z_OK);  // the buffer is compressBound's size: only memory can fail
    const uint64_t compressed = out_size;
    std::memcpy(&appended[header_at + 8 * (3 + b)], &compressed, sizeof compressed);
    appended.append(reinterpret_cast<const char*>(buffer.data()), out_size);
  }
}

// The XML text and the appended bytes of one file.
class VtpBuilder {
 public:
  explicit VtpBuilder(VtpEncoding encoding) : encoding_(encoding) {}

  // A DataArray (or, for text, an Array) of `values`; `tuples` > 0 adds NumberOfTuples (field data).
  template <class T>
  void Array(const char* name, int components, std::span<const T> values, const char* indent, size_t tuples = 0) {
    out_ += indent;
    out_ += std::is_same_v<T, char> ? "<Array" : "<DataArray";
    out_ += " type=\"";
    out_ += VtkType<T>();
    out_ += "\" Name=\"" + XmlEscape(name) + "\"";
    if (components > 1) out_ += " NumberOfComponents=\"" + std::to_string(components) + "\"";
    if (tuples > 0) out_ += " NumberOfTuples=\"" + std::to_string(tuples) + "\"";
    if (encoding_ == VtpEncoding::kAscii) {
      out_ += " format=\"ascii\">\n";
      out_ += indent;
      size_t col = 0;
      for (const T v : values) {
        if constexpr (std::is_same_v<T, char>) AppendNumber(out_, static_cast<int32_t>(static_cast<unsigned char>(v)));
        else AppendNumber(out_, v);
        out_ += (++col % 12 == 0) ? "\n" : " ";
      }
      out_ += "\n";
      out_ += indent;
      out_ += std::is_same_v<T, char> ? "</Array>\n" : "</DataArray>\n";
    } else {
      out_ += " format=\"appended\" offset=\"" + std::to_string(appended_.size()) + "\"/>\n";
      AppendBlock(appended_,
                  std::string_view(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T)),
                  encoding_ == VtpEncoding::kZlibAppended);
    }
  }

  std::string& text() { return out_; }

  std::string Finish() {
    if (encoding_ != VtpEncoding::kAscii) {
      out_ += "  <AppendedData encoding=\"raw\">\n   _";
      out_ += appended_;
      out_ += "\n  </AppendedData>\n";
    }
    out_ += "</VTKFile>\n";
    return std::move(out_);
  }

 private:
  VtpEncoding encoding_;
  std::string out_, appended_;
};

// Area-weighted vertex normals in the mesh's frame, unit (zero where no face of non-zero area meets).
std::vector<Eigen::Vector3d> VertexNormals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> n(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const std::array<int32_t, 3>& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    // (b − a) × (c − a): outward for a CCW-from-outside triangle, its length twice the area.
    const Eigen::Vector3d face = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
    for (int32_t v : t) n[v] += face;
  }
  for (Eigen::Vector3d& v : n) {
    const double length = v.norm();
    v = length > 0 ? Eigen::Vector3d(v / length) : Eigen::Vector3d::Zero();
  }
  return n;
}

template <class Index>
void AppendPolys(VtpBuilder& b, const TriangleMesh& mesh) {
  const size_t nf = mesh.triangles.size();
  std::vector<Index> connectivity(3 * nf), offsets(nf);
  for (size_t t = 0; t < nf; ++t) {
    for (int c = 0; c < 3; ++c) connectivity[3 * t + c] = static_cast<Index>(mesh.triangles[t][c]);
    offsets[t] = static_cast<Index>(3 * (t + 1));
  }
  b.Array<Index>("connectivity", 1, connectivity, "        ");
  b.Array<Index>("offsets", 1, offsets, "        ");
}

std::optional<Error> CheckSurface(const std::filesystem::path& path, const VtpSurface& surface,
                                  std::span<const float> contact) {
  const TriangleMesh& mesh = *surface.mesh_B;
  const size_t nv = mesh.vertices.size(), nf = mesh.triangles.size();
  if (!contact.empty() && contact.size() != nv)
    return Error{path.string(), 0, "contact", "expected " + std::to_string(nv) + " values (one per vertex), got " +
                                                  std::to_string(contact.size())};
  if (!surface.depth.empty() && (surface.depth.size() != nv || surface.depth_name.empty() ||
                                 surface.depth_name == "contact" || surface.depth_name == "Normals"))
    return Error{path.string(), 0, "depth", "expected " + std::to_string(nv) + " values (one per vertex), got " +
                                                std::to_string(surface.depth.size()) + ", named '" +
                                                surface.depth_name + "' (neither empty, contact nor Normals)"};
  if (!surface.contact_cells.empty() && surface.contact_cells.size() != nf)
    return Error{path.string(), 0, "contact_cells", "expected " + std::to_string(nf) +
                                                        " values (one per triangle), got " +
                                                        std::to_string(surface.contact_cells.size())};
  for (size_t t = 0; t < nf; ++t)
    for (int32_t i : mesh.triangles[t])
      if (i < 0 || static_cast<size_t>(i) >= nv)
        return Error{path.string(), 0, "triangles", "triangle " + std::to_string(t) + " has vertex index " +
                                                        std::to_string(i) + ", expected 0.." + std::to_string(nv) +
                                                        " (exclusive)"};
  std::set<std::string_view> names;
  for (const VtpField& f : surface.fields)
    if (f.name.empty() || !names.insert(f.name).second)
      return Error{path.string(), 0, "fields", f.name.empty() ? "a field without a name"
                                                              : "the field name '" + f.name + "' appears twice"};
  return std::nullopt;
}

void AppendFieldData(VtpBuilder& b, std::span<const VtpField> fields) {
  if (fields.empty()) return;
  b.text() += "    <FieldData>\n";
  for (const VtpField& f : fields) {
    const char* indent = "      ";
    if (const double* d = std::get_if<double>(&f.value)) b.Array<double>(f.name.c_str(), 1, std::span(d, 1), indent, 1);
    else if (const int64_t* n = std::get_if<int64_t>(&f.value)) b.Array<int64_t>(f.name.c_str(), 1, std::span(n, 1), indent, 1);
    else {
      const std::string& s = std::get<std::string>(f.value);
      b.Array<char>(f.name.c_str(), 1, std::span(s.c_str(), s.size() + 1), indent, 1);  // with its NUL
    }
  }
  b.text() += "    </FieldData>\n";
}

}  // namespace

Expected<VtpResult> WriteVtp(const std::filesystem::path& path, const VtpSurface& surface, VtpEncoding encoding) {
  JOINTSYNTH_DEMAND(surface.mesh_B != nullptr);
  const TriangleMesh& mesh = *surface.mesh_B;
  const size_t nv = mesh.vertices.size(), nf = mesh.triangles.size();
  std::span<const float> contact = surface.contact;
  if (contact.empty() && mesh.vertex_scalar.size() == nv) contact = mesh.vertex_scalar;
  if (std::optional<Error> bad = CheckSurface(path, surface, contact)) return *bad;

  std::vector<float> points(3 * nv), normals;
  for (size_t i = 0; i < nv; ++i) {
    const Eigen::Vector3d p = surface.X_WB * mesh.vertices[i];
    for (int k = 0; k < 3; ++k) points[3 * i + k] = static_cast<float>(p[k]);
  }
  if (surface.normals) {
    const std::vector<Eigen::Vector3d> n_B = VertexNormals(mesh);
    normals.resize(3 * nv);
    for (size_t i = 0; i < nv; ++i) {
      const Eigen::Vector3d n = surface.X_WB.linear() * n_B[i];
      for (int k = 0; k < 3; ++k) normals[3 * i + k] = static_cast<float>(n[k]);
    }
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

  VtpBuilder b(encoding);
  std::string& out = b.text();
  out.reserve(encoding == VtpEncoding::kAscii ? 64 * nv + 32 * nf + 1024 : 24 * nv + 16 * nf + 4096);
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"";
  if (encoding == VtpEncoding::kZlibAppended) out += " compressor=\"vtkZLibDataCompressor\"";
  out += ">\n";
  out += "  <PolyData>\n";
  AppendFieldData(b, surface.fields);
  out += "    <Piece NumberOfPoints=\"" + std::to_string(nv) + "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
         "NumberOfStrips=\"0\" NumberOfPolys=\"" + std::to_string(nf) + "\">\n";
  out += surface.normals ? "      <PointData Scalars=\"contact\" Normals=\"Normals\">\n"
                         : "      <PointData Scalars=\"contact\">\n";
  b.Array<float>("contact", 1, scalar, "        ");
  if (surface.normals) b.Array<float>("Normals", 3, normals, "        ");
  if (!surface.depth.empty()) b.Array<float>(surface.depth_name.c_str(), 1, surface.depth, "        ");
  out += "      </PointData>\n";
  if (!surface.contact_cells.empty()) {
    out += "      <CellData Scalars=\"contact\">\n";
    b.Array<float>("contact", 1, surface.contact_cells, "        ");
    out += "      </CellData>\n";
  }
  out += "      <Points>\n";
  b.Array<float>("Points", 3, points, "        ");
  out += "      </Points>\n";
  out += "      <Polys>\n";
  constexpr size_t kInt32Max = std::numeric_limits<int32_t>::max();
  if (nv <= kInt32Max && 3 * nf <= kInt32Max) AppendPolys<int32_t>(b, mesh);
  else AppendPolys<int64_t>(b, mesh);
  out += "      </Polys>\n";
  out += "    </Piece>\n";
  out += "  </PolyData>\n";
  const std::string text = b.Finish();
  Expected<bool> written = WriteFileAtomic(path, text);
  if (!written) return written.error();
  result.bytes = static_cast<int64_t>(text.size());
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
