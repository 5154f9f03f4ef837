#include "voxel/geometry/mesh_io.h"
#include "voxel/base/input_file.h"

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

namespace jointsynth {
namespace {

// ---------------------------------------------------------------------------------------------
// Small helpers shared by every reader.

bool EqualsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

bool StartsWithNoCase(std::string_view text, std::string_view prefix) {
  return text.size() >= prefix.size() && EqualsNoCase(text.substr(0, prefix.size()), prefix);
}

// Quotes a token for a message, shortened and with unprintable bytes escaped so that the
// message stays one printable line.
std::string Quote(std::string_view token) {
  std::string out = "'";
  const size_t n = std::min<size_t>(token.size(), 40);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out.push_back(static_cast<char>(c));
    } else {
      static const char kHex[] = "0123456789abcdef";
      out.append("\\x").push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  if (token.size() > n) out.append("...");
  out.push_back('\'');
  return out;
}

[[noreturn]] void Fail(const std::string& file, int line, std::string message) {
  throw InputError(Error{file, line, "", std::move(message)});
}

enum class NumberStatus { kOk, kNotNumber, kNonFinite, kOutOfRange };

// Locale-independent, whole-token parse. A leading '+' is allowed (from_chars refuses it).
NumberStatus ParseDouble(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return NumberStatus::kNotNumber;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  if (ec == std::errc::result_out_of_range) return NumberStatus::kOutOfRange;
  if (ec != std::errc() || ptr != end) return NumberStatus::kNotNumber;
  if (!std::isfinite(*value)) return NumberStatus::kNonFinite;
  return NumberStatus::kOk;
}

NumberStatus ParseInt(std::string_view token, int64_t* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return NumberStatus::kNotNumber;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  if (ec == std::errc::result_out_of_range) return NumberStatus::kOutOfRange;
  if (ec != std::errc() || ptr != end) return NumberStatus::kNotNumber;
  return NumberStatus::kOk;
}

double ToCoordinate(std::string_view token, const std::string& file, int line) {
  double value = 0;
  switch (ParseDouble(token, &value)) {
    case NumberStatus::kOk: return value;
    case NumberStatus::kNonFinite:
      Fail(file, line, "non-finite coordinate " + Quote(token) + " (NaN or infinity)");
    case NumberStatus::kOutOfRange:
      Fail(file, line, "coordinate " + Quote(token) + " is out of the range of a double");
    case NumberStatus::kNotNumber: break;
  }
  Fail(file, line, "expected a number, got " + Quote(token));
}

int64_t ToInteger(std::string_view token, const std::string& file, int line, const char* what) {
  int64_t value = 0;
  switch (ParseInt(token, &value)) {
    case NumberStatus::kOk: return value;
    case NumberStatus::kOutOfRange:
      Fail(file, line, std::string(what) + " " + Quote(token) + " is out of range");
    default: break;
  }
  Fail(file, line, std::string("expected an integer ") + what + ", got " + Quote(token));
}

int64_t ToCount(std::string_view token, const std::string& file, int line, const char* what) {
  const int64_t n = ToInteger(token, file, line, what);
  if (n < 0) Fail(file, line, "negative " + std::string(what) + " " + std::to_string(n));
  // No mesh file holds more than 2^31 items; a larger count is corruption, and it would make the
  // readers reserve absurd amounts of memory.
  if (n > std::numeric_limits<int32_t>::max())
    Fail(file, line, std::string(what) + " " + std::to_string(n) + " is too large");
  return n;
}

// Whitespace-separated tokens with the 1-based line of each.
class Tokens {
 public:
  Tokens(std::string_view text, std::string file, size_t start = 0, int start_line = 1)
      : text_(text), file_(std::move(file)), pos_(start), line_(start_line) {}

  // Skips whitespace; true when no token is left.
  bool AtEnd() {
    SkipSpace();
    return pos_ >= text_.size();
  }
  // The next token; Fail()s at the end of the input, saying what was expected.
  std::string_view Next(const char* expected) {
    SkipSpace();
    if (pos_ >= text_.size())
      Fail(file_, token_line_, std::string("file ends early: expected ") + expected);
    token_line_ = line_;
    const size_t start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::string_view Peek() {
    SkipSpace();
    size_t end = pos_;
    while (end < text_.size() && !IsSpace(text_[end])) ++end;
    return text_.substr(pos_, end - pos_);
  }
  void Expect(std::string_view keyword) {
    const std::string_view token = Next(std::string(keyword).c_str());
    if (!EqualsNoCase(token, keyword))
      Fail(file_, token_line_, "expected '" + std::string(keyword) + "', got " + Quote(token));
  }
  // Skips the rest of the current line (after the last token read).
  void SkipLine() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }
  double NextCoordinate() { return ToCoordinate(Next("a coordinate"), file_, token_line_); }
  int64_t NextInteger(const char* what) {
    const std::string_view token = Next(what);
    return ToInteger(token, file_, token_line_, what);
  }
  int64_t NextCount(const char* what) {
    const std::string_view token = Next(what);
    return ToCount(token, file_, token_line_, what);
  }
  int line() const { return token_line_; }
  const std::string& file() const { return file_; }

