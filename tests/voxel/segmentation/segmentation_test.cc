#include "voxel/segmentation/segmentation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

namespace jointsynth {
namespace {

// A synthetic "joint": background 100, a bone ball (value 300, r ≤ 9) and a cartilage shell around
// it (value 200, 9 < r ≤ 16), plus Gaussian noise σ = 10 from a fixed seed. True labels: 1 bone,
// 2 cartilage.
constexpr uint16_t kBone = 1, kCartilage = 2;
struct Phantom {
  ScalarImage image;
  LabelImage truth;
};

Phantom MakePhantom(double noise_sigma = 10.0) {
  Phantom p;
  ImageGeometry g;
  g.dims = {48, 48, 40};
  g.spacing_mm = {1.0, 1.0, 1.0};
  p.image.geometry = p.truth.geometry = g;
  p.image.data.resize(g.size());
  p.truth.data.resize(g.size());
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, noise_sigma);
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const double r = std::sqrt((i - 24.0) * (i - 24.0) + (j - 24.0) * (j - 24.0) + (k - 20.0) * (k - 20.0));
        double value = 100.0;
        uint16_t label = 0;
        if (r <= 9.0) value = 300.0, label = kBone;
        else if (r <= 16.0) value = 200.0, label = kCartilage;
        p.image.at(i, j, k) = static_cast<float>(value + noise(rng));
        p.truth.at(i, j, k) = label;
      }
  return p;
}

LabelImage Empty(const ScalarImage& image) {
  LabelImage l;
  l.geometry = image.geometry;
  l.data.assign(image.data.size(), 0);
  return l;
}

// Restrict a label map to one slice (everything else 0), for per-slice Dice.
LabelImage InSlice(const LabelImage& labels, SlicePlane plane, int index) {
  LabelImage out = labels;
  const int axis = FixedAxis(plane);
  const ImageGeometry& g = labels.geometry;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i)
        if (Eigen::Vector3i(i, j, k)[axis] != index) out.at(i, j, k) = 0;
  return out;
}

// Brute-force reference for the growers: label propagation by repeated full sweeps until nothing
// changes (no queue, no stack), with the same acceptance rule written out independently.
std::set<int64_t> ReferenceGrow(const ScalarImage& image, const LabelImage& labels, const SegmentationOp& op,
                                double lo, double hi) {
  const ImageGeometry& g = image.geometry;
  const int fixed = FixedAxis(op.plane);
  auto ok = [&](const Eigen::Vector3i& p) {
    if (fixed >= 0 && p[fixed] != op.seed_ijk[fixed]) return false;
    const double x = image.at(p.x(), p.y(), p.z());
    const uint16_t l = labels.at(p.x(), p.y(), p.z());
    if (!op.overwrite && l != 0 && l != op.label) return false;
    if (op.tool == SegTool::kGrowDistance) {
      const Eigen::Vector3d d = (p - op.seed_ijk).cast<double>().cwiseProduct(g.spacing_mm);
      if (d.norm() > op.radius_mm + 1e-9) return false;
    }
    return x >= lo && x <= hi;
  };
  std::vector<uint8_t> in(g.size(), 0);
  if (!ok(op.seed_ijk)) return {};
  in[g.LinearIndex(op.seed_ijk.x(), op.seed_ijk.y(), op.seed_ijk.z())] = 1;
  for (bool changed = true; changed;) {
    changed = false;
    for (int k = 0; k < g.dims.z(); ++k)
      for (int j = 0; j < g.dims.y(); ++j)
        for (int i = 0; i < g.dims.x(); ++i) {
          const int64_t v = g.LinearIndex(i, j, k);
          if (in[v]) continue;
          const Eigen::Vector3i p(i, j, k);
          if (!ok(p)) continue;
          for (int a = 0; a < 3; ++a)
            for (int s : {-1, 1}) {
              Eigen::Vector3i q = p;
              q[a] += s;
              if (q[a] < 0 || q[a] >= g.dims[a]) continue;
              if (in[g.LinearIndex(q.x(), q.y(), q.z())]) {
                in[v] = 1;
                changed = true;
              }
            }
        }
  }
  std::set<int64_t> out;
  for (int64_t v = 0; v < g.size(); ++v)
    if (in[v]) out.insert(v);
  return out;
}

