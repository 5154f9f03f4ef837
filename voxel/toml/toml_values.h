#pragma once
// What a TOML value must be, and how a string is spelt, without toml++: the vocabulary a strict
// reader (strict_toml.h) and a writer of the same format share (sim/scene's scene-file sections are
// one key list for both directions).

#include <cstddef>
#include <span>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace jointsynth {

/// A check on a number: a predicate and the words for what it expects ("expected a number > 0").
struct RealCheck {
  bool (*ok)(double);
  const char* expected;
};
struct IntCheck {
  bool (*ok)(long long);
  const char* expected;
};
inline constexpr RealCheck kAnyReal{[](double) { return true; }, "a number"};

/// Whether a key must be given (a missing required key is an error naming it).
enum class Need { kOptional, kRequired };

/// The spellings of an enum's values in a file, e.g. {{"thesis", Method::kThesis}, ...}.
template <class E>
using Names = std::span<const std::pair<std::string_view, E>>;

/// `s` as a TOML basic string: quoted, with `"`, `\` and control characters escaped.
std::string TomlQuote(std::string_view s);

/// The longest body name a scene takes (bytes).
inline constexpr std::size_t kMaxNameBytes = 128;
/// nullopt when `name` is a usable name: 1 … kMaxNameBytes bytes, none of them a control character
/// (a newline, tab, NUL, DEL, ...: names are written into comments, captions, CSV and page titles);
/// else the message, which shows the name quoted and escaped.
std::optional<std::string> CheckName(std::string_view name);

/// `text` for a TOML comment: every control character but tab escaped as \uXXXX, so that a comment
/// never ends early (a newline would start a new line of TOML) and holds nothing TOML forbids there.
std::string TomlCommentText(std::string_view text);

/// "field[i]": the i-th element of an array in a dotted key path.
std::string IndexField(const std::string& field, std::size_t i);

}  // namespace jointsynth
