// Tests sim/run/contact_depth.h against analytic depths: a sphere (R = 8 mm) pressed into a box's flat
// top (y = 5 mm) by δ, and the same sphere on a plate through a uniform congruence layer of h = 1.5 mm.
//  - Penetration: a point (r, 5, 0) of the top lies R − √(r² + (R − δ)²) inside the sphere (its distance
//    to the sphere's surface), and a point c + R·u of the sphere lies 5 − y inside the box.
//  - Compression: a sample x of the sphere is compressed by h − (y − 5) (the plate's distance field is
//    y − 5 above it); a point (r, 5, 0) of the plate takes the compression of the sample above it,
//    h − (c_y − √(R² − r²) − 5), to within the samples' spacing.
#include "sim/run/contact_depth.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/run/body_surfaces.h"
#include "sim/scene/scene.h"
#include "sim/scene/scene_file.h"
#include "sim/search/contact_model.h"

namespace jointsynth {
namespace {

constexpr double kR = 8.0;

Scene SphereOnBox(double centre_y, bool congruence) {
  std::string text = R"(version = 1
method = "robust"

[[body]]
name = "box"
fixed = true
voxel_mm = 0.5
shape = { box = [160, 20, 120] }  # voxels: 80 × 10 × 60 mm
center_mm = [0.0, 0.0, 0.0]

[[body]]
name = "sphere"
voxel_mm = 0.5
shape = { ellipsoid = [32, 32, 32] }  # R = 8 mm
center_mm = [0.0, )" + std::to_string(centre_y) + R"(, 0.0]

[motion]
step = "yaw"
from = 0.0
to = 1.0
by = 1.0
)";
  if (congruence)
    text += R"(criterion = "congruence"

[congruence]
layer = "uniform"
cartilage_mm = 1.5

[load]
load_mm3 = 20.0
direction = [0.0, -1.0, 0.0]
)";
  Expected<SceneSpec> spec = ParseSceneString(text, "sphere.toml");
  EXPECT_TRUE(spec.ok()) << spec.error().ToString();
  Expected<Scene> scene = BuildScene(*std::move(spec), 2);
  EXPECT_TRUE(scene.ok()) << scene.error().ToString();
  return *std::move(scene);
}

std::vector<Eigen::Vector3d> TopPoints(double r_max, double dr) {
  std::vector<Eigen::Vector3d> points;
  for (double r = 0; r <= r_max + 1e-9; r += dr) points.push_back({r, 5.0, 0.0});
  return points;
}

TEST(ContactDepth, PenetrationOfASpherePressedIntoABoxIsTheDistanceInsideTheOtherBody) {
  const double delta = 1.2;
  const Scene scene = SphereOnBox(5 + kR - delta, false);
  const BodySurfaces surfaces(scene.fixed, scene.moving, ThesisAreaOptions(scene.spec), false);
  const ContactDepth depth(scene, surfaces);
  ASSERT_EQ(depth.measure(), DepthMeasure::kPenetration);
  EXPECT_STREQ(depth.quantity(), "penetration");
  const Eigen::Vector3d c(0, 5 + kR - delta, 0);
  const std::vector<Eigen::Vector3d> top = TopPoints(8, 0.25);
  for (const double down : {0.0, 0.5}) {  // the moving body moved down by 0.5 mm presses 0.5 mm deeper
    const Eigen::Isometry3d motion(Eigen::Translation3d(0, -down, 0));
    const std::vector<float> d = depth.Depth_mm(SurfaceBody::kFixed, top, motion);
    ASSERT_EQ(d.size(), top.size());
    for (size_t i = 0; i < top.size(); ++i) {
      const double r = top[i].x();
      const double exact = std::max(0.0, kR - std::hypot(r, kR - delta - down));
      // The sphere is its voxels' display surface (marching cubes of the occupancy): within half a voxel.
      EXPECT_NEAR(d[i], exact, 0.25) << "r " << r << " down " << down;
    }
    // Points of the sphere itself (at the moved pose, given at the zero motion): 5 − y inside the box,
    // whose voxel-aligned faces are exact.
    std::vector<Eigen::Vector3d> on_sphere;
    for (int k = 0; k <= 40; ++k) {
      const double a = M_PI * k / 80;  // from straight down to the equator
      on_sphere.push_back(c + kR * Eigen::Vector3d(std::sin(a), -std::cos(a), 0));
    }
    const std::vector<float> m = depth.Depth_mm(SurfaceBody::kMoving, on_sphere, motion);
    for (size_t k = 0; k < on_sphere.size(); ++k)
      EXPECT_NEAR(m[k], std::max(0.0, 5 - (on_sphere[k].y() - down)), 1e-4) << k;
  }
}

TEST(ContactDepth, CompressionOfTheCongruenceLayerIsTheSamplesOwnAndReachesThePlateBelowThem) {
  const double h = 1.5, gap = 0.4;  // the sphere's lowest point 0.4 mm above the plate: 1.1 mm compressed
  const Scene scene = SphereOnBox(5 + kR + gap, true);
  ASSERT_TRUE(scene.congruence);
  const BodySurfaces surfaces(scene.fixed, scene.moving, ThesisAreaOptions(scene.spec), false);
  const ContactDepth depth(scene, surfaces);
  ASSERT_EQ(depth.measure(), DepthMeasure::kCompression);
  const SurfaceSamples& samples = scene.congruence->moving_samples_M;
  const Eigen::Isometry3d X_WM = scene.moving.grid().X_WG();
  std::vector<Eigen::Vector3d> samples_W;
  for (const Eigen::Vector3d& x : samples.points_G_mm()) samples_W.push_back(X_WM * x);
  const Eigen::Isometry3d motion(Eigen::Translation3d(0.3, -0.2, 0.1));
  const std::vector<float> m = depth.Depth_mm(SurfaceBody::kMoving, samples_W, motion);
  int compressed = 0;
  for (size_t i = 0; i < samples_W.size(); ++i) {
    const double y = (motion * samples_W[i]).y();
    EXPECT_NEAR(m[i], std::max(0.0, h - (y - 5)), 0.02) << i;
    compressed += m[i] > 0;
  }
  EXPECT_GT(compressed, 20);
  // The plate under the sphere: the compression of the sample above each point, to within what the
  // samples' spacing changes it by (the compression's slope along the plate is r/√(R² − r²)).
  const double cy = 5 + kR + gap - 0.2;  // after the motion
  const Eigen::Vector3d shift(0.3, 0, 0.1);
  const std::vector<Eigen::Vector3d> top = TopPoints(5, 0.25);
  std::vector<Eigen::Vector3d> plate;
  for (const Eigen::Vector3d& p : top) plate.push_back(p + shift);
  const std::vector<float> d = depth.Depth_mm(SurfaceBody::kFixed, plate, motion);
  for (size_t i = 0; i < top.size(); ++i) {
    const double r = top[i].x();
    const double exact = h - (cy - std::sqrt(kR * kR - r * r) - 5);
    const double slope = r / std::sqrt(kR * kR - r * r);
    if (exact > 0.1 + 0.75 * slope) {
      EXPECT_NEAR(d[i], exact, 0.05 + 0.75 * slope) << "r " << r;
    } else if (exact < -0.1 - 0.75 * slope) {
      EXPECT_EQ(d[i], 0.0f) << "r " << r;
    }
  }
  // A point far from the sphere takes nothing.
  const Eigen::Vector3d far[] = {{30, 5, 20}};
  EXPECT_EQ(depth.Depth_mm(SurfaceBody::kFixed, far, motion)[0], 0.0f);
}

}  // namespace
}  // namespace jointsynth
