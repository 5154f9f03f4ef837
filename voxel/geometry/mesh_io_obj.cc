// The OBJ reader of voxel/geometry/mesh_io.h (its format notes are there).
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

}  // namespace jointsynth::mesh_io_detail
