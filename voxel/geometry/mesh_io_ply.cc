// The PLY reader of voxel/geometry/mesh_io.h (its format notes are there).
#include "voxel/geometry/mesh_io_detail.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

namespace jointsynth::mesh_io_detail {

namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> PlyTypeFromName(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::kInt8;
  if (name == "uchar" || name == "uint8") return PlyType::kUint8;
  if (name == "short" || name == "int16") return PlyType::kInt16;
  if (name == "ushort" || name == "uint16") return PlyType::kUint16;
  if (name == "int" || name == "int32") return PlyType::kInt32;
  if (name == "uint" || name == "uint32") return PlyType::kUint32;
  if (name == "float" || name == "float32") return PlyType::kFloat32;
  if (name == "double" || name == "float64") return PlyType::kFloat64;
  return std::nullopt;
}

int PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8: return 1;
    case PlyType::kInt16:
    case PlyType::kUint16: return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 0;
}

bool PlyTypeIsInteger(PlyType type) { return type != PlyType::kFloat32 && type != PlyType::kFloat64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  int64_t count = 0;
  std::vector<PlyProperty> properties;
  int line = 0;
};

// Reads binary PLY scalars with bounds checks.
class BinaryReader {
 public:
  BinaryReader(std::string_view bytes, size_t pos, bool big_endian, std::string file)
      : bytes_(bytes), pos_(pos), big_endian_(big_endian), file_(std::move(file)) {}
  double Read(PlyType type, const PlyElement& element, int64_t instance) {
    const int size = PlyTypeSize(type);
    if (pos_ + size > bytes_.size()) {
      Fail(file_, 0,
           "binary PLY data ends early in element '" + element.name + "' " +
               std::to_string(instance) + " of " + std::to_string(element.count));
    }
    unsigned char b[8];
    std::memcpy(b, bytes_.data() + pos_, size);
    pos_ += size;
    if (big_endian_) std::reverse(b, b + size);
    switch (type) {
      case PlyType::kInt8: return static_cast<int8_t>(b[0]);
      case PlyType::kUint8: return b[0];
      case PlyType::kInt16: return static_cast<int16_t>(b[0] | (b[1] << 8));
      case PlyType::kUint16: return static_cast<uint16_t>(b[0] | (b[1] << 8));
      case PlyType::kInt32: return static_cast<int32_t>(Le32(b));
      case PlyType::kUint32: return Le32(b);
      case PlyType::kFloat32: return std::bit_cast<float>(Le32(b));
      case PlyType::kFloat64: {
        uint64_t v = 0;
        for (int i = 7; i >= 0; --i) v = (v << 8) | b[i];
        return std::bit_cast<double>(v);
      }
    }
    return 0;
  }
  size_t pos() const { return pos_; }

 private:
  static uint32_t Le32(const unsigned char* b) {
    return static_cast<uint32_t>(b[0]) | (static_cast<uint32_t>(b[1]) << 8) |
           (static_cast<uint32_t>(b[2]) << 16) | (static_cast<uint32_t>(b[3]) << 24);
  }
  std::string_view bytes_;
  size_t pos_;
  bool big_endian_;
  std::string file_;
};

enum class PlyEncoding { kAscii, kLittle, kBig };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  size_t body_pos = 0;  // the first byte after the "end_header" line
  int last_line = 0;    // the "end_header" line's number
};

// Element and property indices of the geometry.
struct PlyGeometry {
  int vertex_element = -1, face_element = -1;
  int px = -1, py = -1, pz = -1, pface = -1;
};