 private:
  static bool IsSpace(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
  }
  void SkipSpace() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string_view text_;
  std::string file_;
  size_t pos_ = 0;
  int line_ = 1;
  int token_line_ = 1;
};

// Checks an index against the vertex count; `line` is where the index was read.
int32_t CheckIndex(int64_t index, size_t num_vertices, const std::string& file, int line) {
  if (index < 0 || index >= static_cast<int64_t>(num_vertices)) {
    Fail(file, line,
         "vertex index " + std::to_string(index) + " out of range (the mesh has " +
             std::to_string(num_vertices) + " vertices)");
  }
  return static_cast<int32_t>(index);
}

// Fan-triangulates polygon `poly` (already checked indices) into mesh.triangles.
void AddPolygon(const std::vector<int32_t>& poly, TriangleMesh* mesh) {
  for (size_t i = 1; i + 1 < poly.size(); ++i) mesh->triangles.push_back({poly[0], poly[i], poly[i + 1]});
}

// Adds the triangles of a strip: (v0 v1 v2), (v2 v1 v3), (v2 v3 v4), ... keeping one orientation.
void AddStrip(const std::vector<int32_t>& strip, TriangleMesh* mesh) {
  for (size_t i = 0; i + 2 < strip.size(); ++i) {
    if (i % 2 == 0) {
      mesh->triangles.push_back({strip[i], strip[i + 1], strip[i + 2]});
    } else {
      mesh->triangles.push_back({strip[i + 1], strip[i], strip[i + 2]});
    }
  }
}

// The checks every reader's result must pass.
void ValidateMesh(const TriangleMesh& mesh, const std::string& file) {
  if (mesh.triangles.empty()) {
    Fail(file, 0,
         "empty mesh: no triangles (" + std::to_string(mesh.vertices.size()) + " vertices)");
  }
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.vertices[v].allFinite())
      Fail(file, 0, "vertex " + std::to_string(v) + " has a non-finite coordinate");
  }
  bool any_area = false;
  for (const auto& t : mesh.triangles) {
    for (int32_t index : t) JOINTSYNTH_DEMAND(index >= 0 && static_cast<size_t>(index) < mesh.vertices.size());
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d n = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
    if (n.x() != 0 || n.y() != 0 || n.z() != 0) {
      any_area = true;
      break;
    }
  }
  if (!any_area) {
    Fail(file, 0,
         "degenerate mesh: all " + std::to_string(mesh.triangles.size()) +
             " triangles have zero area");
  }
}

// ---------------------------------------------------------------------------------------------
// STL

// Welds bitwise-equal positions (−0 and +0 count as equal) in order of first appearance.
class VertexWelder {
 public:
  explicit VertexWelder(TriangleMesh* mesh) : mesh_(mesh) {}
  int32_t Add(const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p + Eigen::Vector3d::Zero();  // turns −0 into +0
    Key key{std::bit_cast<uint64_t>(q.x()), std::bit_cast<uint64_t>(q.y()),
            std::bit_cast<uint64_t>(q.z())};
    const auto [it, inserted] = index_.try_emplace(key, static_cast<int32_t>(mesh_->vertices.size()));
    if (inserted) mesh_->vertices.push_back(q);
    return it->second;
  }

 private:
  struct Key {
    uint64_t x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = k.x * 0x9E3779B97F4A7C15ULL;
      h ^= (k.y + 0x632BE59BD9B4E019ULL + (h << 6) + (h >> 2));
      h ^= (k.z + 0x85EBCA77C2B2AE63ULL + (h << 6) + (h >> 2));
      return static_cast<size_t>(h ^ (h >> 29));
    }
  };
  TriangleMesh* mesh_;
  std::unordered_map<Key, int32_t, KeyHash> index_;
};

