#include "voxel/segmentation/seg_script.h"

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

TEST(SegScriptTest, FormatThenParseRoundTripsEveryField) {
  SegScript s;
  s.structures = {{2, "calcaneus \"cartilage\"", {0.1, 0.2, 0.30000000000000004}, 0.35},
                  {4, "talus cartilage", {0.0, 1.0, 0.5}, 1.0}};
  SegmentationOp a;
  a.tool = SegTool::kGrowDistance;
  a.plane = SlicePlane::kSagittal;
  a.seed_ijk = {7, 8, 9};
  a.label = 4;
  a.radius_mm = 0.1 + 0.2;  // not exactly 0.3: must survive the text round trip
  a.deviation = 2.0;
  a.statistics = GrowStatistics::kMarked;
  a.window_vox = 3;
  a.overwrite = true;
  SegmentationOp b;
  b.tool = SegTool::kGrowThreshold;
  b.plane = SlicePlane::kVolume;
  b.seed_ijk = {1, 2, 3};
  b.label = 2;
  b.lower = -1e-5;
  b.upper = 12345678.9;
  SegmentationOp c;
  c.tool = SegTool::kPaint;
  c.plane = SlicePlane::kAxial;
  c.seed_ijk = {0, 0, 5};
  c.radius_mm = 3;
  s.entries = {{ScriptEntry::Kind::kApply, a, 0}, {ScriptEntry::Kind::kUndo, {}, 0},
               {ScriptEntry::Kind::kRedo, {}, 0}, {ScriptEntry::Kind::kApply, b, 0},
               {ScriptEntry::Kind::kApply, c, 0}};
  const std::string text = FormatSegScript(s);
  Expected<SegScript> back = ParseSegScript(text, "ops.toml");
  ASSERT_TRUE(back.ok()) << back.error().ToString() << "\n" << text;
  ASSERT_EQ(back->structures.size(), 2u);
  EXPECT_EQ(back->structures[0].name, "calcaneus \"cartilage\"");
  EXPECT_EQ(back->structures[0].color_rgb[2], 0.30000000000000004);
  EXPECT_EQ(back->structures[0].alpha, 0.35);
  ASSERT_EQ(back->entries.size(), 5u);
  EXPECT_EQ(back->entries[1].kind, ScriptEntry::Kind::kUndo);
  EXPECT_EQ(back->entries[2].kind, ScriptEntry::Kind::kRedo);
  const SegmentationOp& a2 = back->entries[0].op;
  EXPECT_EQ(a2.tool, a.tool);
  EXPECT_EQ(a2.plane, a.plane);
  EXPECT_EQ(a2.seed_ijk, a.seed_ijk);
  EXPECT_EQ(a2.label, a.label);
  EXPECT_EQ(a2.radius_mm, a.radius_mm);  // exact
  EXPECT_EQ(a2.statistics, a.statistics);
  EXPECT_EQ(a2.window_vox, 3);
  EXPECT_TRUE(a2.overwrite);
  const SegmentationOp& b2 = back->entries[3].op;
  EXPECT_EQ(b2.lower, b.lower);
  EXPECT_EQ(b2.upper, b.upper);
  EXPECT_EQ(b2.plane, SlicePlane::kVolume);
  EXPECT_EQ(back->entries[4].op.radius_mm, 3.0);
  // Writing the parsed script again gives the same text.
  EXPECT_EQ(FormatSegScript(*back), text);
}

TEST(SegScriptTest, LaterStructureTablesReplaceEarlierOnes) {
  const std::string text = R"(version = 1
[[structure]]
label = 3
name = "talus bone"
color = [1, 0, 0]
alpha = 0.5

[[op]]
tool = "paint"
plane = "axial"
seed = [1, 2, 3]
structure = "talus bone"

[[structure]]
label = 3
name = "talus bone"
color = [0, 0, 1]
alpha = 0.25
)";
  Expected<SegScript> s = ParseSegScript(text, "x.toml");
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  ASSERT_EQ(s->structures.size(), 1u);
  EXPECT_EQ(s->structures[0].color_rgb[2], 1.0);
  EXPECT_EQ(s->structures[0].alpha, 0.25);
  EXPECT_EQ(s->entries[0].op.label, 3);
  EXPECT_EQ(s->entries[0].line, 8);
}

TEST(SegScriptTest, WithoutStructuresTheDefaultsApply) {
  Expected<SegScript> s = ParseSegScript("version = 1\n", "x.toml");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->structures.size(), DefaultStructures().size());
  EXPECT_TRUE(s->entries.empty());
}

struct BadCase {
  const char* text;
  int line;
  const char* field;
};

