#include "voxel/base/toml_precheck.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

int ErrorLine(const std::string& text) {
  const Expected<bool> r = PrecheckTomlText(text, "x.toml");
  if (r.ok()) return 0;
  EXPECT_EQ(r.error().file, "x.toml");
  return r.error().line;
}

// The cases of toml_precheck.h, each with its expected line (0: accepted).
TEST(TomlPrecheck, NonAsciiOnlyInsideStringsAndComments) {
  const std::string e = "\xc3\xa9";  // é, U+00E9: one of the code points toml++ 3.3.0 mishandles
  EXPECT_EQ(ErrorLine("a = 1\n"), 0);
  EXPECT_EQ(ErrorLine("a = 1 # " + e + "\n"), 0);
  EXPECT_EQ(ErrorLine("# " + e + "\na = 1\n"), 0);
  EXPECT_EQ(ErrorLine("a = \"" + e + "\"\n"), 0);
  EXPECT_EQ(ErrorLine("a = '" + e + "'\n"), 0);
  EXPECT_EQ(ErrorLine("\"" + e + "\" = 1\n"), 0);                          // a quoted key
  EXPECT_EQ(ErrorLine("a = \"q\\\"" + e + "\"\n"), 0);                     // after an escaped quote
  EXPECT_EQ(ErrorLine("a = \"\"\"\n" + e + "\n\"\"\"\n"), 0);              // multi-line basic
  EXPECT_EQ(ErrorLine("a = '''\n" + e + "\n'''\n"), 0);                    // multi-line literal
  EXPECT_EQ(ErrorLine("a = 1" + e + "\n"), 1);
  EXPECT_EQ(ErrorLine("a = 1\nb = [1, " + e + "]\n"), 2);
  EXPECT_EQ(ErrorLine(e + " = 1\n"), 1);                                   // a bare key
  EXPECT_EQ(ErrorLine("a = \"x\"" + e + "\n"), 1);                         // right after a string
  EXPECT_EQ(ErrorLine("a = \"\"\"x\"\"\"\"\"" + e + "\n"), 1);             // """x""""" is `x""`
  EXPECT_EQ(ErrorLine("a = '''x'''''" + e + "\n"), 1);
  EXPECT_EQ(ErrorLine("a = \"\"\"x\\\n  \n  " + e + "\"\"\"\n"), 3);       // after a line-ending backslash
  EXPECT_EQ(ErrorLine("a = \"\"\"x\\\n  y" + e + "\"\"\"\n"), 0);          // not right after it
  EXPECT_EQ(ErrorLine("a = \"x\n" + e + "\n"), 2);                         // an unterminated string ends at its line
  EXPECT_EQ(ErrorLine("a = \"\"\"never closed " + e), 0);                  // toml++ reports it
}

// The check rejects nothing valid: every scene file in the repository passes.
TEST(TomlPrecheck, EveryBundledSceneFilePasses) {
  int n = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::filesystem::path(JOINTSYNTH_SOURCE_DIR) / "scenes")) {
    if (entry.path().extension() != ".toml") continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    const Expected<bool> r = PrecheckTomlText(text.str(), entry.path().string());
    EXPECT_TRUE(r.ok()) << r.error().ToString();
    ++n;
  }
  EXPECT_GT(n, 3);
}

}  // namespace
}  // namespace jointsynth