uint32_t LoadU32Le(const char* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

float LoadF32Le(const char* p) { return std::bit_cast<float>(LoadU32Le(p)); }

TriangleMesh ParseBinaryStl(std::string_view bytes, const std::string& file) {
  const uint64_t n = LoadU32Le(bytes.data() + 80);
  TriangleMesh mesh;
  mesh.triangles.reserve(n);
  VertexWelder welder(&mesh);
  for (uint64_t t = 0; t < n; ++t) {
    const char* rec = bytes.data() + 84 + 50 * t;
    std::array<int32_t, 3> tri{};
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d p(LoadF32Le(rec + 12 + 12 * c), LoadF32Le(rec + 16 + 12 * c),
                              LoadF32Le(rec + 20 + 12 * c));
      if (!p.allFinite()) {
        Fail(file, 0,
             "non-finite coordinate (NaN or infinity) in triangle " + std::to_string(t) +
                 " of the binary STL");
      }
      tri[c] = welder.Add(p);
    }
    mesh.triangles.push_back(tri);
  }
  return mesh;
}

TriangleMesh ParseAsciiStl(std::string_view text, const std::string& file) {
  TriangleMesh mesh;
  VertexWelder welder(&mesh);
  Tokens tokens(text, file);
  tokens.Expect("solid");
  tokens.SkipLine();  // the solid's name
  std::vector<int32_t> poly;
  while (true) {
    const std::string_view token = tokens.Next("'facet' or 'endsolid'");
    if (EqualsNoCase(token, "endsolid")) {
      tokens.SkipLine();
      if (tokens.AtEnd()) break;
      tokens.Expect("solid");  // several solids in one file
      tokens.SkipLine();
      continue;
    }
    if (!EqualsNoCase(token, "facet"))
      Fail(file, tokens.line(), "expected 'facet' or 'endsolid', got " + Quote(token));
    tokens.Expect("normal");
    // The normal is recomputed from the vertices; some writers put NaN here, so any token goes.
    for (int i = 0; i < 3; ++i) tokens.Next("a normal component");
    tokens.Expect("outer");
    tokens.Expect("loop");
    poly.clear();
    while (true) {
      const std::string_view v = tokens.Next("'vertex' or 'endloop'");
      if (EqualsNoCase(v, "endloop")) break;
      if (!EqualsNoCase(v, "vertex"))
        Fail(file, tokens.line(), "expected 'vertex' or 'endloop', got " + Quote(v));
      const double x = tokens.NextCoordinate();
      const double y = tokens.NextCoordinate();
      const double z = tokens.NextCoordinate();
      poly.push_back(welder.Add(Eigen::Vector3d(x, y, z)));
    }
    if (poly.size() < 3) {
      Fail(file, tokens.line(),
           "facet has " + std::to_string(poly.size()) + " vertices, expected at least 3");
    }
    AddPolygon(poly, &mesh);
    tokens.Expect("endfacet");
  }
  return mesh;
}

bool LooksLikeAsciiStl(std::string_view bytes) {
  size_t i = 0;
  while (i < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[i]))) ++i;
  return StartsWithNoCase(bytes.substr(i), "solid");
}

// Only printable ASCII and whitespace, and an "endsolid" somewhere: text, however long it is.
bool IsAllText(std::string_view bytes) {
  for (char ch : bytes) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c >= 0x7f || (c < 0x20 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v'))
      return false;
  }
  return true;
}

TriangleMesh ParseStl(std::string_view bytes, const std::string& file) {
  // "solid" followed by text: ASCII. A binary header may begin with "solid" too, but the triangle
  // records after it are not text.
  const bool starts_solid =
      LooksLikeAsciiStl(bytes) && IsAllText(bytes.substr(0, std::min<size_t>(bytes.size(), 1024)));
  if (bytes.size() >= 84) {
    const uint64_t n = LoadU32Le(bytes.data() + 80);
    const uint64_t expected = 84 + 50 * n;
    if (bytes.size() == expected) {
      // A text file whose length happens to match is still text.
      if (starts_solid && IsAllText(bytes) && bytes.find("endsolid") != std::string_view::npos)
        return ParseAsciiStl(bytes, file);
      return ParseBinaryStl(bytes, file);
    }
    if (!starts_solid) {
      Fail(file, 0,
           "binary STL size mismatch: the header says " + std::to_string(n) + " triangles (" +
               std::to_string(expected) + " bytes), the file has " +
               std::to_string(bytes.size()) + " bytes");
    }
  } else if (!starts_solid) {
    Fail(file, 0,
         "binary STL too short: " + std::to_string(bytes.size()) +
             " bytes, expected at least 84 (80-byte header and triangle count)");
  }
  return ParseAsciiStl(bytes, file);
}

