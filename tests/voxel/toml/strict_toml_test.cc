#include "voxel/toml/strict_toml.h"

#include <functional>
#include <string>
#include <string_view>
#include <utility>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

const TomlFile kFile{"f.toml"};
constexpr RealCheck kPositive{[](double v) { return v > 0; }, "a number > 0"};
constexpr IntCheck kAny{[](long long) { return true; }, "an integer"};

toml::table Parse(std::string_view text) {
  Expected<toml::table> t = ParseStrictToml(text, kFile.file, "invalid TOML: ");
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().ToString());
  // Moved, not copied: a copied node has no source region, so no line for the messages.
  return t.ok() ? std::move(*t) : toml::table{};
}

/// The one-line message of the InputError `read` throws ("" when it throws none).
std::string ErrorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.error().ToString();
  }
  return "";
}

TEST(StrictToml, SyntaxErrorCarriesThePrefixAndTheLine) {
  const Expected<toml::table> t = ParseStrictToml("a = 1\nb = \n", "f.toml", "invalid TOML: ");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().file, "f.toml");
  EXPECT_EQ(t.error().line, 2);
  EXPECT_EQ(t.error().message.rfind("invalid TOML: ", 0), 0u) << t.error().message;
  const Expected<toml::table> bare = ParseStrictToml("a = 1\nb = \n", "f.toml", "");
  ASSERT_FALSE(bare.ok());
  EXPECT_EQ("invalid TOML: " + bare.error().message, t.error().message);
}

TEST(StrictToml, NonAsciiOutsideAStringIsNamedWithoutThePrefix) {
  // U+00A7 (§) is one of the code points toml++ 3.3.0 mishandles outside strings (toml_precheck.h).
  const Expected<toml::table> t = ParseStrictToml("a = 1\nby = 1\xc2\xa7\n", "f.toml", "invalid TOML: ");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().line, 2);
  EXPECT_EQ(t.error().message.rfind("non-ASCII", 0), 0u) << t.error().message;
  // Inside a string it is text like any other.
  const toml::table ok = Parse("name = \"\xc2\xa7\"\n");
  EXPECT_EQ(ok["name"].value_or(std::string()), "\xc2\xa7");
}

TEST(StrictToml, TheFirstUnknownKeyInFileOrderIsReported) {
  // toml++ iterates in key order (a before z); the file says z first.
  const toml::table t = Parse("b = 1\nz = 2\na = 3\n");
  constexpr std::string_view kKeys[] = {"b"};
  EXPECT_EQ(ErrorOf([&] { StrictTable(kFile, &t, "sec", kKeys, 1); }),
            "f.toml:2: sec.z: unknown key; expected one of: b");
}

TEST(StrictToml, AnUnknownTopLevelTableIsAnUnknownSection) {
  const toml::table t = Parse("a = 1\n\n[extra]\nx = 1\n");
  constexpr std::string_view kKeys[] = {"a", "b"};
  EXPECT_EQ(ErrorOf([&] { StrictTable(kFile, &t, "", kKeys, 1); }),
            "f.toml:3: extra: unknown section [extra]; expected one of: a, b");
  // An inline table is a key like any other.
  const toml::table inline_table = Parse("a = 1\nextra = { x = 1 }\n");
  EXPECT_EQ(ErrorOf([&] { StrictTable(kFile, &inline_table, "", kKeys, 1); }),
            "f.toml:2: extra: unknown key; expected one of: a, b");
}

TEST(StrictToml, TypedKeysSayWhatTheyExpectAndWhatTheyGot) {
  const toml::table t = Parse("s = \"x\"\nneg = -2\nbig = 1099511627776\nv = [1, 2]\nempty = \"\"\nm = \"c\"\nf = 2.5\n");
  constexpr std::string_view kKeys[] = {"s", "neg", "big", "v", "empty", "m", "f", "absent"};
  const StrictTable r(kFile, &t, "sec", kKeys, 7);
  double real = 0;
  int integer = 0;
  std::string text;
  EXPECT_EQ(ErrorOf([&] { r.Real("s", real, kPositive); }), "f.toml:1: sec.s: expected a number > 0, got a string (\"x\")");
  EXPECT_EQ(ErrorOf([&] { r.Real("neg", real, kPositive); }), "f.toml:2: sec.neg: expected a number > 0, got -2");
  EXPECT_EQ(ErrorOf([&] { r.Integer("big", integer, kAny); }),
            "f.toml:3: sec.big: expected an integer that fits in 32 bits, got 1099511627776");
  EXPECT_EQ(ErrorOf([&] { r.Integer("f", integer, kAny); }), "f.toml:7: sec.f: expected an integer, got a float (2.5)");
  EXPECT_EQ(ErrorOf([&] { (void)ToVec3(kFile, *r.Take("v"), r.Field("v")); }), "f.toml:4: sec.v: expected 3 numbers, got 2");
  EXPECT_EQ(ErrorOf([&] { r.String("empty", text); }), "f.toml:5: sec.empty: expected a non-empty string, got \"\"");
  EXPECT_EQ(ErrorOf([&] { r.Real("absent", real, kPositive, Need::kRequired); }),
            "f.toml:7: sec.absent: missing; expected a number > 0");
  enum class Letter { kA, kB };
  constexpr std::pair<std::string_view, Letter> kNames[] = {{"a", Letter::kA}, {"b", Letter::kB}};
  Letter letter = Letter::kA;
  EXPECT_EQ(ErrorOf([&] { r.Enum("m", letter, kNames); }), "f.toml:6: sec.m: expected \"a\" or \"b\", got \"c\"");
  // An integer is accepted where a number is expected; an absent optional key keeps the default.
  real = 7;
  r.Real("absent", real, kPositive);
  EXPECT_EQ(real, 7);
  r.Real("f", real, kPositive);
  EXPECT_EQ(real, 2.5);
}

TEST(TomlValues, QuoteEscapesWhatABasicStringMustEscape) {
  EXPECT_EQ(TomlQuote("plain"), "\"plain\"");
  EXPECT_EQ(TomlQuote("a\"b\\c\n\t\r\x01\x7f"), "\"a\\\"b\\\\c\\n\\t\\r\\u0001\\u007f\"");
  EXPECT_EQ(IndexField("body", 2), "body[2]");
}

}  // namespace
}  // namespace jointsynth