// The header: lines up to "end_header" (Fail()s on anything malformed).
PlyHeader ReadPlyHeader(std::string_view bytes, const std::string& file) {
  PlyHeader h;
  std::optional<PlyEncoding> encoding;
  std::vector<PlyElement>& elements = h.elements;
  size_t& pos = h.body_pos;
  int& line = h.last_line;
  bool header_done = false;
  while (pos < bytes.size() && !header_done) {
    ++line;
    size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    const std::string_view row = bytes.substr(pos, end - pos);
    pos = std::min(end + 1, bytes.size());
    Tokens tokens(row, file, 0, line);
    if (line == 1) {
      if (tokens.AtEnd() || tokens.Next("'ply'") != "ply")
        Fail(file, 1, "not a PLY file: the first line must be 'ply'");
      continue;
    }
    if (tokens.AtEnd()) continue;
    const std::string_view keyword = tokens.Next("a header keyword");
    if (keyword == "format") {
      const std::string_view kind = tokens.Next("the PLY format");
      if (kind == "ascii") {
        encoding = PlyEncoding::kAscii;
      } else if (kind == "binary_little_endian") {
        encoding = PlyEncoding::kLittle;
      } else if (kind == "binary_big_endian") {
        encoding = PlyEncoding::kBig;
      } else {
        Fail(file, line,
             "unknown PLY format " + Quote(kind) +
                 " (expected ascii, binary_little_endian or binary_big_endian)");
      }
    } else if (keyword == "element") {
      PlyElement element;
      element.name = std::string(tokens.Next("an element name"));
      // A second `vertex` or `face` element (found by fuzz_mesh_ply) would be read into the same mesh
      // with the indices checked against the other one: refuse it.
      if (element.name == "vertex" || element.name == "face")
        for (const PlyElement& earlier : elements)
          if (earlier.name == element.name)
            Fail(file, line, "a second 'element " + element.name + "' (the first is on line " +
                                 std::to_string(earlier.line) + ")");
      element.count = tokens.NextCount("element count");
      element.line = line;
      elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (elements.empty()) Fail(file, line, "'property' before any 'element'");
      PlyProperty property;
      std::string_view type_name = tokens.Next("a property type");
      if (type_name == "list") {
        property.is_list = true;
        const std::string_view count_name = tokens.Next("a list count type");
        const auto count_type = PlyTypeFromName(count_name);
        if (!count_type || !PlyTypeIsInteger(*count_type))
          Fail(file, line, "list count type " + Quote(count_name) + " is not an integer type");
        property.count_type = *count_type;
        type_name = tokens.Next("a list item type");
      }
      const auto type = PlyTypeFromName(type_name);
      if (!type) Fail(file, line, "unknown PLY property type " + Quote(type_name));
      property.type = *type;
      property.name = std::string(tokens.Next("a property name"));
      elements.back().properties.push_back(std::move(property));
    } else if (keyword == "end_header") {
      header_done = true;
    } else if (keyword == "comment" || keyword == "obj_info") {
      // free text
    } else {
      Fail(file, line, "unknown PLY header keyword " + Quote(keyword));
    }
  }
  if (!header_done) Fail(file, line, "PLY header has no 'end_header'");
  if (!encoding) Fail(file, line, "PLY header has no 'format' line");
  h.encoding = *encoding;
  return h;
}

// Which element holds the vertices (and which properties x, y, z) and which the faces.
PlyGeometry LocatePlyGeometry(const std::vector<PlyElement>& elements, const std::string& file, int line) {
  PlyGeometry g;
  int& vertex_element = g.vertex_element;
  int& face_element = g.face_element;
  int& px = g.px;
  int& py = g.py;
  int& pz = g.pz;
  int& pface = g.pface;
  for (size_t e = 0; e < elements.size(); ++e) {
    const PlyElement& element = elements[e];
    if (element.name == "vertex") {
      vertex_element = static_cast<int>(e);
      for (size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        const int index = static_cast<int>(p);
        if (property.is_list) continue;
        if (property.name == "x") px = index;
        if (property.name == "y") py = index;
        if (property.name == "z") pz = index;
      }
      if (px < 0 || py < 0 || pz < 0)
        Fail(file, element.line, "PLY element 'vertex' lacks scalar properties x, y and z");
    } else if (element.name == "face") {
      face_element = static_cast<int>(e);
      for (size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        if (property.is_list &&
            (property.name == "vertex_indices" || property.name == "vertex_index"))
          pface = static_cast<int>(p);
      }
      if (pface < 0)
        Fail(file, element.line, "PLY element 'face' lacks a list property 'vertex_indices'");
      if (!PlyTypeIsInteger(element.properties[pface].type))
        Fail(file, element.line, "PLY face indices are not of an integer type");
    }
  }
  if (vertex_element < 0) Fail(file, line, "PLY file has no 'vertex' element");
  if (face_element < 0) Fail(file, line, "PLY file has no 'face' element (a point cloud is not a mesh)");
  return g;
}

// The body of an ascii PLY, from the line after "end_header".
void ReadPlyAscii(std::string_view bytes, const std::string& file, const PlyHeader& header, const PlyGeometry& g,
                  TriangleMesh* out) {
  TriangleMesh& mesh = *out;
  const std::vector<PlyElement>& elements = header.elements;
  const size_t pos = header.body_pos;
  const int line = header.last_line;
  const int vertex_element = g.vertex_element, face_element = g.face_element;
  const int px = g.px, py = g.py, pz = g.pz, pface = g.pface;
  const int64_t num_vertices = elements[vertex_element].count;
  std::vector<int32_t> poly;
  Tokens tokens(bytes, file, pos, line + 1);
  for (size_t e = 0; e < elements.size(); ++e) {
    const PlyElement& element = elements[e];
    if (element.properties.empty()) continue;  // nothing stored per instance
    for (int64_t n = 0; n < element.count; ++n) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (size_t q = 0; q < element.properties.size(); ++q) {
        const PlyProperty& property = element.properties[q];
        if (property.is_list) {
          const int64_t count = tokens.NextCount("list count");
          const bool is_face = static_cast<int>(e) == face_element && static_cast<int>(q) == pface;
          const int count_line = tokens.line();
          if (is_face) {
            poly.clear();
            for (int64_t i = 0; i < count; ++i) {
              const int64_t index = tokens.NextInteger("vertex index");
              poly.push_back(CheckIndex(index, num_vertices, file, tokens.line()));
            }
            if (count < 3)
              Fail(file, count_line, "face has " + std::to_string(count) + " vertices, expected at least 3");
            AddPolygon(poly, &mesh);
          } else {
            for (int64_t i = 0; i < count; ++i) tokens.Next("a list item");
          }
        } else if (static_cast<int>(e) == vertex_element &&
                   (static_cast<int>(q) == px || static_cast<int>(q) == py ||
                    static_cast<int>(q) == pz)) {
          const double value = tokens.NextCoordinate();
          p[static_cast<int>(q) == px ? 0 : static_cast<int>(q) == py ? 1 : 2] = value;
        } else {
          tokens.Next("a property value");
        }
      }
      if (static_cast<int>(e) == vertex_element) mesh.vertices.push_back(p);
    }
  }
}