// ---------------------------------------------------------------------------------------------
// OBJ

TriangleMesh ParseObj(std::string_view text, const std::string& file) {
  TriangleMesh mesh;
  struct PendingFace {
    std::vector<int64_t> refs;  // 0-based, possibly out of range (checked at the end)
    int line;
  };
  std::vector<int64_t> refs;
  std::vector<int32_t> poly;
  // Positive indices may point at vertices defined later in the file, so faces are resolved at the
  // end; negative ones are relative to the vertices read so far.
  std::vector<PendingFace> faces;
  size_t pos = 0;
  int line = 0;
  while (pos < text.size()) {
    ++line;
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view row = text.substr(pos, end - pos);
    pos = end + 1;
    if (const size_t hash = row.find('#'); hash != std::string_view::npos) row = row.substr(0, hash);
    Tokens tokens(row, file, 0, line);
    if (tokens.AtEnd()) continue;
    const std::string_view keyword = tokens.Next("a statement");
    if (keyword == "v") {
      const double x = tokens.NextCoordinate();
      const double y = tokens.NextCoordinate();
      const double z = tokens.NextCoordinate();
      mesh.vertices.emplace_back(x, y, z);  // a w or colour after x y z is ignored
    } else if (keyword == "f") {
      refs.clear();
      while (!tokens.AtEnd()) {
        const std::string_view ref = tokens.Next("a vertex reference");
        const std::string_view index_text = ref.substr(0, ref.find('/'));
        const int64_t index = ToInteger(index_text, file, line, "vertex index");
        if (index == 0) Fail(file, line, "vertex index 0 in face (OBJ indices start at 1)");
        if (index < 0) {
          const int64_t resolved = static_cast<int64_t>(mesh.vertices.size()) + index;
          if (resolved < 0) {
            Fail(file, line,
                 "relative vertex index " + std::to_string(index) + " points before the first vertex (" +
                     std::to_string(mesh.vertices.size()) + " vertices so far)");
          }
          refs.push_back(resolved);
        } else {
          refs.push_back(index - 1);
        }
      }
      if (refs.size() < 3) {
        Fail(file, line,
             "face has " + std::to_string(refs.size()) + " vertices, expected at least 3");
      }
      faces.push_back({refs, line});
    }
    // Every other statement (vt, vn, vp, g, o, s, usemtl, mtllib, l, p, ...) carries no geometry.
  }
  for (const PendingFace& face : faces) {
    poly.clear();
    for (int64_t index : face.refs) {
      // Report 1-based, as the file writes it.
      if (index < 0 || index >= static_cast<int64_t>(mesh.vertices.size())) {
        Fail(file, face.line,
             "vertex index " + std::to_string(index + 1) + " out of range (the file has " +
                 std::to_string(mesh.vertices.size()) + " vertices)");
      }
      poly.push_back(static_cast<int32_t>(index));
    }
    AddPolygon(poly, &mesh);
  }
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// PLY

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

TriangleMesh ParsePly(std::string_view bytes, const std::string& file) {
  // Header: lines up to "end_header".
  enum class Encoding { kAscii, kLittle, kBig };
  std::optional<Encoding> encoding;
  std::vector<PlyElement> elements;
  size_t pos = 0;
  int line = 0;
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
        encoding = Encoding::kAscii;
      } else if (kind == "binary_little_endian") {
        encoding = Encoding::kLittle;
      } else if (kind == "binary_big_endian") {
        encoding = Encoding::kBig;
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

  // Locate the geometry.
  int vertex_element = -1, face_element = -1;
  int px = -1, py = -1, pz = -1, pface = -1;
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

  TriangleMesh mesh;
  const int64_t num_vertices = elements[vertex_element].count;
  mesh.vertices.reserve(std::min<size_t>(num_vertices, bytes.size() / 3));  // >= 3 bytes each
  std::vector<int32_t> poly;

  if (*encoding == Encoding::kAscii) {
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
  } else {
    BinaryReader reader(bytes, pos, *encoding == Encoding::kBig, file);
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
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// Legacy VTK (ASCII POLYDATA)

bool IsVtkSectionKeyword(std::string_view token) {
  return token == "POINTS" || token == "POLYGONS" || token == "TRIANGLE_STRIPS" ||
         token == "VERTICES" || token == "LINES" || token == "POINT_DATA" || token == "CELL_DATA" ||
         token == "FIELD" || token == "METADATA";
}

// Reads one cell section after its keyword: classic `n size` + size integers, or the 5.x layout
// `n_offsets n_connectivity` + OFFSETS + CONNECTIVITY. Calls add(cell) for each cell.
template <class AddCell>
void ReadVtkCells(Tokens& tokens, const char* section, size_t num_points, AddCell add) {
  const std::string& file = tokens.file();
  const int header_line = tokens.line();
  const int64_t n = tokens.NextCount("cell count");
  const int64_t size = tokens.NextCount("cell list size");
  std::vector<int32_t> cell;
  if (tokens.Peek() == "OFFSETS") {
    tokens.Next("OFFSETS");
    tokens.Next("the offsets type");
    // Counts are only trusted as far as the data backs them (a corrupt count must not allocate).
    std::vector<int64_t> offsets;
    for (int64_t i = 0; i < n; ++i) offsets.push_back(tokens.NextInteger("offset"));
    tokens.Expect("CONNECTIVITY");
    tokens.Next("the connectivity type");
    std::vector<std::pair<int64_t, int>> connectivity;
    for (int64_t i = 0; i < size; ++i) {
      const int64_t index = tokens.NextInteger("vertex index");
      connectivity.emplace_back(index, tokens.line());
    }
    if (n > 0 && (offsets[0] != 0 || offsets[n - 1] != size)) {
      Fail(file, header_line,
           std::string(section) + " offsets must run from 0 to " + std::to_string(size) +
               ", got " + std::to_string(offsets[0]) + " to " + std::to_string(offsets[n - 1]));
    }
    for (int64_t c = 0; c + 1 < n; ++c) {
      if (offsets[c + 1] < offsets[c])
        Fail(file, header_line, std::string(section) + " offsets decrease at cell " + std::to_string(c));
      cell.clear();
      for (int64_t i = offsets[c]; i < offsets[c + 1]; ++i)
        cell.push_back(CheckIndex(connectivity[i].first, num_points, file, connectivity[i].second));
      add(cell, header_line);
    }
    return;
  }
  int64_t consumed = 0;
  for (int64_t c = 0; c < n; ++c) {
    const int64_t k = tokens.NextCount("cell point count");
    const int cell_line = tokens.line();
    consumed += 1 + k;
    if (consumed > size) {
      Fail(file, cell_line,
           std::string(section) + " cells need more than the declared size " + std::to_string(size) +
               " integers");
    }
    cell.clear();
    for (int64_t i = 0; i < k; ++i) {
      const int64_t index = tokens.NextInteger("vertex index");
      cell.push_back(CheckIndex(index, num_points, file, tokens.line()));
    }
    add(cell, cell_line);
  }
  if (consumed != size) {
    Fail(file, header_line,
         std::string(section) + " declares size " + std::to_string(size) + " but its " +
             std::to_string(n) + " cells hold " + std::to_string(consumed) + " integers");
  }
}

TriangleMesh ParseVtk(std::string_view text, const std::string& file) {
  // Line 1: version, line 2: title, line 3: ASCII | BINARY, then DATASET POLYDATA.
  size_t pos = 0;
  std::string_view lines[3];
  for (int i = 0; i < 3; ++i) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) {
      if (pos >= text.size()) Fail(file, i + 1, "file ends early: expected the legacy VTK header");
      end = text.size();
    }
    lines[i] = text.substr(pos, end - pos);
    pos = std::min(end + 1, text.size());
  }
  if (!StartsWithNoCase(lines[0], "# vtk DataFile Version"))
    Fail(file, 1, "not a legacy VTK file: the first line must start with '# vtk DataFile Version'");
  Tokens encoding(lines[2], file, 0, 3);
  const std::string_view kind = encoding.AtEnd() ? std::string_view() : encoding.Next("ASCII");
  if (EqualsNoCase(kind, "BINARY"))
    Fail(file, 3, "binary legacy VTK is not supported (save as ASCII or as .vtp)");
  if (!EqualsNoCase(kind, "ASCII")) Fail(file, 3, "expected 'ASCII' or 'BINARY', got " + Quote(kind));

  Tokens tokens(text, file, pos, 4);
  tokens.Expect("DATASET");
  const std::string_view dataset = tokens.Next("the dataset type");
  if (!EqualsNoCase(dataset, "POLYDATA"))
    Fail(file, tokens.line(), "only DATASET POLYDATA is supported, got " + Quote(dataset));

  TriangleMesh mesh;
  bool have_points = false;
  while (!tokens.AtEnd()) {
    const std::string_view section = tokens.Next("a section");
    const int section_line = tokens.line();
    if (section == "POINT_DATA" || section == "CELL_DATA" || section == "FIELD") break;
    if (section == "METADATA") {
      // Informational key blocks (VTK 5.x); skip to the next section.
      while (!tokens.AtEnd() && !IsVtkSectionKeyword(tokens.Peek())) tokens.Next("metadata");
      continue;
    }
    if (section == "POINTS") {
      if (have_points) Fail(file, section_line, "second POINTS section");
      const int64_t n = tokens.NextCount("point count");
      tokens.Next("the point type");
      mesh.vertices.reserve(std::min<size_t>(n, text.size() / 6));  // >= 6 bytes per point
      for (int64_t i = 0; i < n; ++i) {
        Eigen::Vector3d p;
        for (int c = 0; c < 3; ++c) p[c] = tokens.NextCoordinate();
        mesh.vertices.push_back(p);
      }
      have_points = true;
      continue;
    }
    const bool polygons = section == "POLYGONS";
    const bool strips = section == "TRIANGLE_STRIPS";
    if (polygons || strips || section == "VERTICES" || section == "LINES") {
      if (!have_points) Fail(file, section_line, "missing POINTS section before " + std::string(section));
      ReadVtkCells(tokens, std::string(section).c_str(), mesh.vertices.size(),
                   [&](const std::vector<int32_t>& cell, int cell_line) {
                     if (polygons) {
                       if (cell.size() < 3) {
                         Fail(file, cell_line,
                              "polygon has " + std::to_string(cell.size()) +
                                  " points, expected at least 3");
                       }
                       AddPolygon(cell, &mesh);
                     } else if (strips) {
                       if (cell.size() < 3) {
                         Fail(file, cell_line,
                              "triangle strip has " + std::to_string(cell.size()) +
                                  " points, expected at least 3");
                       }
                       AddStrip(cell, &mesh);
                     }
                   });
      continue;
    }
    Fail(file, section_line, "unknown legacy VTK section " + Quote(section));
  }
  if (!have_points) Fail(file, 0, "missing POINTS section");
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// VTK XML PolyData (.vtp), ascii DataArrays only

struct XmlTag {
  std::string name;  // without '/', e.g. "DataArray"
  bool closing = false;
  bool self_closing = false;
  std::vector<std::pair<std::string, std::string>> attributes;
  size_t end = 0;  // position just after '>'
  int line = 0;

  const std::string* Attribute(std::string_view key) const {
    for (const auto& [k, v] : attributes)
      if (k == key) return &v;
    return nullptr;
  }
};

class XmlScanner {
 public:
  XmlScanner(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  // The next element tag at or after pos (skipping <?...?>, <!-- --> and <!...>), or nullopt.
  std::optional<XmlTag> NextTag() {
    while (true) {
      const size_t lt = text_.find('<', pos_);
      if (lt == std::string_view::npos) return std::nullopt;
      CountLines(lt);
      if (text_.compare(lt, 4, "<!--") == 0) {
        const size_t end = text_.find("-->", lt);
        if (end == std::string_view::npos) Fail(file_, line_, "unterminated XML comment");
        pos_ = end + 3;
        continue;
      }
      if (lt + 1 < text_.size() && (text_[lt + 1] == '?' || text_[lt + 1] == '!')) {
        const size_t end = text_.find('>', lt);
        if (end == std::string_view::npos) Fail(file_, line_, "unterminated XML declaration");
        pos_ = end + 1;
        continue;
      }
      return ParseTag(lt);
    }
  }
  // Text from pos to the next '<' (the contents of the last opened element).
  std::string_view TextUntilTag(size_t* start) {
    *start = pos_;
    size_t lt = text_.find('<', pos_);
    if (lt == std::string_view::npos) lt = text_.size();
    return text_.substr(pos_, lt - pos_);
  }
  int LineAt(size_t at) {
    CountLines(at);
    return line_;
  }

 private:
  void CountLines(size_t upto) {
    if (upto < counted_) return;
    line_ += static_cast<int>(std::count(text_.begin() + counted_, text_.begin() + upto, '\n'));
    counted_ = upto;
  }
  XmlTag ParseTag(size_t lt) {
    XmlTag tag;
    tag.line = line_;
    size_t i = lt + 1;
    if (i < text_.size() && text_[i] == '/') {
      tag.closing = true;
      ++i;
    }
    auto is_name = [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' || c == '.';
    };
    const size_t name_start = i;
    while (i < text_.size() && is_name(text_[i])) ++i;
    tag.name = std::string(text_.substr(name_start, i - name_start));
    if (tag.name.empty()) Fail(file_, tag.line, "malformed XML tag");
    while (true) {
      while (i < text_.size() && std::isspace(static_cast<unsigned char>(text_[i]))) ++i;
      if (i >= text_.size()) Fail(file_, tag.line, "unterminated XML tag <" + tag.name + ">");
      if (text_[i] == '>') {
        ++i;
        break;
      }
      if (text_[i] == '/' && i + 1 < text_.size() && text_[i + 1] == '>') {
        tag.self_closing = true;
        i += 2;
        break;
      }
      const size_t key_start = i;
      while (i < text_.size() && is_name(text_[i])) ++i;
      if (i == key_start) Fail(file_, tag.line, "malformed attribute in XML tag <" + tag.name + ">");
      std::string key(text_.substr(key_start, i - key_start));
      while (i < text_.size() && std::isspace(static_cast<unsigned char>(text_[i]))) ++i;
      if (i >= text_.size() || text_[i] != '=')
        Fail(file_, tag.line, "attribute " + key + " of <" + tag.name + "> has no value");
      ++i;
      while (i < text_.size() && std::isspace(static_cast<unsigned char>(text_[i]))) ++i;
      if (i >= text_.size() || (text_[i] != '"' && text_[i] != '\''))
        Fail(file_, tag.line, "attribute " + key + " of <" + tag.name + "> is not quoted");
      const char quote = text_[i++];
      const size_t value_end = text_.find(quote, i);
      if (value_end == std::string_view::npos)
        Fail(file_, tag.line, "unterminated attribute " + key + " of <" + tag.name + ">");
      tag.attributes.emplace_back(std::move(key), std::string(text_.substr(i, value_end - i)));
      i = value_end + 1;
    }
    tag.end = i;
    pos_ = i;
    return tag;
  }

  std::string_view text_;
  std::string file_;
  size_t pos_ = 0;
  size_t counted_ = 0;
  int line_ = 1;
};

TriangleMesh ParseVtp(std::string_view text, const std::string& file) {
  XmlScanner xml(text, file);
  TriangleMesh mesh;
  bool saw_vtkfile = false, saw_piece = false;
  std::vector<std::string> stack;  // open elements
  // Per piece.
  size_t piece_base = 0;
  int64_t piece_points = 0, piece_polys = 0, piece_strips = 0;
  int piece_line = 0;
  std::vector<double> points;
  std::vector<std::pair<int64_t, int>> connectivity[2];  // [polys, strips]: (index, line)
  std::vector<int64_t> offsets[2];
  bool have_points = false;

  auto read_array = [&](const XmlTag& tag, bool integer, auto&& sink) {
    const std::string* format = tag.Attribute("format");
    if (format == nullptr || *format != "ascii") {
      Fail(file, tag.line,
           "DataArray format=\"" + (format ? *format : std::string()) +
               "\" is not supported (only format=\"ascii\"; re-save the .vtp without binary or "
               "appended data)");
    }
    if (tag.self_closing) return;
    size_t start = 0;
    const std::string_view body = xml.TextUntilTag(&start);
    Tokens local(body, file, 0, xml.LineAt(start));
    while (!local.AtEnd()) {
      if (integer) {
        const int64_t v = local.NextInteger("an integer");
        sink(static_cast<double>(v), v, local.line());
      } else {
        const double v = local.NextCoordinate();
        sink(v, 0, local.line());
      }
    }
  };

  auto finish_piece = [&]() {
    if (!have_points) Fail(file, piece_line, "<Piece> has no <Points> DataArray (missing POINTS)");
    if (static_cast<int64_t>(points.size()) != 3 * piece_points) {
      Fail(file, piece_line,
           "<Piece> NumberOfPoints=\"" + std::to_string(piece_points) + "\" but <Points> holds " +
               std::to_string(points.size()) + " numbers (expected " +
               std::to_string(3 * piece_points) + ")");
    }
    for (int64_t i = 0; i < piece_points; ++i)
      mesh.vertices.emplace_back(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
    const char* names[2] = {"Polys", "Strips"};
    const int64_t declared[2] = {piece_polys, piece_strips};
    std::vector<int32_t> cell;
    for (int s = 0; s < 2; ++s) {
      if (static_cast<int64_t>(offsets[s].size()) != declared[s]) {
        Fail(file, piece_line,
             "<Piece> NumberOf" + std::string(names[s]) + "=\"" + std::to_string(declared[s]) +
                 "\" but <" + names[s] + "> has " + std::to_string(offsets[s].size()) + " offsets");
      }
      int64_t begin = 0;
      for (size_t c = 0; c < offsets[s].size(); ++c) {
        const int64_t end = offsets[s][c];
        if (end < begin || end > static_cast<int64_t>(connectivity[s].size())) {
          Fail(file, piece_line,
               "<" + std::string(names[s]) + "> offset " + std::to_string(end) + " of cell " +
                   std::to_string(c) + " is outside 0.." + std::to_string(connectivity[s].size()) +
                   " or decreasing");
        }
        cell.clear();
        for (int64_t i = begin; i < end; ++i) {
          cell.push_back(static_cast<int32_t>(piece_base) +
                         CheckIndex(connectivity[s][i].first, static_cast<size_t>(piece_points), file,
                                    connectivity[s][i].second));
        }
        if (cell.size() < 3) {
          Fail(file, piece_line,
               std::string(s == 0 ? "polygon " : "strip ") + std::to_string(c) + " has " +
                   std::to_string(cell.size()) + " points, expected at least 3");
        }
        if (s == 0) {
          AddPolygon(cell, &mesh);
        } else {
          AddStrip(cell, &mesh);
        }
        begin = end;
      }
      if (begin != static_cast<int64_t>(connectivity[s].size())) {
        Fail(file, piece_line,
             "<" + std::string(names[s]) + "> connectivity has " +
                 std::to_string(connectivity[s].size()) + " entries but the offsets end at " +
                 std::to_string(begin));
      }
    }
  };

  auto count_attribute = [&](const XmlTag& tag, const char* key) -> int64_t {
    const std::string* value = tag.Attribute(key);
    if (value == nullptr) return 0;
    return ToCount(*value, file, tag.line, key);
  };

  while (auto tag = xml.NextTag()) {
    if (tag->closing) {
      if (stack.empty() || stack.back() != tag->name)
        Fail(file, tag->line, "unexpected </" + tag->name + ">");
      stack.pop_back();
      if (tag->name == "Piece") finish_piece();
      continue;
    }
    const std::string parent = stack.empty() ? std::string() : stack.back();
    if (tag->name == "VTKFile") {
      saw_vtkfile = true;
      const std::string* type = tag->Attribute("type");
      if (type == nullptr || *type != "PolyData") {
        Fail(file, tag->line,
             "VTKFile type=\"" + (type ? *type : std::string()) + "\" is not PolyData");
      }
    } else if (tag->name == "AppendedData") {
      Fail(file, tag->line, "<AppendedData> is not supported (only format=\"ascii\" DataArrays)");
    } else if (tag->name == "Piece") {
      saw_piece = true;
      piece_base = mesh.vertices.size();
      piece_points = count_attribute(*tag, "NumberOfPoints");
      piece_polys = count_attribute(*tag, "NumberOfPolys");
      piece_strips = count_attribute(*tag, "NumberOfStrips");
      piece_line = tag->line;
      points.clear();
      for (int s = 0; s < 2; ++s) {
        connectivity[s].clear();
        offsets[s].clear();
      }
      have_points = false;
    } else if (tag->name == "DataArray") {
      const std::string* name = tag->Attribute("Name");
      if (parent == "Points") {
        have_points = true;
        points.reserve(std::min<size_t>(3 * piece_points, text.size() / 2));
        read_array(*tag, false, [&](double v, int64_t, int) { points.push_back(v); });
      } else if (parent == "Polys" || parent == "Strips") {
        const int s = parent == "Polys" ? 0 : 1;
        if (name != nullptr && *name == "connectivity") {
          read_array(*tag, true, [&](double, int64_t v, int l) { connectivity[s].emplace_back(v, l); });
        } else if (name != nullptr && *name == "offsets") {
          read_array(*tag, true, [&](double, int64_t v, int) { offsets[s].push_back(v); });
        }
      }
      // DataArrays elsewhere (PointData, CellData, Verts, Lines) carry no surface geometry.
    }
    if (!tag->self_closing) stack.push_back(tag->name);
  }
  if (!saw_vtkfile) Fail(file, 1, "not a VTK XML file: no <VTKFile> element");
  if (!stack.empty()) Fail(file, xml.LineAt(text.size() - 1), "file ends inside <" + stack.back() + ">");
  if (!saw_piece) Fail(file, 0, "no <Piece> in the PolyData (missing POINTS)");
  return mesh;
}

}  // namespace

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
