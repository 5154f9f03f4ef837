#pragma once
// A reader of VTK XML PolyData (.vtp) for tests, written from VTK's "VTK File Formats" document and
// independent of sim/run/vtk_export.cc: ASCII arrays, raw appended blocks (a UInt64 byte count), and
// zlib-compressed appended blocks (UInt64 [blocks, block size, last partial size or 0, compressed
// sizes...], each block inflated with zlib's own uncompress). Float32/Float64/Int32/Int64 arrays
// become doubles; String arrays their texts. Arrays are grouped by their section (FieldData,
// PointData, CellData, Points, Polys).
#include <gtest/gtest.h>
#include <zlib.h>

#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace jointsynth::testing_vtp {

inline std::string ReadAll(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Attribute `key` of the tag that starts at `tag_at` ("" when absent).
inline std::string TagAttribute(const std::string& s, size_t tag_at, const std::string& key) {
  const size_t end = s.find('>', tag_at);
  const size_t k = s.find(" " + key + "=\"", tag_at);
  if (k == std::string::npos || k > end) return "";
  const size_t v = k + key.size() + 3;
  return s.substr(v, s.find('"', v) - v);
}

struct VtpArray {
  std::string type, format;
  int components = 1;
  int64_t tuples = -1;           // NumberOfTuples when given
  std::vector<double> values;    // numbers
  std::vector<std::string> texts;  // String arrays
  std::vector<uint64_t> header;  // the appended block's header as read (zlib: blocks, size, last, sizes...)
};

struct ParsedVtp {
  std::string header_type, compressor;
  int64_t points = -1, polys = -1;
  std::map<std::string, std::map<std::string, VtpArray>> sections;  // section -> Name -> array
  const VtpArray& Get(const std::string& section, const std::string& name) const {
    return sections.at(section).at(name);
  }
  bool Has(const std::string& section, const std::string& name) const {
    return sections.count(section) && sections.at(section).count(name);
  }
};

inline uint64_t U64(const std::string& s, size_t at) {
  uint64_t v = 0;
  EXPECT_LE(at + 8, s.size());
  if (at + 8 <= s.size()) std::memcpy(&v, &s[at], 8);
  return v;
}

// The array's bytes at `at` in the appended section.
inline std::string AppendedBytes(const std::string& s, size_t at, bool zlib, std::vector<uint64_t>& header) {
  if (!zlib) {
    const uint64_t bytes = U64(s, at);
    header = {bytes};
    return s.substr(at + 8, bytes);
  }
  const uint64_t blocks = U64(s, at), block = U64(s, at + 8), last = U64(s, at + 16);
  header = {blocks, block, last};
  size_t data = at + 24 + 8 * blocks;
  std::string out;
  for (uint64_t b = 0; b < blocks; ++b) {
    const uint64_t compressed = U64(s, at + 24 + 8 * b);
    header.push_back(compressed);
    const uint64_t expected = (b + 1 == blocks && last != 0) ? last : block;
    std::string raw(expected, '\0');
    uLongf raw_size = static_cast<uLongf>(expected);
    const int rc = uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_size,
                              reinterpret_cast<const Bytef*>(s.data() + data), static_cast<uLong>(compressed));
    EXPECT_EQ(rc, Z_OK) << "block " << b;
    EXPECT_EQ(raw_size, expected) << "block " << b;
    out += raw.substr(0, raw_size);
    data += compressed;
  }
  return out;
}