TEST(SegmentationTest, PlaneNamesRoundTrip) {
  for (SlicePlane p : {SlicePlane::kSagittal, SlicePlane::kCoronal, SlicePlane::kAxial, SlicePlane::kVolume}) {
    SlicePlane q;
    ASSERT_TRUE(ParseSlicePlane(ToString(p), &q));
    EXPECT_EQ(p, q);
  }
  SlicePlane q;
  EXPECT_FALSE(ParseSlicePlane("oblique", &q));
  EXPECT_EQ(FixedAxis(SlicePlane::kSagittal), 0);
  EXPECT_EQ(FixedAxis(SlicePlane::kCoronal), 1);
  EXPECT_EQ(FixedAxis(SlicePlane::kAxial), 2);
  EXPECT_EQ(FixedAxis(SlicePlane::kVolume), -1);
}

TEST(SegmentationTest, PaintCountsLatticePointsInTheDisc) {
  ScalarImage image;
  image.geometry.dims = {21, 21, 21};
  image.data.assign(image.geometry.size(), 0.0f);
  LabelImage labels = Empty(image);
  SegmentationOp op;
  op.tool = SegTool::kPaint;
  op.seed_ijk = {10, 10, 10};
  op.radius_mm = 2.0;
  // Lattice points with x² + y² ≤ 4: 13; with x² + y² + z² ≤ 4: 33.
  for (SlicePlane p : {SlicePlane::kSagittal, SlicePlane::kCoronal, SlicePlane::kAxial}) {
    op.plane = p;
    LabelImage l = labels;
    Expected<SegmentationResult> r = ApplySegmentation(image, l, op);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->changed_voxels, 13) << ToString(p);
    EXPECT_FALSE(r->unmarked);
  }
  op.plane = SlicePlane::kVolume;
  Expected<SegmentationResult> r = ApplySegmentation(image, labels, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->changed_voxels, 33);
}

TEST(SegmentationTest, PaintUsesThePhysicalSpacing) {
  ScalarImage image;
  image.geometry.dims = {21, 21, 5};
  image.geometry.spacing_mm = {0.5, 1.0, 3.0};
  image.data.assign(image.geometry.size(), 0.0f);
  LabelImage labels = Empty(image);
  SegmentationOp op;
  op.tool = SegTool::kPaint;
  op.plane = SlicePlane::kAxial;
  op.seed_ijk = {10, 10, 2};
  op.radius_mm = 1.0;
  // (di/2)² + dj² ≤ 1: dj = 0 gives di ∈ [−2, 2] (5), dj = ±1 gives di = 0 (2): 7 voxels.
  Expected<SegmentationResult> r = ApplySegmentation(image, labels, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->changed_voxels, 7);
  EXPECT_EQ(labels.at(12, 10, 2), 1);
  EXPECT_EQ(labels.at(13, 10, 2), 0);
  EXPECT_EQ(labels.at(10, 11, 2), 1);
  EXPECT_EQ(labels.at(11, 11, 2), 0);
  // In 3D the k neighbours are 3 mm away: none within 1 mm.
  op.plane = SlicePlane::kVolume;
  LabelImage l3 = Empty(image);
  r = ApplySegmentation(image, l3, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->changed_voxels, 7);
}

