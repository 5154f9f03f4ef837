// Tests for bridge/render/renderer.h: silhouettes against analytic projected areas, the contact patch
// against its projected rectangle, transparency against the blend equation, named views,
// determinism across threads, the caption (one size per animation, a real font) and a flat face
// of a marching-cubes surface against a uniform shade.
#include "bridge/render/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <algorithm>
#include <cstdlib>
#include <map>
#include <set>
#include <numbers>
#include <thread>

#include "bridge/render/caption.h"
#include "bridge/render/video_writer.h"
#include "voxel/geometry/marching_cubes.h"
#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

// A box [lo, hi] with every face split into n×n quads (faces do not share vertices, so the box
// shades flat). Counter-clockwise seen from outside.
TriangleMesh BoxMesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n) {
  TriangleMesh m;
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side) {
      int u = (a + 1) % 3, v = (a + 2) % 3;  // e_u × e_v = e_a
      if (side == 0) std::swap(u, v);        // the −a face: e_u × e_v = −e_a
      const int base = static_cast<int>(m.vertices.size());
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          Eigen::Vector3d p;
          p[a] = side ? hi[a] : lo[a];
          p[u] = lo[u] + (hi[u] - lo[u]) * i / n;
          p[v] = lo[v] + (hi[v] - lo[v]) * j / n;
          m.vertices.push_back(p);
        }
      const auto id = [&](int i, int j) { return base + j * (n + 1) + i; };
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
          m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    }
  return m;
}

// A UV sphere (poles on ±y), `slices` around and `stacks` from pole to pole.
TriangleMesh SphereMesh(const Eigen::Vector3d& c, double r, int slices, int stacks) {
  TriangleMesh m;
  m.vertices.push_back(c + Eigen::Vector3d(0, r, 0));
  for (int i = 1; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const double th = std::numbers::pi * i / stacks, ph = 2 * std::numbers::pi * j / slices;
      m.vertices.push_back(c + r * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)));
    }
  m.vertices.push_back(c - Eigen::Vector3d(0, r, 0));
  const int south = static_cast<int>(m.vertices.size()) - 1;
  const auto ring = [&](int i, int j) { return 1 + (i - 1) * slices + (j % slices); };
  for (int j = 0; j < slices; ++j) m.triangles.push_back({0, ring(1, j + 1), ring(1, j)});
  for (int i = 1; i + 1 < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      m.triangles.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)});
    }
  for (int j = 0; j < slices; ++j) m.triangles.push_back({south, ring(stacks - 1, j), ring(stacks - 1, j + 1)});
  return m;
}

double SignedVolume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6;
  return v;
}

bool Is(const uint8_t* p, int r, int g, int b) { return p[0] == r && p[1] == g && p[2] == b; }

struct Counts {
  int64_t n = 0;
  double sx = 0, sy = 0;
  int xmin = 1 << 30, xmax = -1, ymin = 1 << 30, ymax = -1;
};
template <class Pred>
Counts CountPixels(const RgbaImage& img, Pred pred) {
  Counts c;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (pred(img.Pixel(x, y))) {
        ++c.n;
        c.sx += x + 0.5;
        c.sy += y + 0.5;
        c.xmin = std::min(c.xmin, x);
        c.xmax = std::max(c.xmax, x);
        c.ymin = std::min(c.ymin, y);
        c.ymax = std::max(c.ymax, y);
      }
  return c;
}

class RendererTest : public ::testing::Test {
 protected:
  void SetUp() override { ::unsetenv("DISPLAY"); }  // off-screen: must not need an X server
};

std::unique_ptr<Renderer> MakeRenderer(int w, int h, int samples = 0) {
  Expected<std::unique_ptr<Renderer>> r = Renderer::Create(w, h, samples);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().ToString());
  return r.ok() ? std::move(*r) : nullptr;
}

TEST_F(RendererTest, FixturesAreOutwardOriented) {
  EXPECT_NEAR(SignedVolume(BoxMesh({0, 0, 0}, {1, 2, 3}, 3)), 6.0, 1e-12);
  EXPECT_GT(SignedVolume(SphereMesh({0, 0, 0}, 1, 32, 16)), 4.0);  // < 4π/3, > 4 for this tessellation
}

