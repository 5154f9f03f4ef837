#include "voxel/toml/toml_values.h"

#include <cstdio>

namespace jointsynth {

std::string TomlQuote(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::optional<std::string> CheckName(std::string_view name) {
  if (name.empty()) return std::string("expected a non-empty name");
  if (name.size() > kMaxNameBytes)
    return "expected a name of at most " + std::to_string(kMaxNameBytes) + " bytes, got " +
           std::to_string(name.size());
  for (const char c : name)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return "expected a name without control characters (newline, tab, ...), got " + TomlQuote(name);
  return std::nullopt;
}

std::string TomlCommentText(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

std::string IndexField(const std::string& field, std::size_t i) { return field + "[" + std::to_string(i) + "]"; }

}  // namespace jointsynth