TEST(SegmentationTest, ClickingAMarkedVoxelUnmarksAndLeavesOthersAlone) {
  ScalarImage image;
  image.geometry.dims = {20, 20, 3};
  image.data.assign(image.geometry.size(), 5.0f);
  LabelImage labels = Empty(image);
  labels.at(10, 12, 1) = 3;  // another structure inside the brush
  SegmentationOp op;
  op.tool = SegTool::kPaint;
  op.plane = SlicePlane::kAxial;
  op.seed_ijk = {10, 10, 1};
  op.radius_mm = 3.0;
  op.label = 2;
  Expected<SegmentationResult> r = ApplySegmentation(image, labels, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(labels.at(10, 12, 1), 3) << "other structure overwritten without overwrite";
  const int64_t marked = r->changed_voxels;
  EXPECT_EQ(marked, 29 - 1);  // x² + y² ≤ 9 has 29 lattice points, one of them is label 3
  // Same click again: the seed has label 2, so the op unmarks its region.
  r = ApplySegmentation(image, labels, op);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->unmarked);
  EXPECT_EQ(r->changed_voxels, marked);
  EXPECT_EQ(labels.at(10, 12, 1), 3);
  for (int64_t v = 0; v < image.geometry.size(); ++v) EXPECT_NE(labels.data[v], 2);
  // With overwrite the other structure is relabelled.
  op.overwrite = true;
  r = ApplySegmentation(image, labels, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->changed_voxels, 29);
  EXPECT_EQ(labels.at(10, 12, 1), 2);
  // Unmarking never relabels another structure, even with overwrite.
  labels.at(10, 13, 1) = 4;
  r = ApplySegmentation(image, labels, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(labels.at(10, 13, 1), 4);
}

TEST(SegmentationTest, OtherStructuresAreWallsForTheGrowers) {
  // A uniform image split by a wall of label 3 at i = 10: growth stops there unless overwrite.
  ScalarImage image;
  image.geometry.dims = {20, 8, 1};
  image.data.assign(image.geometry.size(), 1.0f);
  LabelImage labels = Empty(image);
  for (int j = 0; j < 8; ++j) labels.at(10, j, 0) = 3;
  SegmentationOp op;
  op.tool = SegTool::kGrowThreshold;
  op.plane = SlicePlane::kAxial;
  op.seed_ijk = {2, 2, 0};
  op.lower = 0.5;
  op.upper = 1.5;
  op.label = 1;
  LabelImage l = labels;
  Expected<SegmentationResult> r = ApplySegmentation(image, l, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->changed_voxels, 10 * 8);
  EXPECT_EQ(l.at(15, 2, 0), 0);
  op.overwrite = true;
  l = labels;
  r = ApplySegmentation(image, l, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->changed_voxels, 20 * 8);
  // A seed on another structure selects nothing without overwrite.
  op.overwrite = false;
  op.seed_ijk = {10, 3, 0};
  l = labels;
  r = ApplySegmentation(image, l, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->region_voxels, 0);
}

TEST(SegmentationTest, GrowersMatchABruteForceReference) {
  // Random image, random seeds and parameters, all four planes: the queue-based fill equals
  // sweep-until-stable label propagation.
  ScalarImage image;
  image.geometry.dims = {13, 11, 9};
  image.geometry.spacing_mm = {0.7, 1.0, 1.3};
  image.data.resize(image.geometry.size());
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& x : image.data) x = u(rng);
  LabelImage labels = Empty(image);
  for (int64_t v = 0; v < image.geometry.size(); v += 7) labels.data[v] = 5;  // scattered walls
  std::uniform_int_distribution<int> ui(0, 12), uj(0, 10), uk(0, 8);
  int nonempty = 0;
  for (int trial = 0; trial < 40; ++trial) {
    SegmentationOp op;
    op.tool = trial % 3 == 0 ? SegTool::kGrowThreshold : trial % 3 == 1 ? SegTool::kGrow : SegTool::kGrowDistance;
    op.plane = static_cast<SlicePlane>(trial % 4);
    op.seed_ijk = {ui(rng), uj(rng), uk(rng)};
    op.label = 2;
    op.lower = 0.2;
    op.upper = 0.9;
    op.deviation = 1.5;
    op.radius_mm = 4.0;
    op.overwrite = trial % 5 == 0;
    SegmentationResult stats;
    Expected<std::vector<int64_t>> region = SelectRegion(image, labels, op, &stats);
    ASSERT_TRUE(region.ok());
    const std::set<int64_t> expected = ReferenceGrow(image, labels, op, stats.lower, stats.upper);
    EXPECT_EQ(std::set<int64_t>(region->begin(), region->end()), expected) << "trial " << trial;
    EXPECT_TRUE(std::is_sorted(region->begin(), region->end()));
    nonempty += !expected.empty();
  }
  EXPECT_GT(nonempty, 10);  // the comparison was not vacuous
}

