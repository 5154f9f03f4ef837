// See contact_depth.h.
#include "sim/run/contact_depth.h"

#include <algorithm>
#include <cmath>


namespace jointsynth {
namespace {

// The points of `points` (a TriangleMesh's vertices only) for NearestVertexIndices.
TriangleMesh PointCloud(std::vector<Eigen::Vector3d> points) {
  TriangleMesh cloud;
  cloud.vertices = std::move(points);
  return cloud;
}

}  // namespace

ContactDepth::ContactDepth(const Scene& scene, const BodySurfaces& surfaces)
    : scene_(scene),
      measure_(scene.spec.motion.criterion == Criterion::kCongruence && scene.congruence ? DepthMeasure::kCompression
                                                                                          : DepthMeasure::kPenetration) {
  if (measure_ == DepthMeasure::kCompression) return;
  for (int b = 0; b < 2; ++b) {
    const TriangleMesh& own = b == 0 ? scene.fixed_surface_W : scene.moving_surface_W;
    Solid& solid = solid_[b];
    if (!own.triangles.empty()) {
      solid.mesh_W0 = own;
    } else {  // a shape or a label map: its display surface, placed
      const TriangleMesh& display_G = b == 0 ? surfaces.fixed_G() : surfaces.moving_G();
      const Eigen::Isometry3d X_WG = b == 0 ? surfaces.X_WFixed() : surfaces.X_WMoving(Eigen::Isometry3d::Identity());
      solid.mesh_W0.triangles = display_G.triangles;
      solid.mesh_W0.vertices.reserve(display_G.vertices.size());
      for (const Eigen::Vector3d& p : display_G.vertices) solid.mesh_W0.vertices.push_back(X_WG * p);
    }
    for (const Eigen::Vector3d& p : solid.mesh_W0.vertices) solid.box_W0.extend(p);
    solid.tree = std::make_unique<TriangleBvh>(solid.mesh_W0);
  }
}

const char* ContactDepth::quantity() const {
  return measure_ == DepthMeasure::kCompression ? "compression" : "penetration";
}

std::vector<float> ContactDepth::Depth_mm(SurfaceBody body, std::span<const Eigen::Vector3d> points_W0,
                                          const Eigen::Isometry3d& motion_W) const {
  return measure_ == DepthMeasure::kCompression ? Compression(body, points_W0, motion_W)
                                                 : Penetration(body, points_W0, motion_W);
}

std::vector<float> ContactDepth::Penetration(SurfaceBody body, std::span<const Eigen::Vector3d> points_W0,
                                             const Eigen::Isometry3d& motion_W) const {
  // A point of one body, expressed where the other body's surface lies at its zero motion.
  const bool fixed = body == SurfaceBody::kFixed;
  const Solid& other = solid_[fixed ? 1 : 0];
  const Eigen::Isometry3d X_other = fixed ? motion_W.inverse() : motion_W;
  std::vector<float> depth(points_W0.size(), 0.0f);
  if (other.tree->triangle_count() == 0) return depth;
  for (size_t i = 0; i < points_W0.size(); ++i) {
    const Eigen::Vector3d q = X_other * points_W0[i];
    if (!other.box_W0.contains(q)) continue;  // outside the other body's box: not inside it
    const double s = other.tree->SignedDistance_mm(q);
    if (s < 0) depth[i] = static_cast<float>(-s);
  }
  return depth;
}

std::vector<float> ContactDepth::Compression(SurfaceBody body, std::span<const Eigen::Vector3d> points_W0,
                                             const Eigen::Isometry3d& motion_W) const {
  const CongruenceBodies& c = *scene_.congruence;
  const SurfaceSamples& samples = c.moving_samples_M;
  const Eigen::Isometry3d X_WF = scene_.fixed.grid().X_WG(), X_WM0 = scene_.moving.grid().X_WG();
  const Eigen::Isometry3d X_FM = X_WF.inverse() * motion_W * X_WM0;
  const bool per_sample = samples.has_layer_thickness();
  const double uniform_h = scene_.spec.congruence.cartilage_mm;
  std::vector<float> depth(points_W0.size(), 0.0f);
  const double reach2 = kSampleReach_mm * kSampleReach_mm;
  if (body == SurfaceBody::kMoving) {
    // The layer's compression at each point itself, h − s(point), with the thickness of its nearest
    // sample where the samples carry their own (a point with no sample within reach has no layer).
    const Eigen::Isometry3d X_MW0 = X_WM0.inverse();
    std::vector<Eigen::Vector3d> points_M;
    points_M.reserve(points_W0.size());
    for (const Eigen::Vector3d& q : points_W0) points_M.push_back(X_MW0 * q);
    std::vector<int32_t> nearest;
    if (per_sample) nearest = NearestVertexIndices(PointCloud(points_M), PointCloud(samples.points_G_mm()), kSampleReach_mm);
    for (size_t v = 0; v < points_M.size(); ++v) {
      double h = uniform_h;
      if (per_sample) {
        const int32_t s = nearest[v];
        h = s >= 0 && (samples.points_G_mm()[s] - points_M[v]).squaredNorm() <= reach2 ? samples.layer_thickness_mm()[s] : 0.0;
      }
      depth[v] = static_cast<float>(std::max(0.0, h - c.fixed_field_F->Distance_mm(X_FM * points_M[v])));
    }
    return depth;
  }
  // The compressed samples' feet on the fixed surface, and their compressions.
  std::vector<Eigen::Vector3d> feet_W;
  std::vector<float> foot_p;
  for (int64_t i = 0; i < samples.size(); ++i) {
    const Eigen::Vector3d x_F = X_FM * samples.points_G_mm()[i];
    const double h = per_sample ? samples.layer_thickness_mm()[i] : uniform_h;
    const DistanceSample d = c.fixed_field_F->Evaluate(x_F, false);
    if (!(h - d.distance_mm > 0)) continue;
    feet_W.push_back(X_WF * (x_F - d.distance_mm * d.gradient_F));
    foot_p.push_back(static_cast<float>(h - d.distance_mm));
  }
  if (feet_W.empty()) return depth;
  // Only points near the feet are searched (a far point would search ring after empty ring).
  Eigen::AlignedBox3d near_W;
  for (const Eigen::Vector3d& f : feet_W) near_W.extend(f);
  near_W.min().array() -= kSampleReach_mm;
  near_W.max().array() += kSampleReach_mm;
  std::vector<size_t> asked;
  std::vector<Eigen::Vector3d> asked_W;
  for (size_t v = 0; v < points_W0.size(); ++v)
    if (near_W.contains(points_W0[v])) {
      asked.push_back(v);
      asked_W.push_back(points_W0[v]);
    }
  const TriangleMesh feet = PointCloud(feet_W);
  const std::vector<int32_t> nearest = NearestVertexIndices(PointCloud(asked_W), feet, kSampleReach_mm);
  for (size_t k = 0; k < asked.size(); ++k)
    if (const int32_t s = nearest[k]; s >= 0 && (feet.vertices[s] - asked_W[k]).squaredNorm() <= reach2)
      depth[asked[k]] = foot_p[s];
  return depth;
}

}  // namespace jointsynth
