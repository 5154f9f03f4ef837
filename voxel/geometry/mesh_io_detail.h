#pragma once
// Internal to voxel/geometry's mesh readers (mesh_io_*.cc): the helpers they share and one parser per
// format. Not an API: callers use voxel/geometry/mesh_io.h. Parsers throw InputError (via Fail) for
// malformed input; ParseMesh (mesh_io.cc) turns that into an Error and validates the result.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "voxel/base/error.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth::mesh_io_detail {

bool EqualsNoCase(std::string_view a, std::string_view b);
bool StartsWithNoCase(std::string_view text, std::string_view prefix);
/// A token for a message: shortened to 40 bytes, unprintable bytes escaped, in single quotes.
std::string Quote(std::string_view token);
/// Throws InputError(Error{file, line, "", message}).
[[noreturn]] void Fail(const std::string& file, int line, std::string message);

enum class NumberStatus { kOk, kNotNumber, kNonFinite, kOutOfRange };
/// Locale-independent, whole-token parses. A leading '+' is allowed.
NumberStatus ParseDouble(std::string_view token, double* value);
NumberStatus ParseInt(std::string_view token, int64_t* value);
/// The same, Fail()ing with a message naming the token.
double ToCoordinate(std::string_view token, const std::string& file, int line);
int64_t ToInteger(std::string_view token, const std::string& file, int line, const char* what);
/// A non-negative count below 2^31.
int64_t ToCount(std::string_view token, const std::string& file, int line, const char* what);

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
/// Checks an index against the vertex count; `line` is where the index was read.
int32_t CheckIndex(int64_t index, size_t num_vertices, const std::string& file, int line);
/// Fan-triangulates a polygon (indices already checked) into mesh->triangles.
void AddPolygon(const std::vector<int32_t>& poly, TriangleMesh* mesh);
/// A triangle strip's triangles (v0 v1 v2), (v2 v1 v3), (v2 v3 v4), ..., keeping one orientation.
void AddStrip(const std::vector<int32_t>& strip, TriangleMesh* mesh);
/// The checks every reader's result must pass (no triangles, non-finite vertex, all zero area).
void ValidateMesh(const TriangleMesh& mesh, const std::string& file);

// One parser per format (mesh_io_<format>.cc).
TriangleMesh ParseStl(std::string_view bytes, const std::string& file);
TriangleMesh ParseObj(std::string_view text, const std::string& file);
TriangleMesh ParsePly(std::string_view bytes, const std::string& file);
TriangleMesh ParseVtk(std::string_view text, const std::string& file);
TriangleMesh ParseVtp(std::string_view text, const std::string& file);

}  // namespace jointsynth::mesh_io_detail
