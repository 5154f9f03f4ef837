#include "voxel/toml/toml_precheck.h"

#include <cstddef>

namespace jointsynth {
namespace {

bool NonAscii(char c) { return static_cast<unsigned char>(c) >= 0x80; }
bool Blank(char c) { return c == ' ' || c == '\t'; }

}  // namespace

Expected<bool> PrecheckTomlText(std::string_view text, const std::string& file) {
  int line = 1;
  const size_t n = text.size();
  for (size_t i = 0; i < n; ++i) {
    if (text[i] == '\n') {
      ++line;
      continue;
    }
    if (text[i] != '\\') continue;
    size_t j = i + 1;
    while (j < n && Blank(text[j])) ++j;
    if (j >= n || (text[j] != '\n' && text[j] != '\r')) continue;
    int at = line;
    while (j < n && (Blank(text[j]) || text[j] == '\n' || text[j] == '\r')) {
      if (text[j] == '\n') ++at;
      ++j;
    }
    if (j < n && NonAscii(text[j]))
      return Error{file, at, "", "non-ASCII character right after a line-ending backslash (start the line with another character)"};
  }
  return true;
}

bool HasNonAscii(std::string_view text) {
  for (char c : text)
    if (NonAscii(c)) return true;
  return false;
}

std::string TomlAsciiStandIn(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    if (NonAscii(c)) c = '!';
  return out;
}

std::string TomlStandInMessage(std::string_view text, int line, std::string_view description) {
  size_t start = 0;
  for (int l = 1; l < line && start != std::string_view::npos; ++l) {
    start = text.find('\n', start);
    if (start != std::string_view::npos) ++start;
  }
  if (start != std::string_view::npos && line >= 1) {
    const size_t end = text.find('\n', start);
    if (HasNonAscii(text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)))
      return "non-ASCII character outside a string or a comment";
  }
  return std::string(description);
}

}  // namespace jointsynth