TEST(SegScriptTest, ErrorsNameTheLineAndTheField) {
  const BadCase cases[] = {
      {"version = 2\n", 1, "version"},
      {"version = 1\ncolour = 3\n", 2, "colour"},
      {"version = 1\n[[op]]\ntool = \"paint\"\nplane = \"axial\"\nseed = [1, 2]\nstructure = 1\n", 5, "op[0].seed"},
      {"version = 1\n[[op]]\ntool = \"paint\"\nplane = \"axial\"\nseed = [1, 2, 3]\nstructure = 1\nradius_mm = -1\n", 7,
       "op[0].radius_mm"},
      {"version = 1\n[[op]]\ntool = \"paint\"\nplane = \"axial\"\nseed = [1, 2, 3]\nstructure = 1\ndeviation = 2\n", 7,
       "op[0].deviation"},
      {"version = 1\n[[op]]\ntool = \"fill\"\n", 3, "op[0].tool"},
      {"version = 1\n[[op]]\ntool = \"paint\"\nplane = \"axial\"\nslice = 4\nseed = [1, 2, 3]\nstructure = 1\n", 5,
       "op[0].slice"},
      {"version = 1\n[[op]]\ntool = \"undo\"\nplane = \"axial\"\n", 4, "op[0].plane"},
      {"version = 1\n[[op]]\ntool = \"paint\"\nseed = [1, 2, 3]\nstructure = 1\n", 2, "op[0].plane"},
      {"version = 1\n[[structure]]\nlabel = 0\n", 3, "structure[0].label"},
      {"version = 1\n[[structure]]\nlabel = 2\ncolor = [1, 2, 0]\n", 2, "structure[0].color"},
      {"version = 1\n[[op]]\ntool = \"paint\"\nplane = \"axial\"\nseed = [1, 2, 3]\nstructure = \"nope\"\n", 6,
       "op[0].structure"},
      {"version = 1\n[[op]\n", 2, ""},
  };
  for (const BadCase& c : cases) {
    Expected<SegScript> s = ParseSegScript(c.text, "ops.toml");
    ASSERT_FALSE(s.ok()) << c.text;
    EXPECT_EQ(s.error().file, "ops.toml");
    EXPECT_EQ(s.error().line, c.line) << c.text << s.error().ToString();
    EXPECT_EQ(s.error().field, c.field) << c.text << s.error().ToString();
  }
}

TEST(SegScriptTest, MissingFileIsAnError) {
  Expected<SegScript> s = ReadSegScript("/nonexistent/ops.toml");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().file, "/nonexistent/ops.toml");
}

// Found by tests/fuzz (the scene reader's twin, fuzz_scene): toml++ 3.3.0's undefined behaviour on
// some non-ASCII code points outside strings (voxel/toml/toml_precheck.h); the ops script shares it.
TEST(SegScriptTest, NonAsciiOutsideStringsIsALineErrorFoundByFuzzing) {
  const Expected<SegScript> bad = ParseSegScript("version = 1\n[[structure]]\nlabel = 7\xe3\x80\x81\n", "ops.toml");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().line, 3) << bad.error().ToString();
  EXPECT_NE(bad.error().message.find("non-ASCII"), std::string::npos) << bad.error().ToString();
  const Expected<SegScript> ok = ParseSegScript(
      "version = 1  # \xc2\xa7\n[[structure]]\nlabel = 7\nname = \"cartilage \xc3\xa9\xe3\x80\x81\"\n", "ops.toml");
  ASSERT_TRUE(ok.ok()) << ok.error().ToString();
  bool found = false;
  for (const Structure& s : ok->structures) found = found || (s.label == 7 && s.name == "cartilage \xc3\xa9\xe3\x80\x81");
  EXPECT_TRUE(found);
}

// Found by fuzz_seg_script: a name with a control character ("\b", a TOML escape) was accepted,
// and the formatted script did not read back. Now the name is an error naming its line and field.
TEST(SegScriptTest, ControlCharactersInANameAreAnErrorFoundByFuzzing) {
  for (const char* name : {"a\\bb", "tab\\there", "x\\u007f"}) {
    const Expected<SegScript> s =
        ParseSegScript(std::string("version = 1\n[[structure]]\nlabel = 6\nname = \"") + name + "\"\n", "ops.toml");
    ASSERT_FALSE(s.ok()) << name;
    EXPECT_EQ(s.error().field, "structure[0].name") << s.error().ToString();
  }
  Structure ok{6, "talus \xc3\xa9 2", {0.5, 0.5, 0.5}, 0.5};
  EXPECT_TRUE(ValidateStructure(ok).ok());
  const Expected<SegScript> round = ParseSegScript(FormatScriptHeader({ok}), "ops.toml");
  ASSERT_TRUE(round.ok()) << round.error().ToString();
}

}  // namespace
}  // namespace jointsynth
