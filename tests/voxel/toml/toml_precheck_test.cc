#include "voxel/toml/toml_precheck.h"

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

// The line-ending backslash case of toml_precheck.h, with its expected line (0: accepted).
TEST(TomlPrecheck, NonAsciiRightAfterALineEndingBackslashIsRefused) {
  const std::string e = "\xc3\xa9";  // é, U+00E9: one of the code points toml++ 3.3.0 mishandles
  EXPECT_EQ(ErrorLine("a = 1 # " + e + "\n"), 0);
  EXPECT_EQ(ErrorLine("a = \"\"\"\n" + e + "\n\"\"\"\n"), 0);
  EXPECT_EQ(ErrorLine("a = \"\"\"x\\\n  \n  " + e + "\"\"\"\n"), 3);
  EXPECT_EQ(ErrorLine("a = \"\"\"x\\  \r\n" + e + "\"\"\"\n"), 2);
  EXPECT_EQ(ErrorLine("a = \"\"\"x\\\n  y" + e + "\"\"\"\n"), 0);  // not right after it
  EXPECT_EQ(ErrorLine("a = \"x\\" + e + "\"\n"), 0);                  // a backslash not at a line's end
}

TEST(TomlPrecheck, StandInReplacesEveryNonAsciiByteAndKeepsTheLines) {
  const std::string text = "a = \"\xc3\xa9\xe3\x80\x81\"\n# \xc2\xa7\nb = 1\n";
  EXPECT_TRUE(HasNonAscii(text));
  EXPECT_FALSE(HasNonAscii("a = 1\n# plain\n"));
  EXPECT_EQ(TomlAsciiStandIn(text), "a = \"!!!!!\"\n# !!\nb = 1\n");
  EXPECT_FALSE(HasNonAscii(TomlAsciiStandIn(text)));
  // The message names the non-ASCII character when the failing line holds one.
  EXPECT_EQ(TomlStandInMessage(text, 2, "expected x"), "non-ASCII character outside a string or a comment");
  EXPECT_EQ(TomlStandInMessage(text, 3, "expected x"), "expected x");
  EXPECT_EQ(TomlStandInMessage(text, 9, "expected x"), "expected x");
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
