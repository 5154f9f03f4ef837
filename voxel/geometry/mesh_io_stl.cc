// The STL reader of voxel/geometry/mesh_io.h (its format notes are there).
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

}  // namespace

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

}  // namespace jointsynth::mesh_io_detail
