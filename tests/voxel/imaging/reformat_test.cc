// Tests voxel/imaging/reformat.h: every voxel keeps its world position, against the index-to-world map of
// voxel/imaging/volume.h (not against the reformat code's own arithmetic).
#include "voxel/imaging/reformat.h"

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

ImageGeometry Oblique() {
  ImageGeometry g;
  g.dims = {5, 4, 3};
  g.spacing_mm = {0.625, 0.8, 1.05};
  g.origin_mm = {12.0, -7.5, 40.25};
  g.direction = (Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  return g;
}

ScalarImage Numbered(const ImageGeometry& g) {
  ScalarImage img;
  img.geometry = g;
  img.data.resize(g.size());
  for (int64_t v = 0; v < g.size(); ++v) img.data[v] = static_cast<float>(v);  // the old linear index
  return img;
}

TEST(ParseAxesSpec, ReadsPermutationsAndFlips) {
  auto s = ParseAxesSpec("x,-z,y");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->old_axis, (std::array<int, 3>{0, 2, 1}));
  EXPECT_EQ(s->flip, (std::array<bool, 3>{false, true, false}));
  EXPECT_EQ(s->ToString(), "x,-z,y");
  auto t = ParseAxesSpec(" -k , +i , j ");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->ToString(), "-z,x,y");
}

TEST(ParseAxesSpec, RejectsBadSpecsNamingTheField) {
  for (const char* bad : {"", "x,y", "x,y,z,x", "x,x,y", "x,y,w", "x,,y", "x,y,", "--x,y,z"}) {
    SCOPED_TRACE(bad);
    auto s = ParseAxesSpec(bad);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().field, "axes");
    EXPECT_EQ(s.error().ToString().find('\n'), std::string::npos);
  }
}

TEST(ReformatImage, EveryVoxelKeepsItsWorldPosition) {
  const ScalarImage img = Numbered(Oblique());
  const ImageGeometry& g = img.geometry;
  for (const char* spec : {"x,y,z", "x,-z,y", "-y,-x,-z", "z,x,-y", "-z,y,x"}) {
    SCOPED_TRACE(spec);
    const ScalarImage out = ReformatImage(img, *ParseAxesSpec(spec));
    ASSERT_EQ(out.geometry.size(), g.size());
    // The direction stays orthonormal and the volume of a voxel unchanged.
    EXPECT_LT((out.geometry.direction.transpose() * out.geometry.direction -
               Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(out.geometry.spacing_mm.prod(), g.spacing_mm.prod(), 1e-12);
    for (int k = 0; k < out.geometry.dims.z(); ++k)
      for (int j = 0; j < out.geometry.dims.y(); ++j)
        for (int i = 0; i < out.geometry.dims.x(); ++i) {
          const int64_t v = static_cast<int64_t>(out.at(i, j, k));
          const Eigen::Vector3d old_ijk(v % g.dims.x(), (v / g.dims.x()) % g.dims.y(),
                                        v / (g.dims.x() * g.dims.y()));
          const Eigen::Vector3d p_new = out.geometry.IndexToWorld_mm(Eigen::Vector3d(i, j, k));
          const Eigen::Vector3d p_old = g.IndexToWorld_mm(old_ijk);
          ASSERT_LT((p_new - p_old).norm(), 1e-9) << i << " " << j << " " << k;
        }
  }
}

TEST(ReformatImage, XMinusZYMovesTheVoxelsAsDocumented) {
  const ScalarImage img = Numbered(Oblique());
  const ScalarImage out = ReformatImage(img, *ParseAxesSpec("x,-z,y"));
  const Eigen::Vector3i& d = img.geometry.dims;
  EXPECT_EQ(out.geometry.dims, Eigen::Vector3i(d.x(), d.z(), d.y()));
  EXPECT_EQ(out.geometry.spacing_mm, Eigen::Vector3d(0.625, 1.05, 0.8));
  for (int k = 0; k < d.y(); ++k)
    for (int j = 0; j < d.z(); ++j)
      for (int i = 0; i < d.x(); ++i) EXPECT_EQ(out.at(i, j, k), img.at(i, k, d.z() - 1 - j));
}

TEST(ReformatImage, LabelsMoveLikeScalarsAndTheInverseRestoresTheImage) {
  LabelImage labels;
  labels.geometry = Oblique();
  labels.data.resize(labels.geometry.size());
  for (int64_t v = 0; v < labels.geometry.size(); ++v) labels.data[v] = static_cast<uint16_t>(v * 7);
  const AxesSpec spec = *ParseAxesSpec("z,-x,-y");
  const LabelImage out = ReformatImage(labels, spec);
  // Inverse of "new a = ±old axis(a)": old axis(a) = ±new a.
  AxesSpec inverse;
  for (int a = 0; a < 3; ++a) {
    inverse.old_axis[spec.old_axis[a]] = a;
    inverse.flip[spec.old_axis[a]] = spec.flip[a];
  }
  const LabelImage back = ReformatImage(out, inverse);
  EXPECT_EQ(back.data, labels.data);
  EXPECT_EQ(back.geometry.dims, labels.geometry.dims);
  EXPECT_LT((back.geometry.origin_mm - labels.geometry.origin_mm).norm(), 1e-12);
  EXPECT_LT((back.geometry.direction - labels.geometry.direction).norm(), 1e-15);
}

TEST(AxesTowardsLps, AlignsIndexAxesWithLeftPosteriorSuperior) {
  // A sagittal acquisition: i runs towards −S (feet), j towards +P, k towards −L, tilted by 10°.
  ImageGeometry g = Oblique();
  Eigen::Matrix3d perm;
  perm.col(0) = Eigen::Vector3d(0, 0, -1);
  perm.col(1) = Eigen::Vector3d(0, 1, 0);
  perm.col(2) = Eigen::Vector3d(-1, 0, 0);
  g.direction = Eigen::AngleAxisd(0.17, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix() * perm;
  const AxesSpec spec = AxesTowardsLps(g);
  EXPECT_EQ(spec.ToString(), "-z,y,-x");
  const ImageGeometry out = ReformatGeometry(g, spec);
  for (int a = 0; a < 3; ++a) EXPECT_GT(out.direction(a, a), 0.95) << out.direction;
}

}  // namespace
}  // namespace jointsynth