TEST(SegmentationTest, WindowStatisticsAreTheWindowsMeanAndSigma) {
  Phantom p = MakePhantom();
  LabelImage labels = Empty(p.image);
  SegmentationOp op;
  op.tool = SegTool::kGrow;
  op.plane = SlicePlane::kCoronal;
  op.seed_ijk = {1, 30, 1};  // a corner: the 5×5 window is clipped to 4×4 (i, k ∈ [0, 3])
  op.window_vox = 2;
  SegmentationResult stats;
  ASSERT_TRUE(SelectRegion(p.image, labels, op, &stats).ok());
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int k = 0; k <= 3; ++k)
    for (int i = 0; i <= 3; ++i) {
      const double x = p.image.at(i, 30, k);
      sum += x, sum2 += x * x, ++n;
    }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(stats.mean, mean, 1e-9 * std::abs(mean));
  EXPECT_NEAR(stats.sigma, sigma, 1e-6 * sigma);
  EXPECT_NEAR(stats.lower, mean - 2.0 * sigma, 1e-6);
}

TEST(SegmentationTest, EachGrowerRecoversTheCartilageFromOneSeed) {
  const Phantom p = MakePhantom();
  // Mid-shell (r = 12). The coronal slice j = 36 cuts only the shell's cap, a disc of cartilage.
  const Eigen::Vector3i seed(24, 24 + 12, 20);
  for (SlicePlane plane : {SlicePlane::kSagittal, SlicePlane::kCoronal, SlicePlane::kAxial, SlicePlane::kVolume}) {
    for (SegTool tool : {SegTool::kGrow, SegTool::kGrowDistance, SegTool::kGrowThreshold}) {
      LabelImage labels = Empty(p.image);
      SegmentationOp op;
      op.tool = tool;
      op.plane = plane;
      op.seed_ijk = seed;
      op.label = kCartilage;
      op.deviation = 3.5;
      op.window_vox = 2;
      op.radius_mm = 40.0;  // covers the whole shell
      op.lower = 165.0;
      op.upper = 235.0;
      Expected<SegmentationResult> r = ApplySegmentation(p.image, labels, op);
      ASSERT_TRUE(r.ok());
      const LabelImage truth = plane == SlicePlane::kVolume ? p.truth : InSlice(p.truth, plane, seed[FixedAxis(plane)]);
      const double dice = DiceCoefficient(labels, kCartilage, truth, kCartilage);
      EXPECT_GE(dice, 0.95) << ToString(plane) << " " << ToString(tool);
    }
  }
}