// Orthographic anterior view (camera on +z, up +y) of a 40×10×30 box and a sphere of radius 8
// above it. The framing is computed here from the header's rule: half-height =
// margin·max(half extent in y, half extent in x / aspect).
TEST_F(RendererTest, SilhouetteAreasMatchTheOrthographicProjection) {
  const int W = 320, H = 240;
  auto renderer = MakeRenderer(W, H);
  ASSERT_TRUE(renderer);
  const TriangleMesh box = BoxMesh({-20, -5, -15}, {20, 5, 15}, 2);
  const TriangleMesh sphere = SphereMesh({0, 15, 0}, 8, 96, 48);
  RenderBody bodies[2];
  bodies[0].mesh_B = &box;
  bodies[0].rgba = {1, 0, 0, 1};
  bodies[1].mesh_B = &sphere;
  bodies[1].rgba = {0, 0, 1, 1};
  RenderOptions opt;
  opt.camera.view = CameraView::kAnterior;
  opt.camera.projection = Projection::kOrthographic;
  opt.lighting = false;
  Expected<RenderResult> r = renderer->Render(bodies, opt);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const RgbaImage& img = r->image;
  ASSERT_EQ(img.width, W);
  ASSERT_EQ(img.height, H);

  // Bounds: x −20..20, y −5..23, z −15..15; centre (0, 9, 0).
  const double half_h = opt.camera.margin * std::max(28.0 / 2, 40.0 / 2 / (double(W) / H));
  const double ppm = H / (2 * half_h);  // pixels per mm
  const Counts red = CountPixels(img, [](const uint8_t* p) { return Is(p, 255, 0, 0); });
  const Counts blue = CountPixels(img, [](const uint8_t* p) { return Is(p, 0, 0, 255); });
  const Counts white = CountPixels(img, [](const uint8_t* p) { return Is(p, 255, 255, 255); });
  EXPECT_EQ(red.n + blue.n + white.n, int64_t{W} * H) << "unlit, no MSAA: only the three flat colours";

  // Box: a 40×10 mm rectangle. A boundary pixel is in or out by its centre, so the count is within
  // half the perimeter (in pixels) of the exact area, plus the corners.
  const double box_px = 40 * 10 * ppm * ppm, box_perimeter = 2 * (40 + 10) * ppm;
  EXPECT_NEAR(red.n, box_px, 0.5 * box_perimeter + 4);
  // It is centred horizontally, and 9 mm below the image centre (the focus centre is at y = 9).
  EXPECT_NEAR(red.sx / red.n, W / 2.0, 0.5);
  EXPECT_NEAR(red.sy / red.n, H / 2.0 + 9 * ppm, 0.5);
  // Sphere: a disc of radius 8 mm (the 96-gon loses < 0.1 % of it).
  const double disc_px = std::numbers::pi * 64 * ppm * ppm, disc_perimeter = 2 * std::numbers::pi * 8 * ppm;
  EXPECT_NEAR(blue.n, disc_px * (1 - 0.0005), 0.5 * disc_perimeter + 0.001 * disc_px);
  EXPECT_NEAR(blue.sy / blue.n, H / 2.0 - 6 * ppm, 0.5);  // centre y = 15, 6 mm above the focus centre
}

TEST_F(RendererTest, ProjectMatchesAHandComputedOrthographicAnteriorCamera) {
  Expected<Camera> cam = FrameCamera(Eigen::AlignedBox3d(Eigen::Vector3d(-2, -1, -1), Eigen::Vector3d(2, 1, 1)),
                                     2.0, CameraOptions{CameraView::kAnterior, {}, Projection::kOrthographic, 30, 1.0});
  ASSERT_TRUE(cam.ok());
  EXPECT_NEAR(cam->half_height, 1.0, 1e-12);  // max(1, 2 / 2)
  // From +z with up +y, right is +x: (2, 1, 0) is the top-right corner of a 200×100 image.
  const Eigen::Vector3d p = cam->Project({2, 1, 0}, 200, 100);
  EXPECT_NEAR(p.x(), 200, 1e-9);
  EXPECT_NEAR(p.y(), 0, 1e-9);
  EXPECT_GT(p.z(), 0);
}

TEST_F(RendererTest, PerspectiveFramingFitsEveryCornerWithTheMargin) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-3, 0, 1), Eigen::Vector3d(5, 2, 4));
  for (CameraView view : {CameraView::kLateral, CameraView::kMedial, CameraView::kAnterior, CameraView::kPosterior,
                          CameraView::kSuperior, CameraView::kOblique}) {
    CameraOptions o;
    o.view = view;
    o.fov_y_deg = 40;
    Expected<Camera> cam = FrameCamera(box, 1.5, o);
    ASSERT_TRUE(cam.ok());
    // Independent pinhole projection: x/−z against tan(fov/2)·aspect, y/−z against tan(fov/2).
    const double ty = std::tan(20 * std::numbers::pi / 180), tx = ty * 1.5;
    double worst = 0;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d q = cam->X_EW * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      ASSERT_LT(q.z(), 0) << CameraViewName(view);
      worst = std::max({worst, std::abs(q.x() / -q.z()) / tx, std::abs(q.y() / -q.z()) / ty});
    }
    EXPECT_NEAR(worst, 1 / o.margin, 1e-9) << CameraViewName(view);
    // The box centre projects to the image centre.
    const Eigen::Vector3d c = cam->Project(box.center(), 300, 200);
    EXPECT_NEAR(c.x(), 150, 1e-9);
    EXPECT_NEAR(c.y(), 100, 1e-9);
  }
}

// The contact patch: a 4×2 block of quads on the box's top face, seen from superior. Its colour must
// cover the projected rectangle and appear nowhere else.
TEST_F(RendererTest, ContactColourAppearsOnlyWhereThePatchProjects) {
  const int W = 400, H = 300;
  auto renderer = MakeRenderer(W, H);
  ASSERT_TRUE(renderer);
  const TriangleMesh box = BoxMesh({-40, -5, -30}, {40, 5, 30}, 8);  // top-face quads 10 × 7.5 mm
  std::vector<float> highlight(box.vertices.size(), 0.0f);
  int lit_vertices = 0;
  for (size_t i = 0; i < box.vertices.size(); ++i) {
    const Eigen::Vector3d& p = box.vertices[i];
    if (p.y() == 5 && p.x() >= -20 && p.x() <= 20 && p.z() >= -7.5 && p.z() <= 7.5) {
      highlight[i] = 1;
      ++lit_vertices;
    }
  }
  ASSERT_EQ(lit_vertices, 5 * 3);
  RenderBody body;
  body.mesh_B = &box;
  body.rgba = {0.5f, 0.5f, 0.5f, 1};
  body.highlight = highlight;
  body.highlight_rgba = {1, 0, 0, 1};
  RenderOptions opt;
  opt.camera.view = CameraView::kSuperior;
  opt.camera.projection = Projection::kOrthographic;
  opt.lighting = false;
  Expected<RenderResult> r = renderer->Render(std::span(&body, 1), opt);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const Counts red = CountPixels(r->image, [](const uint8_t* p) { return Is(p, 255, 0, 0); });
  // The patch is x ∈ [−20, 20], z ∈ [−7.5, 7.5] at y = 5.
  Eigen::AlignedBox2d expected;
  for (double x : {-20.0, 20.0})
    for (double z : {-7.5, 7.5}) expected.extend(r->camera.Project({x, 5, z}, W, H).head<2>());
  const double area = expected.volume(), perimeter = 2 * (expected.sizes().x() + expected.sizes().y());
  EXPECT_NEAR(red.n, area, 0.5 * perimeter + 4);
  EXPECT_GE(red.xmin, expected.min().x() - 1);
  EXPECT_LE(red.xmax + 1, expected.max().x() + 1);
  EXPECT_GE(red.ymin, expected.min().y() - 1);
  EXPECT_LE(red.ymax + 1, expected.max().y() + 1);
  // The rest of the top face keeps the body colour.
  const Counts grey = CountPixels(r->image, [](const uint8_t* p) { return Is(p, 128, 128, 128) || Is(p, 127, 127, 127); });
  const double ppm = expected.sizes().x() / 40;
  EXPECT_NEAR(grey.n + red.n, 80 * 60 * ppm * ppm, 0.5 * 280 * ppm + 4);
}

