#pragma once
// A scan-like phantom: an MR-like volume of two articulating bodies and its true label map, for
// tests of loading, resampling and segmentation (thesis §3.1: bone dark, cartilage grey, fluid
// bright).
//
// Geometry (LPS world, mm; direction = identity; the field of view dims·spacing is centred on the
// world origin, so origin_mm = −spacing ∘ (dims − 1)/2). With C = joint_centre_mm and
// r = |p − C|, the structures are (boundaries inclusive, r ≤ R means inside):
//   3 talus bone        r ≤ R_tb, or the cylinder x² + y² ≤ R_tb², C.z ≤ z ≤ C.z + talus_height_mm
//   4 talus cartilage   R_tb < r ≤ R_tc and z ≤ C.z − talus_cartilage_below_mm  (a cap below the talus)
//   5 fluid             R_tc < r ≤ R_f  and z ≤ C.z − socket_depth_mm          (the joint space)
//   2 calcaneus cartilage  inside the calcaneus block, R_f < r ≤ R_cc           (the concave facet)
//   1 calcaneus bone       inside the calcaneus block, r > R_cc
// where the calcaneus block is |x − C.x| ≤ a_x, |y − C.y| ≤ a_y,
// C.z − block_depth_mm ≤ z ≤ C.z − socket_depth_mm. Everything else is 0 (soft tissue). The sets
// are disjoint. The talus is the convex upper body (superior, +z), the calcaneus the concave lower
// one; with the defaults every structure lies inside the default 80 × 80 × 50.4 mm field of view.
//
// Intensity of a voxel at p with label l:
//   I(p) = mean[l] · b(p) + noise,  noise ~ N(0, noise_sigma²) independently per voxel,
//   b(p) = 1 + bias_amplitude · (0.3·x/X + 0.2·y/Y + 0.5·z/Z),
// with X, Y, Z the half field of view (so 1 − bias_amplitude ≤ b ≤ 1 + bias_amplitude).
// Defaults: mean = {0: 300 soft tissue, 1 and 3: 100 bone, 2 and 4: 550 cartilage, 5: 900 fluid},
// noise_sigma = 20, bias_amplitude = 0.1. Noise-free ranges over the whole field of view:
// bone 90–110, soft tissue 270–330, cartilage 495–605, fluid 810–990, so the structures are
// separated by ≥ 160 (8σ) even across the bias field, and at one place (one b) neighbouring
// means differ by 200·b ≥ 180 (bone/soft tissue), 250·b ≥ 225 (soft tissue/cartilage) and
// 350·b ≥ 315 (cartilage/fluid). Within a structure the sample σ is 20 plus the bias spread.
// No partial-volume blurring: the label map is exactly the sampled analytic shapes.
//
// Noise is a counter-based hash of (seed, linear voxel index) turned Gaussian by Box–Muller (no
// std::normal_distribution, whose output differs between standard libraries), so the volume is
// bit-identical per seed whatever the thread count (and across machines sharing a libm).

#include <array>
#include <cstdint>

#include "voxel/base/error.h"
#include "voxel/imaging/volume.h"

namespace jointsynth {

/// Label values of the phantom's label map.
enum PhantomLabel : uint16_t {
  kPhantomBackground = 0,
  kCalcaneusBone = 1,
  kCalcaneusCartilage = 2,
  kTalusBone = 3,
  kTalusCartilage = 4,
  kJointFluid = 5,
};

struct PhantomAnatomy {
  Eigen::Vector3d joint_centre_mm{0, 0, 4};  // C, relative to the field-of-view centre
  double talus_bone_radius_mm = 12;          // R_tb
  double talus_cartilage_radius_mm = 14.5;   // R_tc (cartilage 2.5 mm thick)
  double fluid_radius_mm = 16.5;             // R_f  (joint space 2 mm)
  double calcaneus_cartilage_radius_mm = 19; // R_cc (cartilage 2.5 mm thick)
  double talus_height_mm = 16;               // the talus cylinder above C
  double talus_cartilage_below_mm = 4;       // the talus cartilage covers z ≤ C.z − this
  double socket_depth_mm = 7;                // the calcaneus block's top face is at C.z − this
  double block_depth_mm = 28;                // its bottom face at C.z − this
  Eigen::Vector2d block_half_mm{24, 20};     // a_x, a_y
};

struct PhantomOptions {
  uint64_t seed = 1;
  Eigen::Vector3i dims{128, 128, 48};        // the large preset: {256, 256, 86}
  Eigen::Vector3d spacing_mm{0.625, 0.625, 1.05};
  PhantomAnatomy anatomy;
  std::array<double, 6> mean = {300, 100, 550, 100, 550, 900};  // by label
  double noise_sigma = 20;
  double bias_amplitude = 0.1;
};

struct ScanPhantom {
  ScalarImage image;
  LabelImage labels;  // same geometry as image
};

/// The label of the point p (LPS mm, relative to the field-of-view centre) by the rules above.
uint16_t PhantomLabelAt(const PhantomAnatomy& anatomy, const Eigen::Vector3d& p_mm);

/// Builds the phantom. Errors (field "dims" / "spacing_mm" / "noise_sigma" / "bias_amplitude"):
/// dims < 1 or above 1024 per axis, spacing ≤ 0, noise_sigma < 0, bias_amplitude outside [0, 1).
Expected<ScanPhantom> MakeScanPhantom(const PhantomOptions& options = {});

}  // namespace jointsynth
