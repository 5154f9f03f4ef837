#include "voxel/segmentation/slice_display.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace jointsynth {
namespace {

ScalarImage Ramp(const Eigen::Vector3i& dims) {
  ScalarImage image;
  image.geometry.dims = dims;
  image.data.resize(image.geometry.size());
  for (int64_t v = 0; v < image.geometry.size(); ++v) image.data[v] = static_cast<float>(v);
  return image;
}

SliceRenderOptions Grey(SlicePlane plane, int index, int width) {
  SliceRenderOptions o;
  o.plane = plane;
  o.index = index;
  o.width_px = width;
  return o;
}

TEST(SliceDisplayTest, DisplayCoordinatesFollowTheDocumentedAxes) {
  ImageGeometry g;
  g.dims = {5, 6, 7};
  g.spacing_mm = {0.5, 0.6, 0.7};
  EXPECT_EQ(SliceToIndex(g, SlicePlane::kSagittal, 2, 1, 0), Eigen::Vector3i(2, 1, 6));  // top row = k max
  EXPECT_EQ(SliceToIndex(g, SlicePlane::kCoronal, 3, 4, 6), Eigen::Vector3i(4, 3, 0));
  EXPECT_EQ(SliceToIndex(g, SlicePlane::kAxial, 1, 4, 5), Eigen::Vector3i(4, 5, 1));
  EXPECT_EQ(SliceSize(g, SlicePlane::kSagittal), Eigen::Vector2i(6, 7));
  EXPECT_EQ(SliceSize(g, SlicePlane::kAxial), Eigen::Vector2i(5, 6));
  EXPECT_EQ(SlicePixel_mm(g, SlicePlane::kCoronal), Eigen::Vector2d(0.5, 0.7));
  EXPECT_EQ(SliceCount(g, SlicePlane::kSagittal), 5);
}

TEST(SliceDisplayTest, RampWaveIsStartPlusRateClamped) {
  ColorMap m;
  m.start = {0.2, 1.0, 0.0};
  m.rate = {0.5, -1.0, 2.0};
  const auto c = EvaluateColorMap(m, 0.8);
  EXPECT_NEAR(c[0], 0.6, 1e-12);
  EXPECT_NEAR(c[1], 0.2, 1e-12);
  EXPECT_NEAR(c[2], 1.0, 1e-12);  // 1.6 clamped
}

TEST(SliceDisplayTest, SplinePassesThroughItsPointsWithoutOvershoot) {
  ColorMap m;
  m.kind = ColorMap::Kind::kSpline;
  m.points = {{0.0, {0.0, 0.0, 1.0}}, {0.3, {0.5, 1.0, 0.2}}, {0.6, {0.5, 1.0, 0.9}}, {1.0, {1.0, 0.0, 0.0}}};
  ASSERT_TRUE(ValidateColorMap(m).ok());
  for (const auto& p : m.points) {
    const auto c = EvaluateColorMap(m, p.t);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], p.rgb[k], 1e-12);
  }
  // Red is monotone non-decreasing data with a flat middle: the Fritsch–Carlson interpolant stays
  // monotone and exactly flat on [0.3, 0.6]; green never exceeds its maximum 1.
  double prev = -1;
  for (int n = 0; n <= 1000; ++n) {
    const double t = n / 1000.0;
    const auto c = EvaluateColorMap(m, t);
    EXPECT_GE(c[0], prev - 1e-12);
    prev = c[0];
    if (t >= 0.3 && t <= 0.6) {
      EXPECT_NEAR(c[0], 0.5, 1e-12);
      EXPECT_NEAR(c[1], 1.0, 1e-12);
    }
    EXPECT_LE(c[1], 1.0);
  }
  ColorMap bad = m;
  bad.points[2].t = 0.2;
  EXPECT_FALSE(ValidateColorMap(bad).ok());
  bad.points.resize(1);
  EXPECT_FALSE(ValidateColorMap(bad).ok());
}

TEST(SliceDisplayTest, HsvRoundTripsAndKnownValues) {
  const auto red = RgbToHsv({1.0, 0.0, 0.0});
  EXPECT_NEAR(red[0], 0.0, 1e-12);
  EXPECT_NEAR(red[1], 1.0, 1e-12);
  EXPECT_NEAR(red[2], 1.0, 1e-12);
  const auto blue = RgbToHsv({0.0, 0.0, 0.5});
  EXPECT_NEAR(blue[0], 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(blue[2], 0.5, 1e-12);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  for (int n = 0; n < 200; ++n) {
    const std::array<double, 3> c = {u(rng), u(rng), u(rng)};
    const auto back = HsvToRgb(RgbToHsv(c));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], c[k], 1e-12);
  }
}