// The body of a binary PLY (either byte order).
void ReadPlyBinary(std::string_view bytes, const std::string& file, const PlyHeader& header, const PlyGeometry& g,
                   TriangleMesh* out) {
  TriangleMesh& mesh = *out;
  const std::vector<PlyElement>& elements = header.elements;
  const size_t pos = header.body_pos;
  const int vertex_element = g.vertex_element, face_element = g.face_element;
  const int px = g.px, py = g.py, pz = g.pz, pface = g.pface;
  const int64_t num_vertices = elements[vertex_element].count;
  std::vector<int32_t> poly;
  BinaryReader reader(bytes, pos, header.encoding == PlyEncoding::kBig, file);
  for (size_t e = 0; e < elements.size(); ++e) {
    const PlyElement& element = elements[e];
    if (element.properties.empty()) continue;  // nothing stored per instance
    for (int64_t n = 0; n < element.count; ++n) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (size_t q = 0; q < element.properties.size(); ++q) {
        const PlyProperty& property = element.properties[q];
        if (property.is_list) {
          const double count_value = reader.Read(property.count_type, element, n);
          if (count_value < 0) {
            Fail(file, 0,
                 "negative list count " + std::to_string(static_cast<int64_t>(count_value)) +
                     " in element '" + element.name + "' " + std::to_string(n));
          }
          const int64_t count = static_cast<int64_t>(count_value);
          const bool is_face = static_cast<int>(e) == face_element && static_cast<int>(q) == pface;
          if (is_face) {
            poly.clear();
            for (int64_t i = 0; i < count; ++i) {
              const double index = reader.Read(property.type, element, n);
              if (index < 0 || index >= static_cast<double>(num_vertices)) {
                Fail(file, 0,
                     "vertex index " + std::to_string(static_cast<int64_t>(index)) +
                         " out of range in face " + std::to_string(n) + " (the mesh has " +
                         std::to_string(num_vertices) + " vertices)");
              }
              poly.push_back(static_cast<int32_t>(index));
            }
            if (count < 3) {
              Fail(file, 0,
                   "face " + std::to_string(n) + " has " + std::to_string(count) +
                       " vertices, expected at least 3");
            }
            AddPolygon(poly, &mesh);
          } else {
            for (int64_t i = 0; i < count; ++i) reader.Read(property.type, element, n);
          }
        } else {
          const double value = reader.Read(property.type, element, n);
          if (static_cast<int>(e) == vertex_element) {
            const int qi = static_cast<int>(q);
            if (qi == px || qi == py || qi == pz) {
              if (!std::isfinite(value)) {
                Fail(file, 0,
                     "non-finite coordinate (NaN or infinity) in vertex " + std::to_string(n));
              }
              p[qi == px ? 0 : qi == py ? 1 : 2] = value;
            }
          }
        }
      }
      if (static_cast<int>(e) == vertex_element) mesh.vertices.push_back(p);
    }
  }
}

}  // namespace

TriangleMesh ParsePly(std::string_view bytes, const std::string& file) {
  const PlyHeader header = ReadPlyHeader(bytes, file);
  const PlyGeometry geometry = LocatePlyGeometry(header.elements, file, header.last_line);
  TriangleMesh mesh;
  const int64_t num_vertices = header.elements[geometry.vertex_element].count;
  mesh.vertices.reserve(std::min<size_t>(num_vertices, bytes.size() / 3));  // >= 3 bytes each
  if (header.encoding == PlyEncoding::kAscii) {
    ReadPlyAscii(bytes, file, header, geometry, &mesh);
  } else {
    ReadPlyBinary(bytes, file, header, geometry, &mesh);
  }
  return mesh;
}

}  // namespace jointsynth::mesh_io_detail