// A triangle is highlighted only when all three of its vertices are: one lit vertex shows nothing.
TEST_F(RendererTest, ASingleHighlightedVertexHighlightsNoTriangle) {
  auto renderer = MakeRenderer(64, 64);
  ASSERT_TRUE(renderer);
  const TriangleMesh box = BoxMesh({-1, -1, -1}, {1, 1, 1}, 2);
  std::vector<float> highlight(box.vertices.size(), 0.0f);
  highlight[4] = 1;  // a face-centre vertex
  RenderBody body;
  body.mesh_B = &box;
  body.highlight = highlight;
  body.highlight_rgba = {1, 0, 0, 1};
  body.rgba = {0, 0, 1, 1};
  RenderOptions opt;
  opt.lighting = false;
  Expected<RenderResult> r = renderer->Render(std::span(&body, 1), opt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(CountPixels(r->image, [](const uint8_t* p) { return Is(p, 255, 0, 0); }).n, 0);
}

// The heat scale's stops, and its interpolation between them, computed here by hand.
TEST(HeatRgb, RunsThroughItsStopsAndGetsDarkerAsItRises) {
  EXPECT_EQ(HeatRgb(0), kHeatStops[0]);
  EXPECT_EQ(HeatRgb(0.5), kHeatStops[2]);
  EXPECT_EQ(HeatRgb(1), kHeatStops[4]);
  EXPECT_EQ(HeatRgb(7), kHeatStops[4]);
  EXPECT_EQ(HeatRgb(-1), kHeatStops[0]);
  EXPECT_EQ(HeatRgb(std::nan("")), kHeatStops[0]);
  // t = 1/8 lies halfway between the first two stops: (255+253)/2, (237+174)/2 = 205.5 → 206, (160+76)/2.
  const std::array<uint8_t, 3> mid = HeatRgb(0.125);
  EXPECT_EQ(mid[0], 254);
  EXPECT_EQ(mid[1], 206);
  EXPECT_EQ(mid[2], 118);
  // Rec. 709 luma falls monotonically with t: the ramp reads in greyscale.
  double last = 1e9;
  for (int i = 0; i <= 100; ++i) {
    const std::array<uint8_t, 3> c = HeatRgb(i / 100.0);
    const double luma = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    EXPECT_LT(luma, last + 1e-9) << i;
    last = luma;
  }
}

// Heat on the box's top face, seen from above without lighting: a quad whose four corners are hot
// shows HeatRgb of its corners' mean, a triangle with one cold vertex keeps the highlight or the body
// colour, and the colour bar's ramp runs from HeatRgb(1) at its top to HeatRgb(0) at its bottom.
TEST_F(RendererTest, HeatColoursTrianglesWhoseVerticesAreAllHotAndTheBarShowsTheScale) {
  const int W = 400, H = 300;
  auto renderer = MakeRenderer(W, H);
  ASSERT_TRUE(renderer);
  const TriangleMesh box = BoxMesh({-40, -5, -30}, {40, 5, 30}, 8);  // top-face quads 10 × 7.5 mm
  std::vector<float> heat(box.vertices.size(), 0.0f), highlight(box.vertices.size(), 0.0f);
  for (size_t i = 0; i < box.vertices.size(); ++i) {
    const Eigen::Vector3d& p = box.vertices[i];
    if (p.y() != 5) continue;
    highlight[i] = 1;                                                  // the whole top face
    if (p.x() >= -40 && p.x() <= -30 && p.z() >= -30 && p.z() <= -22.5) heat[i] = 0.5f;  // one quad
  }
  RenderBody body;
  body.mesh_B = &box;
  body.rgba = {0.5f, 0.5f, 0.5f, 1};
  body.highlight = highlight;
  body.highlight_rgba = {0, 0, 1, 1};
  body.heat = heat;
  RenderOptions opt;
  opt.camera.view = CameraView::kSuperior;
  opt.camera.projection = Projection::kOrthographic;
  opt.lighting = false;
  opt.colour_bar = ColourBar{"penetration", "0", "1.2 mm"};
  Expected<RenderResult> r = renderer->Render(std::span(&body, 1), opt);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const std::array<uint8_t, 3> hot = HeatRgb(0.5);
  const Eigen::Vector3d centre = r->camera.Project({-35, 5, -26.25}, W, H);
  const uint8_t* p = r->image.Pixel(static_cast<int>(centre.x()), static_cast<int>(centre.y()));
  EXPECT_TRUE(Is(p, hot[0], hot[1], hot[2])) << int(p[0]) << " " << int(p[1]) << " " << int(p[2]);
  const Counts heated = CountPixels(r->image, [&](const uint8_t* q) { return Is(q, hot[0], hot[1], hot[2]); });
  const double ppm = (r->camera.Project({10, 5, 0}, W, H) - r->camera.Project({0, 5, 0}, W, H)).norm() / 10;
  EXPECT_NEAR(heated.n, 10 * 7.5 * ppm * ppm, 2 * 35 * ppm + 4);  // the one quad; no bar pixel is t = ½ exactly
  // Elsewhere on the face the highlight, not the heat.
  const Eigen::Vector3d other = r->camera.Project({5, 5, 3}, W, H);
  EXPECT_TRUE(Is(r->image.Pixel(static_cast<int>(other.x()), static_cast<int>(other.y())), 0, 0, 255));
  // The bar: inside its box, one pixel in from the frame, the top row is HeatRgb(1), the bottom HeatRgb(0).
  const ColourBarPlacement bar = ColourBarPlacementFor(W, H);
  ASSERT_LT(bar.x1, W);
  ASSERT_GT(bar.y1 - bar.y0, 20);
  const int x = (bar.x0 + bar.x1) / 2;
  const std::array<uint8_t, 3> top = HeatRgb(static_cast<double>(bar.y1 - 2 - bar.y0) / (bar.y1 - 1 - bar.y0));
  const std::array<uint8_t, 3> bottom = HeatRgb(1.0 / (bar.y1 - 1 - bar.y0));
  EXPECT_TRUE(Is(r->image.Pixel(x, bar.y0 + 1), top[0], top[1], top[2]));
  EXPECT_TRUE(Is(r->image.Pixel(x, bar.y1 - 2), bottom[0], bottom[1], bottom[2]));
  // Its labels are drawn to the bar's left, level with each end: the image without the bar differs
  // there (the labels' darkened boxes), and only there and in the bar (and the title above it).
  opt.colour_bar.reset();
  Expected<RenderResult> plain = renderer->Render(std::span(&body, 1), opt);
  ASSERT_TRUE(plain.ok());
  const auto changed = [&](int xa, int xb, int ya, int yb) {
    int n = 0;
    for (int y = std::max(0, ya); y < std::min(H, yb); ++y)
      for (int xx = std::max(0, xa); xx < std::min(W, xb); ++xx)
        if (std::memcmp(r->image.Pixel(xx, y), plain->image.Pixel(xx, y), 3) != 0) ++n;
    return n;
  };
  EXPECT_GT(changed(bar.x0 - 80, bar.x0, bar.y0 - 10, bar.y0 + 10), 100);  // "1.2 mm"
  EXPECT_GT(changed(bar.x0 - 80, bar.x0, bar.y1 - 10, bar.y1 + 10), 40);   // "0"
  EXPECT_EQ(changed(0, W / 2, 0, H), 0);
}

// A transparent sphere in front of an opaque box: out = α·front + (1 − α)·behind, per channel.
TEST_F(RendererTest, TransparentBodyBlendsItsNearestLayerOnce) {
  const int W = 200, H = 200;
  auto renderer = MakeRenderer(W, H);
  ASSERT_TRUE(renderer);
  const TriangleMesh box = BoxMesh({-10, -10, -20}, {10, 10, -10}, 1);
  const TriangleMesh sphere = SphereMesh({0, 0, 0}, 12, 64, 32);
  RenderBody bodies[2];
  bodies[0].mesh_B = &sphere;  // listed first: the order must not matter
  bodies[0].rgba = {0, 0, 1, 0.4f};
  bodies[1].mesh_B = &box;
  bodies[1].rgba = {1, 0, 0, 1};
  RenderOptions opt;
  opt.camera.view = CameraView::kAnterior;
  opt.camera.projection = Projection::kOrthographic;
  opt.background = {0, 1, 0, 1};
  opt.lighting = false;
  Expected<RenderResult> r = renderer->Render(bodies, opt);
  ASSERT_TRUE(r.ok());
  const Eigen::Vector3d centre = r->camera.Project({0, 0, 0}, W, H);
  const uint8_t* over_box = r->image.Pixel(static_cast<int>(centre.x()), static_cast<int>(centre.y()));
  // Front face of the sphere only (not also its back face): 0.4·blue + 0.6·red.
  EXPECT_NEAR(over_box[0], 0.6 * 255, 1.5);
  EXPECT_NEAR(over_box[1], 0, 1.5);
  EXPECT_NEAR(over_box[2], 0.4 * 255, 1.5);
  // Over the background, 11 mm out along x (outside the box, inside the sphere's disc).
  const Eigen::Vector3d side = r->camera.Project({11, 0, 0}, W, H);
  const uint8_t* over_bg = r->image.Pixel(static_cast<int>(side.x()), static_cast<int>(side.y()));
  EXPECT_NEAR(over_bg[0], 0, 1.5);
  EXPECT_NEAR(over_bg[1], 0.6 * 255, 1.5);
  EXPECT_NEAR(over_bg[2], 0.4 * 255, 1.5);
}

// The patch stays visible under a semi-transparent moving body.
TEST_F(RendererTest, PatchShowsThroughATransparentBodyAbove) {
  auto renderer = MakeRenderer(200, 200);
  ASSERT_TRUE(renderer);
  const TriangleMesh base = BoxMesh({-10, -2, -10}, {10, 0, 10}, 4);
  std::vector<float> highlight(base.vertices.size(), 0.0f);
  for (size_t i = 0; i < base.vertices.size(); ++i)
    if (base.vertices[i].y() == 0) highlight[i] = 1;  // the whole top face
  const TriangleMesh top = BoxMesh({-5, 0.5, -5}, {5, 5, 5}, 1);
  RenderBody bodies[2];
  bodies[0].mesh_B = &base;
  bodies[0].rgba = {0.5f, 0.5f, 0.5f, 1};
  bodies[0].highlight = highlight;
  bodies[0].highlight_rgba = {1, 0, 0, 1};
  bodies[1].mesh_B = &top;
  bodies[1].rgba = {0, 0, 1, 0.5f};
  RenderOptions opt;
  opt.camera.view = CameraView::kSuperior;
  opt.camera.projection = Projection::kOrthographic;
  opt.lighting = false;
  Expected<RenderResult> r = renderer->Render(bodies, opt);
  ASSERT_TRUE(r.ok());
  const Eigen::Vector3d c = r->camera.Project({0, 5, 0}, 200, 200);
  const uint8_t* p = r->image.Pixel(static_cast<int>(c.x()), static_cast<int>(c.y()));
  EXPECT_NEAR(p[0], 127.5, 1.5);  // 0.5·red patch + 0.5·blue body
  EXPECT_NEAR(p[1], 0, 1.5);
  EXPECT_NEAR(p[2], 127.5, 1.5);
}

// Lateral and medial look from opposite sides with the same up: silhouettes are mirror images.
TEST_F(RendererTest, LateralAndMedialSilhouettesAreMirrorImages) {
  auto renderer = MakeRenderer(160, 120);
  ASSERT_TRUE(renderer);
  const TriangleMesh a = BoxMesh({-10, -3, -6}, {10, 3, 6}, 1);
  const TriangleMesh b = SphereMesh({0, 6, 5}, 4, 32, 16);  // anterior of centre: breaks the symmetry
  RenderBody bodies[2];
  bodies[0].mesh_B = &a;
  bodies[1].mesh_B = &b;
  bodies[0].rgba = bodies[1].rgba = {0, 0, 0, 1};
  RenderOptions opt;
  opt.camera.projection = Projection::kOrthographic;
  opt.lighting = false;
  opt.camera.view = CameraView::kLateral;
  Expected<RenderResult> lat = renderer->Render(bodies, opt);
  opt.camera.view = CameraView::kMedial;
  Expected<RenderResult> med = renderer->Render(bodies, opt);
  ASSERT_TRUE(lat.ok() && med.ok());
  int64_t differ = 0, dark = 0;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      const bool l = lat->image.Pixel(x, y)[0] == 0, m = med->image.Pixel(159 - x, y)[0] == 0;
      differ += l != m;
      dark += l;
    }
  EXPECT_GT(dark, 1000);
  EXPECT_LE(differ, 2 * 120) << "at most a pixel column of rounding along the silhouette per row";
  // And the sphere is not in the middle, so the images themselves differ.
  EXPECT_NE(lat->image.rgba, med->image.rgba);
}

