#pragma once
// Analytic signed distance fields and a sphere body for the Winkler-layer tests
// (tests/voxel/contact/winkler_layer_test.cc, tests/sim/search/load_solve_test.cc), written
// independently of the code under test.

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "tests/voxel/geometry/mesh_fixtures.h"
#include "voxel/base/body.h"
#include "voxel/contact/surface_samples.h"
#include "voxel/contact/winkler_layer.h"
#include "voxel/geometry/mesh_voxelize.h"

namespace jointsynth::winkler_test {

// The half-space below the plane n·x = offset (n unit): s = n·x − offset, ∇s = n, H = 0.
class PlaneField final : public DistanceField {
 public:
  PlaneField(const Eigen::Vector3d& n, double offset) : n_(n.normalized()), offset_(offset) {}
  DistanceSample Evaluate(const Eigen::Vector3d& p, bool) const override {
    DistanceSample s;
    s.distance_mm = n_.dot(p) - offset_;
    s.gradient_F = n_;
    s.in_band = true;
    return s;
  }
  double Distance_mm(const Eigen::Vector3d& p) const override { return n_.dot(p) - offset_; }
  double GradientBound() const override { return 1.0; }
  double band_inside_mm() const override { return std::numeric_limits<double>::infinity(); }
  double band_outside_mm() const override { return std::numeric_limits<double>::infinity(); }

 private:
  Eigen::Vector3d n_;
  double offset_;
};

// A solid ball of radius r about c: s = |x − c| − r, ∇s = u, H = (I − u uᵀ)/|x − c|.
class BallField final : public DistanceField {
 public:
  BallField(const Eigen::Vector3d& c, double r) : c_(c), r_(r) {}
  DistanceSample Evaluate(const Eigen::Vector3d& p, bool want_hessian) const override {
    DistanceSample s;
    const Eigen::Vector3d q = p - c_;
    const double len = q.norm();
    s.distance_mm = len - r_;
    s.gradient_F = q / len;
    if (want_hessian) s.hessian_F = (Eigen::Matrix3d::Identity() - s.gradient_F * s.gradient_F.transpose()) / len;
    s.in_band = true;
    return s;
  }
  double Distance_mm(const Eigen::Vector3d& p) const override { return (p - c_).norm() - r_; }
  double GradientBound() const override { return 1.0; }
  double band_inside_mm() const override { return r_; }
  double band_outside_mm() const override { return std::numeric_limits<double>::infinity(); }

 private:
  Eigen::Vector3d c_;
  double r_;
};

// An icosphere of radius r about the origin of its grid frame, with its voxel body (voxel_mm) and
// surface samples. The mesh is put in the grid frame G of the voxelised body.
struct SphereBody {
  TriangleMesh mesh_G;
  VoxelBody body;
  SurfaceSamples samples;
};

inline SphereBody MakeSphereBody(double r, int levels, double voxel_mm) {
  mesh_test::SubdividedIcosahedron ico = mesh_test::SubdivideIcosahedron(levels);
  TriangleMesh mesh_W;
  for (const auto& p : ico.vertices) mesh_W.vertices.push_back(p.normalized() * r);
  mesh_W.triangles = ico.triangles;
  VoxelGrid grid = VoxelizeMesh(mesh_W, voxel_mm).value();
  SphereBody s;
  s.mesh_G = mesh_W;
  const Eigen::Isometry3d X_GW = grid.X_WG().inverse();
  for (auto& v : s.mesh_G.vertices) v = X_GW * v;
  s.body = VoxelBody("sphere", std::move(grid));
  s.samples = SurfaceSamples::Build(s.mesh_G, s.body, 2 * voxel_mm).value();
  return s;
}

}  // namespace jointsynth::winkler_test
