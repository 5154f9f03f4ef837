#include "voxel/base/toml_precheck.h"

#include <cstddef>

namespace jointsynth {
namespace {

bool NonAscii(char c) { return static_cast<unsigned char>(c) >= 0x80; }
bool StartsWith(std::string_view text, size_t i, std::string_view what) {
  return text.substr(i, what.size()) == what;
}
// After a multi-line string's closing delimiter at i: TOML lets up to two more quotes stand next to
// it (they belong to the content: """a""""" is `a""`).
size_t AfterClosing(std::string_view text, size_t i, char quote) {
  i += 3;
  for (int extra = 0; extra < 2 && i < text.size() && text[i] == quote; ++extra) ++i;
  return i;
}

}  // namespace

Expected<bool> PrecheckTomlText(std::string_view text, const std::string& file) {
  int line = 1;
  const auto fail = [&](const char* what) {
    return Error{file, line, "", what};
  };
  size_t i = 0;
  const size_t n = text.size();
  while (i < n) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (c == '#') {  // a comment: anything up to the end of the line
      while (i < n && text[i] != '\n') ++i;
    } else if (StartsWith(text, i, "\"\"\"")) {  // multi-line basic string
      i += 3;
      while (i < n && !StartsWith(text, i, "\"\"\"")) {
        if (text[i] == '\\' && i + 1 < n) {
          size_t j = i + 1;
          while (j < n && (text[j] == ' ' || text[j] == '\t')) ++j;
          if (j < n && (text[j] == '\n' || text[j] == '\r')) {  // a line-ending backslash
            while (j < n && (text[j] == ' ' || text[j] == '\t' || text[j] == '\n' || text[j] == '\r')) {
              if (text[j] == '\n') ++line;
              ++j;
            }
            if (j < n && NonAscii(text[j]))
              return fail("non-ASCII character after a line-ending backslash (write it on the next line's start as an escape)");
            i = j;
            continue;
          }
          i += 2;  // an escape: the backslash and the character after it
          continue;
        }
        if (text[i] == '\n') ++line;
        ++i;
      }
      i = AfterClosing(text, i, '"');
    } else if (StartsWith(text, i, "'''")) {  // multi-line literal string
      i += 3;
      while (i < n && !StartsWith(text, i, "'''")) {
        if (text[i] == '\n') ++line;
        ++i;
      }
      i = AfterClosing(text, i, '\'');
    } else if (c == '"' || c == '\'') {  // one-line string (ends at its quote or, invalid, at the line's end)
      ++i;
      while (i < n && text[i] != c && text[i] != '\n') {
        if (c == '"' && text[i] == '\\' && i + 1 < n && text[i + 1] != '\n') ++i;
        ++i;
      }
      if (i < n && text[i] == c) ++i;
    } else if (NonAscii(c)) {
      return fail("non-ASCII character outside a string or a comment");
    } else {
      ++i;
    }
  }
  return true;
}

}  // namespace jointsynth