TEST_F(RendererTest, SuperiorViewPutsAnteriorAtTheTop) {
  auto renderer = MakeRenderer(100, 100);
  ASSERT_TRUE(renderer);
  const TriangleMesh s = SphereMesh({0, 0, 20}, 3, 24, 12);  // anterior = +z (default frame)
  const TriangleMesh base = BoxMesh({-20, -10, -20}, {20, -5, 20}, 1);
  RenderBody bodies[2];
  bodies[0].mesh_B = &s;
  bodies[0].rgba = {1, 0, 0, 1};
  bodies[1].mesh_B = &base;
  bodies[1].rgba = {0, 0, 1, 1};
  RenderOptions opt;
  opt.camera.view = CameraView::kSuperior;
  opt.lighting = false;
  Expected<RenderResult> r = renderer->Render(bodies, opt);
  ASSERT_TRUE(r.ok());
  const Counts red = CountPixels(r->image, [](const uint8_t* p) { return Is(p, 255, 0, 0); });
  ASSERT_GT(red.n, 10);
  EXPECT_LT(red.sy / red.n, 25);  // top quarter
  EXPECT_NEAR(red.sx / red.n, 50, 2);
}

// The triad in a frame with tilted anatomical directions: in the medial view the superior arrow
// points straight up and the medial direction (towards the viewer) is a dot at the centre; in the
// superior view the anterior arrow points up and superior is the dot. Without the option the corner
// is background.
TEST_F(RendererTest, TriadShowsTheAnatomicalDirectionsInTheCorner) {
  auto renderer = MakeRenderer(200, 200);
  ASSERT_TRUE(renderer);
  const TriangleMesh box = BoxMesh({-5, -5, -5}, {5, 5, 5}, 1);
  RenderBody body;
  body.mesh_B = &box;
  body.rgba = {0.5f, 0.5f, 0.5f, 1};
  RenderOptions opt;
  opt.lighting = false;
  opt.background = {1, 1, 1, 1};
  opt.focus_W = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-40), Eigen::Vector3d::Constant(40));  // the box small, mid-frame
  const double c = std::cos(0.4), s = std::sin(0.4);  // the frame turned 0.4 rad about world x
  opt.camera.anatomy.superior_W = {0, c, s};
  opt.camera.anatomy.anterior_W = {0, -s, c};
  opt.camera.anatomy.medial_W = {1, 0, 0};
  const TriadPlacement at = TriadPlacementFor(200, 200);
  EXPECT_EQ(at.length_px, 20);
  const auto colour = [](const uint8_t* p, int k) { return Is(p, kTriadRgb[k][0], kTriadRgb[k][1], kTriadRgb[k][2]); };
  const int half = at.length_px / 2;
  for (CameraView view : {CameraView::kMedial, CameraView::kSuperior}) {
    SCOPED_TRACE(std::string(CameraViewName(view)));
    opt.camera.view = view;
    opt.triad = false;
    Expected<RenderResult> plain = renderer->Render(std::span<const RenderBody>(&body, 1), opt);
    ASSERT_TRUE(plain.ok());
    EXPECT_TRUE(Is(plain->image.Pixel(at.centre_x, at.centre_y - half), 255, 255, 255));
    EXPECT_TRUE(Is(plain->image.Pixel(at.centre_x, at.centre_y), 255, 255, 255));
    opt.triad = true;
    Expected<RenderResult> r = renderer->Render(std::span<const RenderBody>(&body, 1), opt);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    const int up = view == CameraView::kMedial ? 0 : 1, toward = view == CameraView::kMedial ? 2 : 0;
    EXPECT_TRUE(colour(r->image.Pixel(at.centre_x, at.centre_y - half), up));
    EXPECT_TRUE(colour(r->image.Pixel(at.centre_x, at.centre_y), toward));
    // Nothing of the up arrow below the centre; the third arrow is horizontal (left or right).
    EXPECT_FALSE(colour(r->image.Pixel(at.centre_x, at.centre_y + half), up));
    const int third = 3 - up - toward;
    EXPECT_TRUE(colour(r->image.Pixel(at.centre_x - half, at.centre_y), third) ||
                colour(r->image.Pixel(at.centre_x + half, at.centre_y), third));
    // The body in the middle is untouched.
    EXPECT_TRUE(Is(r->image.Pixel(100, 100), plain->image.Pixel(100, 100)[0], plain->image.Pixel(100, 100)[1],
                   plain->image.Pixel(100, 100)[2]));
    // The labels are white glyphs on a dark box next to the tips: some pure white-ish and dark pixels
    // near the corner that the plain frame lacks.
    int dark = 0;
    for (int y = at.centre_y - 3 * at.length_px; y < 200; ++y)
      for (int x = 0; x < at.centre_x + 3 * at.length_px; ++x)
        if (r->image.Pixel(x, y)[0] < 120 && r->image.Pixel(x, y)[0] == r->image.Pixel(x, y)[1] &&
            r->image.Pixel(x, y)[1] == r->image.Pixel(x, y)[2])
          ++dark;
    EXPECT_GT(dark, 20);
  }
}

