// The VTK XML PolyData (.vtp), ascii DataArrays only reader of voxel/geometry/mesh_io.h (its format notes are there).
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

// One <Piece>'s data as read, before it is added to the mesh.
struct VtpPiece {
  size_t base = 0;  // the mesh's vertex count before this piece
  int64_t num_points = 0, num_polys = 0, num_strips = 0;
  int line = 0;
  std::vector<double> points;
  std::vector<std::pair<int64_t, int>> connectivity[2];  // [polys, strips]: (index, line)
  std::vector<int64_t> offsets[2];
  bool have_points = false;
};

// Reads an ascii DataArray's numbers after its opening tag, calling sink(value, integer value, line).
template <class Sink>
void ReadVtpDataArray(XmlScanner& xml, const XmlTag& tag, bool integer, const std::string& file, Sink&& sink) {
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
}

// Adds a finished <Piece>'s points and cells to mesh, checking its counts against its attributes.
void FinishVtpPiece(const VtpPiece& piece, const std::string& file, TriangleMesh* out) {
  TriangleMesh& mesh = *out;
  const size_t piece_base = piece.base;
  const int64_t piece_points = piece.num_points, piece_polys = piece.num_polys, piece_strips = piece.num_strips;
  const int piece_line = piece.line;
  const std::vector<double>& points = piece.points;
  const auto& connectivity = piece.connectivity;
  const auto& offsets = piece.offsets;
  const bool have_points = piece.have_points;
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
        // Appends only: GCC 12's -Wrestrict misfires on `"literal" + std::string` here.
        std::string message = "<";
        message.append(names[s]).append("> offset ").append(std::to_string(end)).append(" of cell ");
        message.append(std::to_string(c)).append(" is outside 0..").append(std::to_string(connectivity[s].size()));
        Fail(file, piece_line, message.append(" or decreasing"));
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
}

}  // namespace

TriangleMesh ParseVtp(std::string_view text, const std::string& file) {
  XmlScanner xml(text, file);
  TriangleMesh mesh;
  bool saw_vtkfile = false, saw_piece = false;
  std::vector<std::string> stack;  // open elements
  VtpPiece piece;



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
      if (tag->name == "Piece") FinishVtpPiece(piece, file, &mesh);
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
      piece = VtpPiece{};
      piece.base = mesh.vertices.size();
      piece.num_points = count_attribute(*tag, "NumberOfPoints");
      piece.num_polys = count_attribute(*tag, "NumberOfPolys");
      piece.num_strips = count_attribute(*tag, "NumberOfStrips");
      piece.line = tag->line;
    } else if (tag->name == "DataArray") {
      const std::string* name = tag->Attribute("Name");
      if (parent == "Points") {
        piece.have_points = true;
        piece.points.reserve(std::min<size_t>(3 * piece.num_points, text.size() / 2));
        ReadVtpDataArray(xml, *tag, false, file, [&](double v, int64_t, int) { piece.points.push_back(v); });
      } else if (parent == "Polys" || parent == "Strips") {
        const int s = parent == "Polys" ? 0 : 1;
        if (name != nullptr && *name == "connectivity") {
          ReadVtpDataArray(xml, *tag, true, file, [&](double, int64_t v, int l) { piece.connectivity[s].emplace_back(v, l); });
        } else if (name != nullptr && *name == "offsets") {
          ReadVtpDataArray(xml, *tag, true, file, [&](double, int64_t v, int) { piece.offsets[s].push_back(v); });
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

}  // namespace jointsynth::mesh_io_detail