inline void Decode(VtpArray& a, const std::string& bytes) {
  if (a.type == "String") {
    size_t begin = 0;
    for (size_t i = 0; i < bytes.size(); ++i)
      if (bytes[i] == '\0') {
        a.texts.push_back(bytes.substr(begin, i - begin));
        begin = i + 1;
      }
    EXPECT_EQ(begin, bytes.size()) << "a String array ends with NUL";
    return;
  }
  const size_t size = a.type == "Float32" || a.type == "Int32" ? 4 : 8;
  EXPECT_EQ(bytes.size() % size, 0u) << a.type;
  for (size_t i = 0; i + size <= bytes.size(); i += size) {
    if (a.type == "Float32") {
      float f;
      std::memcpy(&f, &bytes[i], 4);
      a.values.push_back(f);
    } else if (a.type == "Float64") {
      double d;
      std::memcpy(&d, &bytes[i], 8);
      a.values.push_back(d);
    } else if (a.type == "Int32") {
      int32_t n;
      std::memcpy(&n, &bytes[i], 4);
      a.values.push_back(n);
    } else {
      EXPECT_EQ(a.type, "Int64");
      int64_t n;
      std::memcpy(&n, &bytes[i], 8);
      a.values.push_back(static_cast<double>(n));
    }
  }
}

inline ParsedVtp ParseVtp(const std::string& s) {
  ParsedVtp v;
  EXPECT_EQ(s.rfind("<?xml", 0), 0u);
  const size_t file_tag = s.find("<VTKFile");
  EXPECT_NE(file_tag, std::string::npos);
  EXPECT_EQ(TagAttribute(s, file_tag, "type"), "PolyData");
  EXPECT_EQ(TagAttribute(s, file_tag, "byte_order"), "LittleEndian");
  v.header_type = TagAttribute(s, file_tag, "header_type");
  v.compressor = TagAttribute(s, file_tag, "compressor");
  const size_t piece = s.find("<Piece");
  v.points = std::stoll(TagAttribute(s, piece, "NumberOfPoints"));
  v.polys = std::stoll(TagAttribute(s, piece, "NumberOfPolys"));
  const size_t appended_at = s.find("<AppendedData");
  const size_t data_start = appended_at == std::string::npos ? std::string::npos : s.find('_', appended_at) + 1;
  std::string section;
  for (size_t pos = s.find('<', file_tag + 1); pos != std::string::npos && pos < appended_at;
       pos = s.find('<', pos + 1)) {
    for (const char* name : {"FieldData", "PointData", "CellData", "Points", "Polys"})
      if (s.compare(pos + 1, std::strlen(name), name) == 0 && !std::isalnum(s[pos + 1 + std::strlen(name)]))
        section = name;
    const bool data_array = s.compare(pos, 11, "<DataArray ") == 0, array = s.compare(pos, 7, "<Array ") == 0;
    if (!data_array && !array) continue;
    VtpArray a;
    a.type = TagAttribute(s, pos, "type");
    a.format = TagAttribute(s, pos, "format");
    if (const std::string c = TagAttribute(s, pos, "NumberOfComponents"); !c.empty()) a.components = std::stoi(c);
    if (const std::string t = TagAttribute(s, pos, "NumberOfTuples"); !t.empty()) a.tuples = std::stoll(t);
    EXPECT_EQ(array, a.type == "String") << "text is an <Array>, numbers a <DataArray>";
    const size_t tag_end = s.find('>', pos);
    if (a.format == "ascii") {
      const size_t close = s.find(array ? "</Array>" : "</DataArray>", tag_end);
      std::istringstream ss(s.substr(tag_end + 1, close - tag_end - 1));
      if (a.type == "String") {
        std::string bytes;
        int c;
        while (ss >> c) bytes += static_cast<char>(c);
        Decode(a, bytes);
      } else {
        // A Float32 is printed as the shortest text of the float: read it back as a float.
        std::string token;
        while (ss >> token)
          a.values.push_back(a.type == "Float32" ? double{std::strtof(token.c_str(), nullptr)}
                                                 : std::strtod(token.c_str(), nullptr));
      }
      EXPECT_TRUE(ss.eof()) << TagAttribute(s, pos, "Name");
    } else {
      EXPECT_EQ(a.format, "appended");
      const size_t at = data_start + std::stoull(TagAttribute(s, pos, "offset"));
      Decode(a, AppendedBytes(s, at, !v.compressor.empty(), a.header));
    }
    v.sections[section][TagAttribute(s, pos, "Name")] = a;
  }
  return v;
}

}  // namespace jointsynth::testing_vtp
