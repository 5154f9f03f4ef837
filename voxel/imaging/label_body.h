#pragma once
// Voxel bodies from a label map (docs/method.md#modelling, scene key `labels = { file, label }`).
//
// The body holds the voxels whose label is any of `labels` (merged). If the map's spacing is not
// already cubic voxel_mm (every axis within 1e-6 mm), the map is first resampled by nearest
// neighbour to cubic voxel_mm with the rule of voxel/imaging/resample.h (same field-of-view centre).
// The grid is then cropped to the occupied bounds plus a margin of one empty voxel on every side.
//
// Placement: the grid keeps the scan's physical geometry in the LPS world of voxel/imaging/volume.h,
//   X_WG = [direction | origin of grid voxel (0, 0, 0)],
// so grid voxel g sits where the (resampled) map's voxel g + lo − 1 sits. Two labels of one map
// thus keep their true relative pose exactly. A left-handed direction (det = −1, common in NIfTI
// files) is made right-handed by running the grid's i axis backwards (the voxels stay where they
// are in the world), because X_WG must be a rotation.
//
// Errors (Error.file = file_for_errors): voxel_mm ≤ 0; a label outside 0 … 65535 or 0 itself
// (background); no voxel with any of the labels (the message lists the labels present); a
// direction matrix that is not orthonormal within 1e-6.

#include <span>
#include <string>

#include "voxel/base/error.h"
#include "voxel/base/grid.h"
#include "voxel/imaging/volume.h"

namespace jointsynth {

Expected<VoxelGrid> GridFromLabels(const LabelImage& labels_image, std::span<const int> labels,
                                   double voxel_mm, const std::string& file_for_errors);

}  // namespace jointsynth