TEST_F(RendererTest, SmoothShadingIsBrightestFacingTheLight) {
  auto renderer = MakeRenderer(200, 200, 4);
  ASSERT_TRUE(renderer);
  const TriangleMesh s = SphereMesh({0, 0, 0}, 10, 64, 32);
  RenderBody body;
  body.mesh_B = &s;
  body.rgba = {0.8f, 0.8f, 0.8f, 1};
  RenderOptions opt;
  opt.camera.view = CameraView::kAnterior;
  opt.camera.projection = Projection::kOrthographic;
  opt.background = {0, 0, 0, 1};
  Expected<RenderResult> r = renderer->Render(std::span(&body, 1), opt);
  ASSERT_TRUE(r.ok());
  // The light comes from up-left of the viewer: the upper-left of the disc is brighter than the
  // lower-right, and neighbouring pixels inside the disc differ little (smooth, not faceted).
  const auto at = [&](double x, double y) { return r->camera.Project({x, y, std::sqrt(std::max(0.0, 100 - x * x - y * y))}, 200, 200); };
  const Eigen::Vector3d ul = at(-3.5, 4.5), lr = at(6, -6);
  const int bright = r->image.Pixel(int(ul.x()), int(ul.y()))[0], dim = r->image.Pixel(int(lr.x()), int(lr.y()))[0];
  EXPECT_GT(bright, dim + 60);
  int max_step = 0;
  for (int x = 70; x < 130; ++x)
    max_step = std::max(max_step, std::abs(r->image.Pixel(x + 1, 100)[0] - r->image.Pixel(x, 100)[0]));
  EXPECT_LE(max_step, 8);
}