TEST(SegmentationTest, MarkedStatisticsGrowFromTheStructuresVoxels) {
  const Phantom p = MakePhantom();
  LabelImage labels = Empty(p.image);
  SegmentationOp paint;
  paint.tool = SegTool::kPaint;
  paint.plane = SlicePlane::kVolume;
  paint.seed_ijk = {24, 24, 20};
  paint.radius_mm = 4.0;
  paint.label = kBone;
  ASSERT_TRUE(ApplySegmentation(p.image, labels, paint).ok());
  SegmentationOp grow;
  grow.tool = SegTool::kGrow;
  grow.plane = SlicePlane::kVolume;
  grow.statistics = GrowStatistics::kMarked;
  grow.seed_ijk = {24, 24 + 6, 20};  // inside the bone, outside the painted ball
  grow.deviation = 3.5;
  grow.label = kBone;
  Expected<SegmentationResult> r = ApplySegmentation(p.image, labels, grow);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->mean, 300.0, 3.0);  // the painted voxels are bone: μ ≈ 300, σ ≈ 10
  EXPECT_NEAR(r->sigma, 10.0, 2.0);
  EXPECT_GE(DiceCoefficient(labels, kBone, p.truth, kBone), 0.95);
  // Without any marked voxels the statistics are undefined: an error, not a silent default.
  LabelImage none = Empty(p.image);
  grow.label = kCartilage;
  Expected<SegmentationResult> bad = ApplySegmentation(p.image, none, grow);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "statistics");
}

TEST(SegmentationTest, TooLargeDeviationSpillsAndTheDistanceLimitContainsIt) {
  const Phantom p = MakePhantom();
  const Eigen::Vector3i seed(24, 36, 20);
  SegmentationOp op;
  op.tool = SegTool::kGrow;
  op.plane = SlicePlane::kAxial;
  op.seed_ijk = seed;
  op.label = kCartilage;
  op.deviation = 12.0;  // ±120 around 200 accepts bone (300) and background (100) too
  LabelImage spilled = Empty(p.image);
  Expected<SegmentationResult> r = ApplySegmentation(p.image, spilled, op);
  ASSERT_TRUE(r.ok());
  const LabelImage truth = InSlice(p.truth, SlicePlane::kAxial, seed.z());
  int64_t bone = 0, background = 0, cartilage_true = 0;
  for (int64_t v = 0; v < p.image.geometry.size(); ++v) {
    cartilage_true += truth.data[v] == kCartilage;
    if (spilled.data[v] != kCartilage) continue;
    bone += p.truth.data[v] == kBone;
    background += p.truth.data[v] == 0;
  }
  ASSERT_GT(cartilage_true, 0) << "the seed's slice holds no cartilage: the Dice below would say nothing";
  EXPECT_GT(bone, 100) << "expected a spill into the bone";
  EXPECT_GT(background, 500) << "expected a spill into the background";
  EXPECT_LT(DiceCoefficient(spilled, kCartilage, truth, kCartilage), 0.6);

  op.tool = SegTool::kGrowDistance;
  op.radius_mm = 5.0;
  LabelImage limited = Empty(p.image);
  r = ApplySegmentation(p.image, limited, op);
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r->changed_voxels, 60);  // the disc of radius 5 has 81 lattice points
  EXPECT_LE(r->changed_voxels, 81);
  for (int64_t v = 0; v < p.image.geometry.size(); ++v) {
    if (limited.data[v] != kCartilage) continue;
    const int i = static_cast<int>(v % 48), j = static_cast<int>((v / 48) % 48), k = static_cast<int>(v / (48 * 48));
    EXPECT_LE((Eigen::Vector3d(i, j, k) - seed.cast<double>()).norm(), 5.0 + 1e-9);
  }
}

TEST(SegmentationTest, SeedFailingItsCriterionSelectsNothing) {
  const Phantom p = MakePhantom();
  LabelImage labels = Empty(p.image);
  SegmentationOp op;
  op.tool = SegTool::kGrowThreshold;
  op.plane = SlicePlane::kAxial;
  op.seed_ijk = {24, 24, 20};  // bone, ≈ 300
  op.lower = 150;
  op.upper = 250;
  Expected<SegmentationResult> r = ApplySegmentation(p.image, labels, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->region_voxels, 0);
  EXPECT_EQ(r->changed_voxels, 0);
}

