#pragma once
// ContactDepth: how hard the two bodies press on each other at a step, at points of either body's
// surface, for the contact map (sim/run/run_report.h) and the exports (sim/run/surface_export.h).
//
// What "depth" means follows the scene's criterion, because the criteria press differently:
//  - Hamilton's criterion and the contact-area criterion press the bones into each other (overlap
//    volume V0), so the depth is the penetration: at a point p on one body's surface, how far it lies
//    inside the other body, max(0, −s_other(p)), with s_other the exact signed distance to the other
//    body's closed surface (voxel/distance/triangle_bvh.h: negative inside). The other body's surface
//    is its own mesh for a mesh body (scene.*_surface_W) and its display surface (marching cubes of
//    its occupancy at ½, sim/run/body_surfaces.h) for a shape or a label map.
//  - The congruence criterion presses the talus's surface samples into the cartilage layer
//    (voxel/contact/winkler_layer.h), so the depth is the layer's compression p_i = max(0, h_i − s(x_i))
//    at each moving-body sample x_i (s the fixed body's distance field, h_i the sample's layer
//    thickness), exactly as the criterion's energy reads it; the pressure there is k·e'(p_i), about
//    k·p_i. A point x of the moving body is compressed by max(0, h − s(x)) itself, h the layer's
//    thickness there: the uniform cartilage_mm, or where the layer fills the scanned joint space the
//    thickness of x's nearest sample (none, so 0, beyond kSampleReach_mm). A point of the fixed body takes
//    that of the compressed sample whose foot on the fixed surface, x_i − s(x_i)·∇s(x_i), lies nearest
//    to it, within kSampleReach_mm: the pressure a sample exerts acts on the fixed surface there.
//
// Frames: points are given in world mm with the body at its zero motion (the fixed body never moves;
// the moving body's points are moved by the step's motion_W, transforms.csv's world → world motion).
// Results are deterministic and independent of thread count (ContactDepth is const and serial).

#include <memory>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "sim/run/body_surfaces.h"
#include "sim/scene/scene.h"
#include "voxel/distance/triangle_bvh.h"
#include "voxel/geometry/triangle_mesh.h"

namespace jointsynth {

enum class DepthMeasure {
  kPenetration,  // how far a point lies inside the other body (Hamilton, contact area)
  kCompression,  // the cartilage layer's compression (congruence)
};

class ContactDepth {
 public:
  /// How far a point may lie from the sample whose compression it takes (mm): the largest spacing of
  /// the congruence samples (SurfaceSamples::kMaxSampleEdge_mm).
  static constexpr double kSampleReach_mm = 1.0;

  /// For `scene` (which must outlive this object); `surfaces` gives the display surfaces of bodies that
  /// have no mesh of their own (BodySurfaces of the same scene; only read here).
  ContactDepth(const Scene& scene, const BodySurfaces& surfaces);

  DepthMeasure measure() const { return measure_; }
  /// "penetration" or "compression": the quantity's name, for captions, colour bars and array names.
  const char* quantity() const;

  /// The depth (mm, ≥ 0, 0 where the bodies do not press) at each of `points_W0`: points of `body`'s
  /// surface in world mm at the zero motion, with the moving body moved by `motion_W`.
  std::vector<float> Depth_mm(SurfaceBody body, std::span<const Eigen::Vector3d> points_W0,
                              const Eigen::Isometry3d& motion_W) const;

 private:
  struct Solid {  // one body's closed surface in world mm at the zero motion, and its tree
    TriangleMesh mesh_W0;
    std::unique_ptr<TriangleBvh> tree;
    Eigen::AlignedBox3d box_W0;
  };
  std::vector<float> Penetration(SurfaceBody body, std::span<const Eigen::Vector3d> points_W0,
                                 const Eigen::Isometry3d& motion_W) const;
  std::vector<float> Compression(SurfaceBody body, std::span<const Eigen::Vector3d> points_W0,
                                 const Eigen::Isometry3d& motion_W) const;

  const Scene& scene_;
  DepthMeasure measure_;
  Solid solid_[2];  // [fixed, moving]; kPenetration only
};

}  // namespace jointsynth