TEST(SliceDisplayTest, BlendingAndHighlightFollowTheFormulas) {
  ScalarImage image;
  image.geometry.dims = {2, 1, 1};
  image.data = {0.5f, 0.5f};
  LabelImage labels;
  labels.geometry = image.geometry;
  labels.data = {0, 3};
  SliceRenderOptions o = Grey(SlicePlane::kAxial, 0, 2);
  o.auto_window = false;
  o.window_lo = 0.0, o.window_hi = 1.0;
  o.structures = {{3, "s", {1.0, 0.0, 0.0}, 0.25}};
  Expected<RgbImage> img = RenderSlice(image, &labels, o);
  ASSERT_TRUE(img.ok());
  ASSERT_EQ(img->width, 2);
  ASSERT_EQ(img->height, 1);
  // B = 0.5 grey (±1 grey level from the 4096-entry table); R = B·0.75 + F·0.25.
  EXPECT_NEAR(img->at(0, 0)[0], 127.5, 1.0);
  EXPECT_NEAR(img->at(1, 0)[0], 255 * 0.625, 1.0);
  EXPECT_NEAR(img->at(1, 0)[1], 255 * 0.375, 1.0);
  // Highlight: V = 0.625 rises to 0.625 + 0.5·0.375 = 0.8125 at the same hue and saturation.
  o.highlight_label = 3;
  o.highlight_gain = 0.5;
  img = RenderSlice(image, &labels, o);
  ASSERT_TRUE(img.ok());
  EXPECT_NEAR(img->at(1, 0)[0], 255 * 0.8125, 1.0);
  EXPECT_NEAR(img->at(1, 0)[1], 255 * 0.375 * 0.8125 / 0.625, 1.0);
  EXPECT_NEAR(img->at(0, 0)[0], 127.5, 1.0);  // background unchanged
}

TEST(SliceDisplayTest, ConstantAndSmoothShading) {
  ScalarImage image;
  image.geometry.dims = {2, 1, 1};
  image.data = {0.0f, 1.0f};
  SliceRenderOptions o = Grey(SlicePlane::kAxial, 0, 4);
  Expected<RgbImage> flat = RenderSlice(image, nullptr, o);
  ASSERT_TRUE(flat.ok());
  ASSERT_EQ(flat->height, 2);  // 2 mm × 1 mm at 4 px wide
  EXPECT_EQ(flat->at(0, 0)[0], 0);
  EXPECT_EQ(flat->at(1, 0)[0], 0);
  EXPECT_EQ(flat->at(2, 0)[0], 255);
  EXPECT_EQ(flat->at(3, 0)[0], 255);
  o.shading = Shading::kSmooth;
  Expected<RgbImage> smooth = RenderSlice(image, nullptr, o);
  ASSERT_TRUE(smooth.ok());
  // Pixel centres at u = 0.25, 0.75, 1.25, 1.75; voxel centres at 0.5 and 1.5 (clamped outside).
  EXPECT_EQ(smooth->at(0, 0)[0], 0);
  EXPECT_NEAR(smooth->at(1, 0)[0], 63.75, 1.0);
  EXPECT_NEAR(smooth->at(2, 0)[0], 191.25, 1.0);
  EXPECT_EQ(smooth->at(3, 0)[0], 255);
}

TEST(SliceDisplayTest, NestedMagnificationShowsTheInnermostRegion) {
  const ScalarImage image = Ramp({8, 8, 1});  // value = i + 8 j
  SliceRenderOptions o = Grey(SlicePlane::kAxial, 0, 2);
  o.auto_window = false;
  o.window_lo = 0.0, o.window_hi = 63.0;
  o.zoom_stack = {{4, 0, 8, 4}, {6, 2, 8, 4}};  // then the 2×2 voxels i ∈ {6, 7}, j ∈ {2, 3}
  Expected<RgbImage> img = RenderSlice(image, nullptr, o);
  ASSERT_TRUE(img.ok());
  ASSERT_EQ(img->width, 2);
  ASSERT_EQ(img->height, 2);
  const auto grey = [](double value) { return 255.0 * value / 63.0; };
  EXPECT_NEAR(img->at(0, 0)[0], grey(6 + 8 * 2), 1.0);
  EXPECT_NEAR(img->at(1, 0)[0], grey(7 + 8 * 2), 1.0);
  EXPECT_NEAR(img->at(0, 1)[0], grey(6 + 8 * 3), 1.0);
  // A region outside its parent is an error naming its level.
  o.zoom_stack = {{4, 0, 8, 4}, {0, 0, 2, 2}};
  Expected<RgbImage> bad = RenderSlice(image, nullptr, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "zoom[1]");
  o.zoom_stack = {{4, 0, 9, 4}};
  EXPECT_EQ(RenderSlice(image, nullptr, o).error().field, "zoom[0]");
}