TEST_F(RendererTest, FramesAreByteIdenticalAcrossRenderersAndThreads) {
  const TriangleMesh box = BoxMesh({-20, -5, -15}, {20, 5, 15}, 4);
  const TriangleMesh sphere = SphereMesh({0, 12, 0}, 8, 48, 24);
  std::vector<float> highlight(box.vertices.size());
  for (size_t i = 0; i < highlight.size(); ++i) highlight[i] = box.vertices[i].y() > 0 && box.vertices[i].x() > 0;
  const auto render = [&](Renderer& r, double angle) {
    RenderBody bodies[2];
    bodies[0].mesh_B = &box;
    bodies[0].highlight = highlight;
    bodies[1].mesh_B = &sphere;
    bodies[1].rgba = {0.6f, 0.7f, 0.9f, 0.5f};
    bodies[1].X_WB = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY());
    RenderOptions opt;
    opt.caption = "roll 2.5 deg";
    return r.Render(bodies, opt).value().image.rgba;
  };
  auto main_renderer = MakeRenderer(160, 120, 4);
  ASSERT_TRUE(main_renderer);
  std::vector<std::vector<uint8_t>> expected;
  for (int k = 0; k < 4; ++k) expected.push_back(render(*main_renderer, 0.3 * k));
  EXPECT_EQ(render(*main_renderer, 0.0), expected[0]) << "same renderer, same input";
  std::vector<std::vector<uint8_t>> got(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t)
    threads.emplace_back([&, t] {
      auto r = Renderer::Create(160, 120, 4);
      if (!r.ok()) return;
      for (int k = t; k < 4; k += 2) got[k] = render(**r, 0.3 * k);
    });
  for (auto& t : threads) t.join();
  for (int k = 0; k < 4; ++k) EXPECT_EQ(got[k], expected[k]) << "frame " << k;
}