TEST(SegmentationTest, InvalidOpsAreErrorsNamingTheField) {
  const Phantom p = MakePhantom();
  LabelImage labels = Empty(p.image);
  SegmentationOp op;
  op.seed_ijk = {48, 0, 0};
  EXPECT_EQ(ApplySegmentation(p.image, labels, op).error().field, "seed");
  op.seed_ijk = {0, 0, 0};
  op.radius_mm = 0.0;
  EXPECT_EQ(ApplySegmentation(p.image, labels, op).error().field, "radius_mm");
  op.radius_mm = 1.0;
  op.label = 0;
  EXPECT_EQ(ApplySegmentation(p.image, labels, op).error().field, "structure");
  op.label = 1;
  op.tool = SegTool::kGrowThreshold;
  op.lower = 2, op.upper = 1;
  EXPECT_EQ(ApplySegmentation(p.image, labels, op).error().field, "lower");
  op.tool = SegTool::kGrow;
  op.deviation = std::nan("");
  EXPECT_EQ(ApplySegmentation(p.image, labels, op).error().field, "deviation");
  LabelImage wrong;
  wrong.geometry.dims = {2, 2, 2};
  wrong.data.assign(8, 0);
  EXPECT_EQ(ApplySegmentation(p.image, wrong, op).error().field, "labels");
  for (uint16_t l : labels.data) ASSERT_EQ(l, 0);  // failures leave the labels unchanged
}

TEST(SegmentationTest, LargeFillsDoNotOverflow) {
  // A uniform 512² slice and a uniform 256×256×86 volume: every voxel is selected.
  ScalarImage slice;
  slice.geometry.dims = {512, 512, 1};
  slice.data.assign(slice.geometry.size(), 1.0f);
  LabelImage l = Empty(slice);
  SegmentationOp op;
  op.tool = SegTool::kGrowThreshold;
  op.plane = SlicePlane::kAxial;
  op.seed_ijk = {0, 0, 0};
  op.lower = 0.0, op.upper = 2.0;
  Expected<SegmentationResult> r = ApplySegmentation(slice, l, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->changed_voxels, 512 * 512);

  ScalarImage volume;
  volume.geometry.dims = {256, 256, 86};
  volume.data.assign(volume.geometry.size(), 1.0f);
  LabelImage lv = Empty(volume);
  op.plane = SlicePlane::kVolume;
  op.seed_ijk = {128, 128, 43};
  r = ApplySegmentation(volume, lv, op);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->changed_voxels, int64_t{256} * 256 * 86);
}

TEST(SegmentationTest, DiceOfKnownOverlap) {
  LabelImage a, b;
  a.geometry.dims = b.geometry.dims = {4, 1, 1};
  a.data = {1, 1, 1, 0};
  b.data = {0, 1, 1, 1};
  EXPECT_DOUBLE_EQ(DiceCoefficient(a, 1, b, 1), 2.0 * 2 / 6);
  EXPECT_DOUBLE_EQ(DiceCoefficient(a, 7, b, 7), 1.0);
}

}  // namespace
}  // namespace jointsynth

// ---- On the MR-like phantom (voxel/imaging/scan_phantom.h), against its true labels ----
#include "voxel/imaging/scan_phantom.h"

