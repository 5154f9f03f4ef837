#pragma once
// jointsynth's anti-aliased contact area (docs/method.md#anti-aliased-measures), the robust method's replacement for the
// thesis's voxel-set contact area (voxel/contact/contact_area.h). It keeps the design card's components —
// marching cubes and a one-voxel contact band — but evaluates them on smooth data:
//  - the measured body M's surface is marching cubes of its Gaussian-smoothed occupancy
//    (voxel/contact/smooth_field.h) at iso ½, computed once;
//  - the other body O is its smoothed occupancy field φ_O, sampled trilinearly;
//  - A = Σ_t a_t · w(φ_O(c_t)) over M's triangles t (area a_t, centroid c_t mapped into O's frame),
//    where w ramps smoothly (C¹ smoothstep) from 0 at φ_O = contact_lo to 1 at φ_O = contact_hi.
//    With σ = 0.8 voxel, φ_O = ½ on O's surface and ≈ 0.03 one voxel outside it, so the band matches
//    the thesis's one-voxel field distance while varying continuously with sub-voxel motion.
// A is then a continuous, piecewise-smooth function of the pose that does not reward lattice alignment.
//
// Cost: the per-scene work (two blurs, one marching cubes) happens in Build; an evaluation visits M's
// triangles in 8³-voxel bins and skips every bin whose bounding sphere lies outside O's field, or
// (skip_far_bins) where a coarse max of φ_O over kBlock³ lattice blocks says φ_O ≤ contact_lo: on real
// bones the talus lies inside the calcaneus's bounding box, so only the second test skips anything.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "voxel/base/body.h"
#include "voxel/support/parallel.h"
#include "voxel/contact/smooth_field.h"

namespace jointsynth {

struct SmoothContactOptions {
  double sigma_vox = 0.8;     // Gaussian σ of both occupancy fields, voxels (≥ 0.7 for anti-aliasing)
  double contact_lo = 0.02;   // w = 0 at or below this value of φ_O
  double contact_hi = 0.5;    // w = 1 at or above (on or inside O's smoothed surface)
  /// Skip a bin when a coarse max of φ_O over the lattice points its triangles can read is below
  /// contact_lo (every triangle there adds exactly 0, so A is bitwise the same). false: only the
  /// bounding-box test (kept for the tests' comparison).
  bool skip_far_bins = true;
};

class SmoothContactSurface {
 public:
  SmoothContactSurface() = default;
  /// The blurs run on `threads` workers (bitwise the same surface and field whatever the count).
  static SmoothContactSurface Build(const VoxelBody& measured, const VoxelBody& other,
                                    const SmoothContactOptions& options = {}, int threads = 1);

  /// A in mm² with O placed by X_OM (M's grid frame mm → O's grid frame mm). With a team of more
  /// than one thread the bins are summed in parallel and their sums added in bin order, as on one
  /// thread: bitwise the same A whatever the team's size.
  double Area_mm2(const Eigen::Isometry3d& X_OM, WorkerTeam* team = nullptr) const;
  /// The whole smoothed surface of M (grid frame mm) with vertex_scalar = w at each vertex, for display.
  double surface_area_mm2() const { return surface_area_mm2_; }
  int64_t triangle_count() const { return static_cast<int64_t>(areas_.size()); }

 private:
  struct Bin {
    Eigen::Vector3d centre_G_mm;
    double radius_mm = 0;
    int32_t first = 0, count = 0;
  };
  SmoothContactOptions options_;
  SmoothField other_field_;
  Eigen::Vector3d other_lo_G_mm_, other_hi_G_mm_;  // where φ_O can be > contact_lo, O's grid frame
  // coarse_max_[block]: the largest value of φ_O at the lattice points of the kBlock³ block (padded
  // lattice indices kBlock·b … kBlock·b + kBlock − 1 per axis); coarse_dims_ blocks per axis.
  static constexpr int kBlock = 4;
  Eigen::Vector3i coarse_dims_ = Eigen::Vector3i::Zero();
  std::vector<float> coarse_max_;
  // True when every point within radius_mm of centre_O_mm (O's grid frame) reads φ_O ≤ contact_lo.
  bool FarFromOther(const Eigen::Vector3d& centre_O_mm, double radius_mm) const;
  // Bin `b`'s sum, or false when the bin is skipped whole (it adds nothing).
  bool BinSum(size_t b, const Eigen::Isometry3d& X_OM, double* sum) const;
  std::vector<Bin> bins_;
  std::vector<Eigen::Vector3d> centroids_G_mm_;  // M's grid frame
  std::vector<double> areas_;
  double surface_area_mm2_ = 0;
};

}  // namespace jointsynth
