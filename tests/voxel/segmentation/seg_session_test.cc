#include "voxel/segmentation/seg_session.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "voxel/segmentation/segmentation_io.h"
#include "voxel/segmentation/slice_display.h"

namespace jointsynth {
namespace {

ScalarImage NoisyImage() {
  ScalarImage image;
  image.geometry.dims = {32, 28, 20};
  image.geometry.spacing_mm = {0.8, 0.8, 1.2};
  image.data.resize(image.geometry.size());
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 8.0);
  const ImageGeometry& g = image.geometry;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i)
        image.at(i, j, k) = static_cast<float>((i < 16 ? 100.0 : 200.0) + (j > 20 ? 50.0 : 0.0) + noise(rng));
  return image;
}

LabelImage Empty(const ScalarImage& image) {
  LabelImage l;
  l.geometry = image.geometry;
  l.data.assign(image.data.size(), 0);
  return l;
}

// A random interactive session: ops of every tool and plane, undos, redos and colour changes.
void RandomSession(SegSession& session, uint32_t seed, int steps) {
  std::mt19937 rng(seed);
  const Eigen::Vector3i dims = session.image().geometry.dims;
  std::uniform_int_distribution<int> pick(0, 9);
  for (int n = 0; n < steps; ++n) {
    const int what = pick(rng);
    if (what == 0) {
      session.Undo();
    } else if (what == 1) {
      session.Redo();
    } else if (what == 2) {
      Structure s = session.structures()[rng() % session.structures().size()];
      s.color_rgb[rng() % 3] = (rng() % 101) / 100.0;
      s.alpha = (rng() % 11) / 10.0;
      ASSERT_TRUE(session.SetStructure(s).ok());
    } else {
      SegmentationOp op;
      op.tool = static_cast<SegTool>(rng() % 4);
      op.plane = static_cast<SlicePlane>(rng() % 4);
      op.seed_ijk = {static_cast<int>(rng() % dims.x()), static_cast<int>(rng() % dims.y()),
                     static_cast<int>(rng() % dims.z())};
      op.label = static_cast<uint16_t>(1 + rng() % 4);
      op.radius_mm = 0.5 + (rng() % 50) / 10.0;
      op.deviation = (rng() % 40) / 10.0;
      op.statistics = rng() % 3 == 0 ? GrowStatistics::kMarked : GrowStatistics::kWindow;
      op.window_vox = static_cast<int>(rng() % 4);
      op.lower = 90.0 + rng() % 50;
      op.upper = op.lower + rng() % 120;
      op.overwrite = rng() % 4 == 0;
      // kMarked on a structure with no voxels yet fails; that op is not journaled.
      (void)session.Apply(op);
    }
  }
}

TEST(SegSessionTest, UndoAndRedoRestoreEveryState) {
  SegSession s(NoisyImage(), Empty(NoisyImage()), DefaultStructures());
  std::vector<std::vector<uint16_t>> states = {s.labels().data};
  for (int n = 0; n < 6; ++n) {
    SegmentationOp op;
    op.tool = n % 2 ? SegTool::kPaint : SegTool::kGrowThreshold;
    op.plane = static_cast<SlicePlane>(n % 4);
    op.seed_ijk = {4 + 4 * n, 10, 5 + n};
    op.label = static_cast<uint16_t>(1 + n % 3);
    op.radius_mm = 3.0;
    op.lower = 80, op.upper = 130;
    ASSERT_TRUE(s.Apply(op).ok());
    states.push_back(s.labels().data);
  }
  for (int n = 5; n >= 0; --n) {
    ASSERT_TRUE(s.Undo());
    EXPECT_EQ(s.labels().data, states[n]) << n;
  }
  EXPECT_FALSE(s.Undo());
  for (int n = 1; n <= 6; ++n) {
    ASSERT_TRUE(s.Redo());
    EXPECT_EQ(s.labels().data, states[n]) << n;
  }
  EXPECT_FALSE(s.Redo());
  // A new op after an undo clears the redo stack.
  ASSERT_TRUE(s.Undo());
  SegmentationOp op;
  op.seed_ijk = {1, 1, 1};
  ASSERT_TRUE(s.Apply(op).ok());
  EXPECT_FALSE(s.CanRedo());
}

TEST(SegSessionTest, ScriptedReplayEqualsTheInteractiveSessionByteForByte) {
  const std::string dir = (std::filesystem::path(JOINTSYNTH_BINARY_DIR) / "test_out" / "seg_session").string();
  std::filesystem::create_directories(dir);
  const std::string log = dir + "/ops.toml";
  for (uint32_t seed : {1u, 2u, 3u}) {
    SegSession live(NoisyImage(), Empty(NoisyImage()), DefaultStructures());
    ASSERT_TRUE(live.OpenOpsLog(log, /*overwrite=*/true).ok());
    RandomSession(live, seed, 60);
    int64_t marked = 0;
    for (uint16_t l : live.labels().data) marked += l != 0;
    ASSERT_GT(marked, 0);  // the session did something

    // Replay the log file written as the session went (the studio's --ops-log).
    Expected<SegScript> script = ReadSegScript(log);
    ASSERT_TRUE(script.ok()) << script.error().ToString();
    SegSession replay(NoisyImage(), Empty(NoisyImage()), script->structures);
    ASSERT_TRUE(replay.Replay(*script, log).ok());
    EXPECT_EQ(replay.labels().data, live.labels().data);
    EXPECT_EQ(FormatSegNrrd(replay.labels(), replay.structures()), FormatSegNrrd(live.labels(), live.structures()));
    // The journal formats to a script that replays the same way.
    Expected<SegScript> again = ParseSegScript(FormatSegScript(live.journal()), "journal");
    ASSERT_TRUE(again.ok());
    SegSession replay2(NoisyImage(), Empty(NoisyImage()), again->structures);
    ASSERT_TRUE(replay2.Replay(*again, "journal").ok());
    EXPECT_EQ(replay2.labels().data, live.labels().data);
  }
  SegSession other(NoisyImage(), Empty(NoisyImage()), DefaultStructures());
  EXPECT_FALSE(other.OpenOpsLog(log, /*overwrite=*/false).ok());  // never overwrite silently
}