namespace jointsynth {
namespace {

// A seed a user would click, well inside the structure: the voxel of `label` with the most
// same-label voxels in its 3×3×3 neighbourhood (the grower's window, w = 1), ties broken by the
// 5×5×5 neighbourhood, then by memory order.
Eigen::Vector3i DeepSeed(const LabelImage& truth, uint16_t label) {
  const ImageGeometry& g = truth.geometry;
  int best = -1;
  Eigen::Vector3i seed(0, 0, 0);
  for (int k = 2; k < g.dims.z() - 2; ++k)
    for (int j = 2; j < g.dims.y() - 2; ++j)
      for (int i = 2; i < g.dims.x() - 2; ++i) {
        if (truth.at(i, j, k) != label) continue;
        int n3 = 0, n5 = 0;
        for (int c = -2; c <= 2; ++c)
          for (int b = -2; b <= 2; ++b)
            for (int a = -2; a <= 2; ++a) {
              const bool same = truth.at(i + a, j + b, k + c) == label;
              n5 += same;
              n3 += same && std::abs(a) <= 1 && std::abs(b) <= 1 && std::abs(c) <= 1;
            }
        const int score = n3 * 1000 + n5;
        if (score > best) best = score, seed = {i, j, k};
      }
  return seed;
}

// The voxel of `label` in axial slice k with the most same-label voxels in its 3×3 in-plane window.
Eigen::Vector3i SeedInAxialSlice(const LabelImage& truth, uint16_t label, int k) {
  int best = -1;
  Eigen::Vector3i seed(0, 0, k);
  for (int j = 1; j < truth.geometry.dims.y() - 1; ++j)
    for (int i = 1; i < truth.geometry.dims.x() - 1; ++i) {
      if (truth.at(i, j, k) != label) continue;
      int n = 0;
      for (int b = -1; b <= 1; ++b)
        for (int a = -1; a <= 1; ++a) n += truth.at(i + a, j + b, k) == label;
      if (n > best) best = n, seed = {i, j, k};
    }
  return seed;
}

// True when the 3×3×3 window around the seed holds only the seed's label.
bool WindowInside(const LabelImage& truth, const Eigen::Vector3i& s) {
  const uint16_t label = truth.at(s.x(), s.y(), s.z());
  for (int c = -1; c <= 1; ++c)
    for (int b = -1; b <= 1; ++b)
      for (int a = -1; a <= 1; ++a)
        if (truth.at(s.x() + a, s.y() + b, s.z() + c) != label) return false;
  return true;
}

// The connected component (4-connected in the slice) of the true structure holding the seed.
LabelImage TrueComponentInSlice(const LabelImage& truth, SlicePlane plane, const Eigen::Vector3i& seed) {
  LabelImage out = truth;
  std::fill(out.data.begin(), out.data.end(), 0);
  const uint16_t label = truth.at(seed.x(), seed.y(), seed.z());
  const int fixed = FixedAxis(plane);
  std::vector<Eigen::Vector3i> todo = {seed};
  out.at(seed.x(), seed.y(), seed.z()) = label;
  while (!todo.empty()) {
    const Eigen::Vector3i p = todo.back();
    todo.pop_back();
    for (int a = 0; a < 3; ++a) {
      if (a == fixed) continue;
      for (int s : {-1, 1}) {
        Eigen::Vector3i q = p;
        q[a] += s;
        if (q[a] < 0 || q[a] >= truth.geometry.dims[a]) continue;
        if (truth.at(q.x(), q.y(), q.z()) != label || out.at(q.x(), q.y(), q.z()) == label) continue;
        out.at(q.x(), q.y(), q.z()) = label;
        todo.push_back(q);
      }
    }
  }
  return out;
}

TEST(SegmentationPhantomTest, EachGrowerRecoversEachStructureFromOneSeed) {
  Expected<ScanPhantom> phantom = MakeScanPhantom();
  ASSERT_TRUE(phantom.ok()) << phantom.error().ToString();
  const PhantomOptions defaults;
  for (uint16_t label = kCalcaneusBone; label <= kJointFluid; ++label) {
    const Eigen::Vector3i seed = DeepSeed(phantom->labels, label);
    const double mean = defaults.mean[label], sigma = defaults.noise_sigma;
    for (SlicePlane plane : {SlicePlane::kSagittal, SlicePlane::kCoronal, SlicePlane::kAxial, SlicePlane::kVolume}) {
      const LabelImage truth =
          plane == SlicePlane::kVolume ? phantom->labels : TrueComponentInSlice(phantom->labels, plane, seed);
      for (SegTool tool : {SegTool::kGrow, SegTool::kGrowDistance, SegTool::kGrowThreshold}) {
        LabelImage labels = phantom->labels;
        std::fill(labels.data.begin(), labels.data.end(), 0);
        SegmentationOp op;
        op.tool = tool;
        op.plane = plane;
        op.seed_ijk = seed;
        op.label = label;
        op.window_vox = 1;
        op.deviation = 4.0;
        op.radius_mm = 1000.0;
        // The phantom's documented spread: mean·(1 ± bias) ± 4σ.
        op.lower = mean * (1 - defaults.bias_amplitude) - 4 * sigma;
        op.upper = mean * (1 + defaults.bias_amplitude) + 4 * sigma;
        if (plane == SlicePlane::kVolume && tool != SegTool::kGrowThreshold && !WindowInside(phantom->labels, seed)) {
          // The joint fluid is under 3 voxels thick, so no 3×3×3 window around any seed holds only
          // fluid and window statistics mix in the neighbours. The workflow for such a structure:
          // grow in the seed's axial slice first, then grow in 3D from the marked voxels' μ and σ.
          // (The slice grow starts from a neighbouring slice: clicking the marked seed would unmark.)
          SegmentationOp first = op;
          first.plane = SlicePlane::kAxial;
          first.seed_ijk = SeedInAxialSlice(phantom->labels, label, seed.z() + 1);
          ASSERT_TRUE(ApplySegmentation(phantom->image, labels, first).ok());
          op.statistics = GrowStatistics::kMarked;
        }
        Expected<SegmentationResult> r = ApplySegmentation(phantom->image, labels, op);
        ASSERT_TRUE(r.ok());
        const double dice = DiceCoefficient(labels, label, truth, label);
        EXPECT_GE(dice, 0.95) << "label " << label << " " << ToString(plane) << " " << ToString(tool)
                              << " seed " << seed.transpose() << " μ " << r->mean << " σ " << r->sigma;
      }
    }
  }
}

TEST(SegmentationPhantomTest, TalusCartilageSpillsWithLargeDeviationUnlessDistanceLimited) {
  Expected<ScanPhantom> phantom = MakeScanPhantom();
  ASSERT_TRUE(phantom.ok());
  const Eigen::Vector3i seed = DeepSeed(phantom->labels, kTalusCartilage);
  SegmentationOp op;
  op.tool = SegTool::kGrow;
  op.plane = SlicePlane::kVolume;
  op.seed_ijk = seed;
  op.label = kTalusCartilage;
  op.window_vox = 1;
  op.deviation = 15.0;  // ±15σ ≈ ±300 around 550 reaches soft tissue (300)
  LabelImage spilled = phantom->labels;
  std::fill(spilled.data.begin(), spilled.data.end(), 0);
  ASSERT_TRUE(ApplySegmentation(phantom->image, spilled, op).ok());
  int64_t outside = 0;
  for (size_t v = 0; v < spilled.data.size(); ++v)
    outside += spilled.data[v] == kTalusCartilage && phantom->labels.data[v] != kTalusCartilage;
  EXPECT_GT(outside, 10000) << "expected the grower to spill into the neighbours";

  op.tool = SegTool::kGrowDistance;
  op.radius_mm = 4.0;
  LabelImage limited = spilled;
  std::fill(limited.data.begin(), limited.data.end(), 0);
  ASSERT_TRUE(ApplySegmentation(phantom->image, limited, op).ok());
  const ImageGeometry& g = phantom->image.geometry;
  int64_t n = 0;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        if (limited.at(i, j, k) != kTalusCartilage) continue;
        ++n;
        const Eigen::Vector3d d = (Eigen::Vector3i(i, j, k) - seed).cast<double>().cwiseProduct(g.spacing_mm);
        EXPECT_LE(d.norm(), 4.0 + 1e-9);
      }
  EXPECT_GT(n, 100);
}

}  // namespace
}  // namespace jointsynth