// The caption is one size for every frame of an animation, whatever each frame's text: two frames
// whose captions differ in length have boxes of the same height (the old renderer halved the font
// of a frame whose caption was too wide, so the caption flickered between two sizes).
TEST_F(RendererTest, CaptionKeepsOneSizeAcrossFrames) {
  auto renderer = MakeRenderer(200, 120);
  ASSERT_TRUE(renderer);
  const TriangleMesh box = BoxMesh({-1, -1, -1}, {1, 1, 1}, 1);
  RenderBody body;
  body.mesh_B = &box;
  const auto box_height = [&](const std::string& caption) {
    RenderOptions opt;
    opt.background = {1, 1, 1, 1};
    opt.lighting = false;
    opt.caption = caption;
    const RgbaImage img = renderer->Render(std::span(&body, 1), opt).value().image;
    // Column x = 5 lies in the box's left padding: darkened background (255 · 35 % = 89), no glyph.
    int rows = 0;
    for (int y = 0; y < img.height; ++y) rows += Is(img.Pixel(5, y), 89, 89, 89);
    return rows;
  };
  const int short_caption = box_height("roll 2.5 deg");
  const int long_caption = box_height("horizontal -12.5 mm  f 19.80  A 45.60 mm2  D 0.120 mm");
  EXPECT_GT(short_caption, 0);
  EXPECT_EQ(short_caption, long_caption);
  // And readable: at least 12 px text (a line is taller than its pixel size).
  EXPECT_GE(short_caption, 12 + 4);
}

// A real font, anti-aliased: glyph edges blend (grey levels between the box and white), unlike a
// bitmap font's two levels; and the box width follows the monospaced advance.
TEST_F(RendererTest, CaptionIsAnAntiAliasedRealFont) {
  RgbaImage img{200, 40, std::vector<uint8_t>(200 * 40 * 4, 255)};
  ASSERT_TRUE(DrawCaption(img, "f 352.72 mm", 0, 0, 16).ok());
  std::set<int> levels;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) levels.insert(img.Pixel(x, y)[0]);
  EXPECT_GT(levels.size(), 10u) << "anti-aliased glyphs have many grey levels";
  const Expected<std::pair<int, int>> one = CaptionBoxSize("0", 16), eleven = CaptionBoxSize("f 352.72 mm", 16);
  ASSERT_TRUE(one.ok() && eleven.ok());
  const int pad = (11 * one->first - eleven->first) / 20;  // box = chars·advance + 2·pad
  EXPECT_GT(pad, 0);
  EXPECT_EQ(eleven->first - 2 * pad, 11 * (one->first - 2 * pad));
  // One size for all captions: the largest that fits the widest.
  const std::vector<std::string> captions = {"x 1 mm", std::string(60, 'x')};
  const Expected<int> px = CaptionPixelSize(captions, 320, 16);
  ASSERT_TRUE(px.ok());
  EXPECT_LT(*px, 16);
  EXPECT_LE(CaptionBoxSize(captions[1], *px)->first + 8, 320);
  EXPECT_GT(CaptionBoxSize(captions[1], *px + 1)->first + 8, 320);
}

// A flat face shades uniformly: the track's top face (marching cubes of its 0/1 field at iso 1, the
// surface the renderer drew before the display surface moved to the boundary), in the report's
// oblique view, orthographic so that one normal gives one shade. Every triangle of the top face is
// sampled, up to its edges: at its centroid and half way from there to each corner. With vertex
// normals smoothed across the 90° edges, the triangles along the rim and the one cut across the
// groove's concave corner were shaded with the walls' normals (a dark notch at the groove's end).
TEST_F(RendererTest, EveryTriangleOfAFlatFaceShadesLikeTheFace) {
  ShapeSpec track;
  track.kind = ShapeSpec::Kind::kTrack;
  track.size_vox = {40, 8, 21};
  track.track_width_vox = 11;
  track.track_depth_vox = 3;
  track.track_length_vox = 24;
  const VoxelGrid grid = MakeShapeGrid(track, 1.0, {0, 0, 0});
  const TriangleMesh mesh = RunMarchingCubes(grid, MarchingCubesOptions{}).mesh;  // iso 1
  auto renderer = MakeRenderer(400, 240);
  ASSERT_TRUE(renderer);
  RenderBody body;
  body.mesh_B = &mesh;
  body.X_WB = grid.X_WG();
  body.rgba = {0.8f, 0.8f, 0.8f, 1};
  RenderOptions opt;
  opt.camera.view = CameraView::kOblique;  // the report's view, where the notch showed
  opt.camera.projection = Projection::kOrthographic;  // a flat face is then one shade
  opt.background = {0, 0, 1, 1};
  Expected<RenderResult> r = renderer->Render(std::span(&body, 1), opt);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  double top = -1e300;
  for (const Eigen::Vector3d& p : mesh.vertices) top = std::max(top, p.y());
  std::map<int, int> histogram;
  std::vector<std::pair<Eigen::Vector3d, int>> samples;  // (grid point, shade)
  int triangles = 0;
  bool corner_sampled = false;  // the triangle across the groove end's concave corner
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (a.y() != top || b.y() != top || c.y() != top || n.norm() < 1e-9) continue;
    ++triangles;
    const Eigen::Vector3d centroid = (a + b + c) / 3;
    if ((centroid - Eigen::Vector3d(23.67, top, 15.67)).norm() < 0.1) corner_sampled = true;
    for (const Eigen::Vector3d& p : std::array<Eigen::Vector3d, 4>{centroid, (centroid + a) / 2, (centroid + b) / 2, (centroid + c) / 2}) {
      const Eigen::Vector3d px = r->camera.Project(grid.X_WG() * p, 400, 240);
      const int shade = r->image.Pixel(int(px.x()), int(px.y()))[0];
      ++histogram[shade];
      samples.push_back({p, shade});
    }
  }
  ASSERT_GT(triangles, 500);
  EXPECT_TRUE(corner_sampled) << "the groove end's corner triangle (24,7,15)-(23,7,16)-(24,7,16)";
  const int reference = std::max_element(histogram.begin(), histogram.end(),
                                         [](auto x, auto y) { return x.second < y.second; })->first;
  int off = 0;
  for (const auto& [p, shade] : samples)
    if (std::abs(shade - reference) > 2) {
      if (off < 5)
        ADD_FAILURE() << "grid point (" << p.x() << ", " << p.y() << ", " << p.z() << ") shade " << shade << ", face "
                      << reference;
      ++off;
    }
  EXPECT_EQ(off, 0) << "of " << samples.size() << " top-face samples";
}