TEST(SliceDisplayTest, OutputAspectFollowsThePhysicalPixelSize) {
  ScalarImage image = Ramp({10, 20, 4});
  image.geometry.spacing_mm = {1.0, 1.0, 2.5};
  // Sagittal: u = j (20 × 1 mm), v = k (4 × 2.5 mm): 20 mm × 10 mm.
  Expected<RgbImage> img = RenderSlice(image, nullptr, Grey(SlicePlane::kSagittal, 3, 200));
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img->height, 100);
  // The top row is the largest k (superior up): its grey is brighter than the bottom row's.
  EXPECT_GT(img->at(0, 0)[0], img->at(0, 99)[0]);
}

TEST(SliceDisplayTest, BadRequestsAreErrors) {
  const ScalarImage image = Ramp({4, 4, 4});
  EXPECT_EQ(RenderSlice(image, nullptr, Grey(SlicePlane::kAxial, 4, 10)).error().field, "index");
  EXPECT_EQ(RenderSlice(image, nullptr, Grey(SlicePlane::kVolume, 0, 10)).error().field, "plane");
  EXPECT_EQ(RenderSlice(image, nullptr, Grey(SlicePlane::kAxial, 0, 0)).error().field, "width");
  SliceRenderOptions o = Grey(SlicePlane::kAxial, 0, 10);
  o.auto_window = false;
  o.window_lo = o.window_hi = 1.0;
  EXPECT_EQ(RenderSlice(image, nullptr, o).error().field, "window");
}

TEST(SliceDisplayTest, PngHasTheSignatureAndSize) {
  RgbImage img;
  img.width = 3, img.height = 2;
  img.rgb.assign(18, 7);
  const std::vector<uint8_t> png = EncodePng(img);
  ASSERT_GT(png.size(), 33u);
  const uint8_t sig[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  for (int n = 0; n < 8; ++n) EXPECT_EQ(png[n], sig[n]);
  // IHDR: length (4), "IHDR", width and height big-endian, bit depth 8, colour type 2 (RGB).
  EXPECT_EQ(std::string(png.begin() + 12, png.begin() + 16), "IHDR");
  EXPECT_EQ(png[19], 3);
  EXPECT_EQ(png[23], 2);
  EXPECT_EQ(png[24], 8);
  EXPECT_EQ(png[25], 2);
}

}  // namespace
}  // namespace jointsynth

namespace jointsynth {
namespace {

TEST(SliceDisplayTest, ColorMapsParseFromText) {
  Expected<ColorMap> hot = ParseColorMap("hot");
  ASSERT_TRUE(hot.ok());
  const auto c = EvaluateColorMap(*hot, 0.5);  // r = 1.5 → 1, g = 0.5, b = −0.5 → 0
  EXPECT_NEAR(c[0], 1.0, 1e-12);
  EXPECT_NEAR(c[1], 0.5, 1e-12);
  EXPECT_NEAR(c[2], 0.0, 1e-12);
  Expected<ColorMap> ramp = ParseColorMap("ramp:0.1,0.5,0,1,1,-1");
  ASSERT_TRUE(ramp.ok());
  EXPECT_EQ(ramp->start[2], 1.0);
  EXPECT_EQ(ramp->rate[2], -1.0);
  Expected<ColorMap> spline = ParseColorMap("spline:0,0,0,0;0.5,1,0,0;1,1,1,1");
  ASSERT_TRUE(spline.ok());
  ASSERT_EQ(spline->points.size(), 3u);
  EXPECT_EQ(spline->points[1].rgb[0], 1.0);
  for (const char* bad : {"rainbow", "ramp:1,2,3", "ramp:1,2,3,4,5,x", "spline:0,0,0,0", "spline:0,0,0;1,1,1,1",
                          "spline:0.5,0,0,0;0.2,1,1,1", "ramp:1,,2,3,4,5"})
    EXPECT_FALSE(ParseColorMap(bad).ok()) << bad;
}

}  // namespace
}  // namespace jointsynth
