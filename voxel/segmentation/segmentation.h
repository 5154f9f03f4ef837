#pragma once
// Interactive segmentation tools of the thesis (thesis §3, docs/method.md#modelling): painting, region growing, region
// growing with a distance limit and region growing with a threshold. Each operation marks or unmarks
// one structure (a label value) of a LabelImage, on one slice or in 3D. No UI here; the studio
// (tools/studio) and the scripted replay (`jointsynth segment`) both call ApplySegmentation.
//
// Planes are defined in *index space* (after the reformat of docs/method.md#modelling the sagittal plane lies on Y–Z):
//   sagittal fixes i (slice i = const; in-plane axes j, k),
//   coronal  fixes j (in-plane axes i, k),
//   axial    fixes k (in-plane axes i, j),
//   kVolume  is the 3D variant (no fixed axis).
// The slice an operation works on is the seed's coordinate along the fixed axis.
//
// Region (the set of voxels an operation *selects*), with S the seed and ‖·‖ the physical distance
// ‖diag(spacing_mm)·(ijk − S)‖ in mm (the direction cosines are orthonormal, so this is the world
// distance):
//  - kPaint:         every voxel of the slice (a ball in 3D) with ‖X − S‖ ≤ radius_mm.
//  - kGrow:          the voxels connected to S (4-connected in the slice, 6-connected in 3D)
//                    through voxels with |x − μ| ≤ s·σ (s = deviation). μ and σ (population
//                    standard deviation) come from
//                      kMarked: every voxel of the whole volume that already has the label; or
//                      kWindow: the (2w+1)² square of the slice around S (a (2w+1)³ cube in 3D),
//                               clipped at the image border, w = window_vox.
//  - kGrowDistance:  kGrow, and also ‖X − S‖ ≤ radius_mm (growth never leaves the ball).
//  - kGrowThreshold: connected through voxels with lower ≤ x ≤ upper.
//  A grower whose seed fails its own criterion selects nothing (result.region_voxels = 0).
//
// Marking or unmarking (the thesis: "clicking an already-marked voxel unmarks"):
//  - If the seed already has the operation's label, the operation *unmarks*: every voxel of the
//    selected region that has the label becomes 0 (background). Other labels are never touched.
//  - Otherwise it *marks*: every voxel of the region that is background (or already has the label)
//    gets the label.
//  - Other structures (labels ≠ 0 and ≠ the op's label): with overwrite = false they are neither
//    changed nor entered, so they act as walls for the growers (as a drawing program's fill stops
//    at another colour). With overwrite = true they count as background: they are entered and,
//    when marking, relabelled. Unmarking never relabels another structure.
//  - Operations therefore combine like drawing tools: each one edits the current label map.
// Flood fills use an explicit queue (no recursion), so any image size is safe.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "voxel/base/error.h"
#include "voxel/imaging/volume.h"

namespace jointsynth {

enum class SlicePlane { kSagittal, kCoronal, kAxial, kVolume };
enum class SegTool { kPaint, kGrow, kGrowDistance, kGrowThreshold };
enum class GrowStatistics { kMarked, kWindow };

/// "sagittal", "coronal", "axial", "3d".
std::string_view ToString(SlicePlane plane);
/// "paint", "grow", "grow_distance", "grow_threshold".
std::string_view ToString(SegTool tool);
/// "marked", "window".
std::string_view ToString(GrowStatistics statistics);
/// Inverse of ToString; false when the name is unknown.
bool ParseSlicePlane(std::string_view name, SlicePlane* plane);
bool ParseSegTool(std::string_view name, SegTool* tool);
bool ParseGrowStatistics(std::string_view name, GrowStatistics* statistics);

/// The index axis (0 = i, 1 = j, 2 = k) a plane fixes; -1 for kVolume.
int FixedAxis(SlicePlane plane);

/// A named structure: its label value, display colour (RGB in [0, 1]) and blending opacity α.
struct Structure {
  uint16_t label = 0;  // ≥ 1
  std::string name;
  std::array<double, 3> color_rgb = {1.0, 0.0, 0.0};
  double alpha = 0.5;  // in [0, 1]
};

/// The thesis's four structures plus fluid, with the phantom's label values (voxel/imaging/scan_phantom.h):
/// 1 calcaneus bone, 2 calcaneus cartilage, 3 talus bone, 4 talus cartilage, 5 fluid.
std::vector<Structure> DefaultStructures();

/// One tool application. Fields a tool does not use are ignored (and not validated).
struct SegmentationOp {
  SegTool tool = SegTool::kPaint;
  SlicePlane plane = SlicePlane::kAxial;
  Eigen::Vector3i seed_ijk = Eigen::Vector3i::Zero();
  uint16_t label = 1;                                  // the structure, ≥ 1
  double radius_mm = 2.0;                              // kPaint, kGrowDistance: > 0
  double deviation = 2.0;                              // kGrow, kGrowDistance: s ≥ 0
  GrowStatistics statistics = GrowStatistics::kWindow; // kGrow, kGrowDistance
  int window_vox = 2;                                  // kWindow: w ≥ 0
  double lower = 0.0;                                  // kGrowThreshold: lower ≤ upper
  double upper = 0.0;
  bool overwrite = false;
};

/// One changed voxel, for undo.
struct VoxelChange {
  int64_t index = 0;    // linear index (geometry.LinearIndex)
  uint16_t before = 0;  // its label before the operation
};

struct SegmentationResult {
  bool unmarked = false;          // true: the seed had the label, the op removed it
  int64_t region_voxels = 0;      // |selected region|
  int64_t changed_voxels = 0;     // voxels whose label changed (= changes.size())
  double mean = 0.0, sigma = 0.0; // μ and σ used by kGrow / kGrowDistance (0 otherwise)
  double lower = 0.0, upper = 0.0;// the acceptance interval the grower used (paint: 0, 0)
  std::vector<VoxelChange> changes;  // in increasing index order
};

/// Checks op against the image (seed inside, label ≥ 1, parameters finite and in range, label map
/// of the same dims). The Error's field names the op field ("seed", "radius_mm", ...).
Expected<bool> ValidateSegmentationOp(const ScalarImage& image, const LabelImage& labels,
                                      const SegmentationOp& op);

/// The region op selects (see the top of this file), as sorted linear indices. Does not modify
/// labels. Fails (Error) on an invalid op or when kMarked statistics find fewer than one marked voxel.
Expected<std::vector<int64_t>> SelectRegion(const ScalarImage& image, const LabelImage& labels,
                                            const SegmentationOp& op,
                                            SegmentationResult* stats = nullptr);

/// Selects the region and marks or unmarks it in labels (see the top of this file). On failure
/// labels are unchanged.
Expected<SegmentationResult> ApplySegmentation(const ScalarImage& image, LabelImage& labels,
                                               const SegmentationOp& op);

/// Dice coefficient 2|A∩B| / (|A| + |B|) of {a == label_a} and {b == label_b}; 1 when both are empty.
/// Pre: same size.
double DiceCoefficient(const LabelImage& a, uint16_t label_a, const LabelImage& b, uint16_t label_b);

}  // namespace jointsynth