TEST(SegSessionTest, ReplayErrorsNameTheEntry) {
  Expected<SegScript> script = ParseSegScript(
      "version = 1\n[[op]]\ntool = \"paint\"\nplane = \"axial\"\nseed = [99, 0, 0]\nstructure = 1\n", "ops.toml");
  ASSERT_TRUE(script.ok());
  SegSession s(NoisyImage(), Empty(NoisyImage()), script->structures);
  Expected<bool> r = s.Replay(*script, "ops.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().ToString(), "ops.toml:2: op[0].seed: index 99 on axis 0 is outside [0, 31]");
}

TEST(SegSessionTest, OpRequestsAreValidated) {
  SegSession s(NoisyImage(), Empty(NoisyImage()), DefaultStructures());
  Expected<SegmentationOp> op = s.ParseOpRequest(
      R"({"tool":"grow","plane":"sagittal","structure":4,"view":"sagittal","slice":5,"u":3,"v":0,"deviation":2.5,"statistics":"window","window":1})");
  ASSERT_TRUE(op.ok()) << op.error().ToString();
  EXPECT_EQ(op->seed_ijk, SliceToIndex(s.image().geometry, SlicePlane::kSagittal, 5, 3, 0));
  EXPECT_EQ(op->seed_ijk, Eigen::Vector3i(5, 3, 19));
  EXPECT_EQ(op->deviation, 2.5);
  EXPECT_EQ(op->window_vox, 1);
  op = s.ParseOpRequest(R"({"tool":"paint","plane":"3d","structure":1,"seed":[31,27,19],"radius_mm":2})");
  ASSERT_TRUE(op.ok()) << op.error().ToString();
  EXPECT_EQ(op->plane, SlicePlane::kVolume);

  const std::pair<const char*, const char*> bad[] = {
      {"", ""},
      {"{", ""},
      {"[1,2]", ""},
      {R"({"tool":"paint","plane":"axial","structure":1,"seed":[32,0,0]})", "seed"},
      {R"({"tool":"paint","plane":"axial","structure":1,"seed":[-1,0,0]})", "seed"},
      {R"({"tool":"paint","plane":"axial","structure":1,"seed":[1.5,0,0]})", "seed"},
      {R"({"tool":"paint","plane":"axial","structure":1,"seed":[1,0]})", "seed"},
      {R"({"tool":"paint","plane":"axial","structure":0,"seed":[1,0,0]})", "structure"},
      {R"({"tool":"paint","plane":"axial","structure":70000,"seed":[1,0,0]})", "structure"},
      {R"({"tool":"paint","plane":"axial","structure":1,"seed":[1,0,0],"radius_mm":-2})", "radius_mm"},
      {R"({"tool":"paint","plane":"axial","structure":1,"seed":[1,0,0],"radius_mm":"2"})", "radius_mm"},
      {R"({"tool":"paint","plane":"axial","structure":1,"seed":[1,0,0],"evil":1})", "evil"},
      {R"({"tool":"fill","plane":"axial","structure":1,"seed":[1,0,0]})", "tool"},
      {R"({"tool":"paint","plane":"oblique","structure":1,"seed":[1,0,0]})", "plane"},
      {R"({"tool":"paint","plane":"axial","structure":1,"view":"axial","slice":20,"u":0,"v":0})", "slice"},
      {R"({"tool":"paint","plane":"axial","structure":1,"view":"axial","slice":2,"u":0,"v":28})", "v"},
      {R"({"tool":"paint","plane":"axial","structure":1,"view":"3d","slice":2,"u":0,"v":0})", "view"},
      {R"({"tool":"paint","plane":"axial","structure":1,"view":"axial","slice":2,"u":0})", "v"},
      {R"({"tool":"grow_threshold","plane":"axial","structure":1,"seed":[1,0,0],"lower":5,"upper":1})", "lower"},
      {R"({"tool":"paint","plane":"axial","structure":1,"seed":[1,0,0],"overwrite":1})", "overwrite"},
      {R"({"tool":"paint","plane":"axial","structure":1,"seed":[99999999999999999999,0,0]})", "seed"},
  };
  for (const auto& [body, field] : bad) {
    Expected<SegmentationOp> r = s.ParseOpRequest(body);
    ASSERT_FALSE(r.ok()) << body;
    EXPECT_EQ(r.error().field, field) << body << " → " << r.error().ToString();
  }
  Expected<Structure> st = s.ParseStructureRequest(R"({"label":4,"color":[0,0.5,1],"alpha":0.3})");
  ASSERT_TRUE(st.ok()) << st.error().ToString();
  EXPECT_EQ(st->name, "talus cartilage");
  EXPECT_FALSE(s.ParseStructureRequest(R"({"label":4,"alpha":3})").ok());
  EXPECT_FALSE(s.ParseStructureRequest(R"({"label":40,"alpha":0.3})").ok());  // new label needs a name
}

}  // namespace
}  // namespace jointsynth
