#pragma once
// The strict TOML reader that scene files (sim/scene/scene_file.h) and segmentation ops scripts
// (voxel/segmentation/seg_script.h) share: one guarded parse, line numbers for messages, typed
// getters whose errors print as one line naming the file, line and field
//   scenes/x.toml:14: body[1].center_mm: expected 3 numbers, got 2
// and a table reader that rejects any key not in its list (docs/development.md: an unknown key is an error,
// not a silent default). Errors are thrown as InputError inside a reader and returned as an Error
// by its public function.
//
// Numbers: an integer is accepted where a float is expected, never the other way round; inf and nan
// are rejected.
//
// Debian's tomlplusplus::tomlplusplus target defines TOML_HEADER_ONLY=0 and TOML_SHARED_LIB=1 (the
// compiled libtomlplusplus.so). toml++ is compiled header-only here instead, so that no reader depends
// on that library's ABI; every file that reads TOML includes toml++ through this header, so all of
// them see the same configuration.

#undef TOML_SHARED_LIB
#define TOML_SHARED_LIB 0
#undef TOML_HEADER_ONLY
#define TOML_HEADER_ONLY 1
#undef TOML_ENABLE_FORMATTERS
#define TOML_ENABLE_FORMATTERS 0
#include <toml++/toml.h>

#include <algorithm>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include <Eigen/Core>

#include "voxel/base/error.h"
#include "voxel/toml/toml_values.h"

namespace jointsynth {

/// Parses `text`, guarded by the pre-check of toml_precheck.h (toml++ 3.3.0 has undefined behaviour
/// on some non-ASCII text outside strings). A syntax error is Error{file, line, "", syntax_prefix +
/// toml++'s description}; a non-ASCII character outside a string or a comment is named as such,
/// without the prefix.
Expected<toml::table> ParseStrictToml(std::string_view text, const std::string& file, std::string_view syntax_prefix);

/// The file being read, as the user named it (relative stays relative): what every message names.
struct TomlFile {
  std::string file;
};

int LineOf(const toml::node& node);
int LineOf(const toml::key& key);

/// Throws InputError(Error{file, line, field, message}).
[[noreturn]] void FailAt(const TomlFile& file, int line, std::string field, std::string message);

/// What a node is, for "expected ..., got <this>": "a string (\"x\")", "an integer (3)", "a float
/// (2.5)", "a boolean (true)", "an empty array", "an array of 2", "a table", ...
std::string DescribeNode(const toml::node& node);

// Node → value. `field` is the node's dotted path; each fails with "expected <what>, got <this>".
double ToReal(const TomlFile& file, const toml::node& node, const std::string& field, RealCheck check = kAnyReal);
int ToInt(const TomlFile& file, const toml::node& node, const std::string& field, IntCheck check);
bool ToBool(const TomlFile& file, const toml::node& node, const std::string& field);
const std::string& ToString(const TomlFile& file, const toml::node& node, const std::string& field,
                            std::string_view expected = "a string");
const toml::table& ToTable(const TomlFile& file, const toml::node& node, const std::string& field,
                           std::string_view expected = "a table");
/// An array of exactly `n` elements; `what` names them in the message ("numbers").
const toml::array& ToArray(const TomlFile& file, const toml::node& node, const std::string& field, std::size_t n,
                           std::string_view what);
Eigen::Vector3d ToVec3(const TomlFile& file, const toml::node& node, const std::string& field, RealCheck each = kAnyReal);
Eigen::Vector3i ToInt3(const TomlFile& file, const toml::node& node, const std::string& field, IntCheck each);

/// One TOML table (or an absent one: every key takes its default), strict about its keys.
class StrictTable {
 public:
  /// `keys` lists every key the table may hold; the first other key in file order is an error, raised
  /// here ("unknown section [x]" for a [table] at the top level, `path` empty). `line` is reported for
  /// missing keys.
  StrictTable(const TomlFile& file, const toml::table* table, std::string path, std::span<const std::string_view> keys,
              int line);

  const toml::table* table() const { return table_; }
  /// `key`'s dotted path ("motion.by").
  std::string Field(std::string_view key) const;
  /// The node for `key` (which must be in the key list), or null when the file does not give it.
  const toml::node* Take(std::string_view key) const;
  /// The line of `key`'s value, or of the table when it is absent.
  int Line(std::string_view key) const;
  int line() const { return line_; }
  [[noreturn]] void FailKey(std::string_view key, std::string message) const;
  [[noreturn]] void FailMissing(std::string_view key, std::string_view expected) const;

  // The typed keys: `out` keeps its value (the default) when the key is absent and not required.
  void Real(std::string_view key, double& out, RealCheck check = kAnyReal, Need need = Need::kOptional) const;
  void Integer(std::string_view key, int& out, IntCheck check, Need need = Need::kOptional) const;
  void Bool(std::string_view key, bool& out) const;
  /// A non-empty string.
  void String(std::string_view key, std::string& out, Need need = Need::kOptional) const;
  /// One of `names` (a string).
  template <class E>
  void Enum(std::string_view key, E& out, std::type_identity_t<Names<E>> names) const {
    const toml::node* node = Take(key);
    if (!node) return;
    std::string expected;
    for (const auto& [name, value] : names) expected += (expected.empty() ? "" : " or ") + TomlQuote(name);
    const std::string& text = ToString(file_, *node, Field(key), expected);
    for (const auto& [name, value] : names)
      if (name == text) {
        out = value;
        return;
      }
    FailKey(key, "expected " + expected + ", got " + TomlQuote(text));
  }

 private:
  const TomlFile& file_;
  const toml::table* table_;
  std::string path_;
  std::span<const std::string_view> keys_;
  int line_;
};

}  // namespace jointsynth
