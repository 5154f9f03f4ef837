// The helpers every mesh reader shares (voxel/geometry/mesh_io_detail.h).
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

}  // namespace jointsynth::mesh_io_detail