// ShadingNormals against analytic normals: a box's corners take their own face's normal (90° edges
// are creases), a fine sphere's are radial, and an unwelded copy of a vertex is smoothed across.
TEST(ShadingNormals, BoxCornersAreFaceNormalsAndSphereNormalsAreRadial) {
  const TriangleMesh box = BoxMesh({0, 0, 0}, {2, 3, 4}, 1);
  const ShadingMesh s = ShadingNormals(box);
  ASSERT_EQ(s.indices.size(), 3 * box.triangles.size());
  for (size_t t = 0; t < box.triangles.size(); ++t) {
    const auto& tri = box.triangles[t];
    const Eigen::Vector3d n = (box.vertices[tri[1]] - box.vertices[tri[0]])
                                  .cross(box.vertices[tri[2]] - box.vertices[tri[0]]).normalized();
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = s.indices[3 * t + c];
      EXPECT_LT((s.normals[v].cast<double>() - n).norm(), 1e-6);
      EXPECT_EQ(s.positions[v], box.vertices[tri[c]].cast<float>());
      EXPECT_EQ(s.source_vertex[v], tri[c]);
    }
  }
  EXPECT_EQ(s.positions.size(), 24u) << "a box has 8 corners, each split into its 3 faces";

  // A UV sphere of radius 10 with 64 × 32 quads: every shading normal within 3° of radial.
  TriangleMesh sphere;
  const int nu = 64, nv = 32;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = std::numbers::pi * j / nv, ph = 2 * std::numbers::pi * i / nu;
      sphere.vertices.push_back(10.0 * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  const auto id = [&](int i, int j) { return j * nu + (i % nu); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      // Counter-clockwise seen from outside (θ̂ × φ̂ = r̂); the triangles with two pole corners are left out.
      if (j > 0) sphere.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
      if (j < nv - 1) sphere.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
    }
  // The poles are nu copies of one point: smoothed across as one vertex.
  const ShadingMesh ss = ShadingNormals(sphere);
  for (size_t v = 0; v < ss.positions.size(); ++v) {
    const Eigen::Vector3d radial = ss.positions[v].cast<double>().normalized();
    EXPECT_LT(std::acos(std::min(1.0, radial.dot(ss.normals[v].cast<double>()))), 3.0 * std::numbers::pi / 180)
        << "vertex " << v;
  }
  EXPECT_EQ(ss.positions.size(), sphere.vertices.size()) << "no crease on a fine sphere: no vertex split";
}

TEST_F(RendererTest, BadInputsAreErrors) {
  EXPECT_FALSE(Renderer::Create(0, 10).ok());
  EXPECT_EQ(Renderer::Create(10, 9000).error().field, "size");
  Expected<CameraView> v = ParseCameraView("sideways");
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().field, "view");
  EXPECT_NE(v.error().message.find("oblique"), std::string::npos);
  EXPECT_EQ(*ParseCameraView("posterior"), CameraView::kPosterior);
  CameraOptions o;
  o.anatomy.anterior_W = {0, 2, 0};  // parallel to superior
  Expected<Camera> cam = FrameCamera(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()), 1, o);
  ASSERT_FALSE(cam.ok());
  EXPECT_EQ(cam.error().field, "anatomy");

  auto renderer = MakeRenderer(32, 32);
  ASSERT_TRUE(renderer);
  const TriangleMesh box = BoxMesh({0, 0, 0}, {1, 1, 1}, 1);
  std::vector<float> wrong(3, 1.0f);
  RenderBody body;
  body.mesh_B = &box;
  body.highlight = wrong;
  Expected<RenderResult> r = renderer->Render(std::span(&body, 1), {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "highlight");
  body.highlight = {};
  body.heat = wrong;
  EXPECT_EQ(renderer->Render(std::span(&body, 1), {}).error().field, "heat");
  body.heat = {};
  body.rgba = {2, 0, 0, 1};
  EXPECT_EQ(renderer->Render(std::span(&body, 1), {}).error().field, "rgba");
  const TriangleMesh empty;
  body.mesh_B = &empty;
  body.rgba = {1, 0, 0, 1};
  EXPECT_EQ(renderer->Render(std::span(&body, 1), {}).error().field, "focus");
}

}  // namespace
}  // namespace jointsynth
