// The legacy VTK (ASCII POLYDATA) reader of voxel/geometry/mesh_io.h (its format notes are there).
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

}  // namespace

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

}  // namespace jointsynth::mesh_io_detail
