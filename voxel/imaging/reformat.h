#pragma once
// Reformatting (docs/method.md#modelling): permutations and flips of a volume's index axes — fixed 90° rotations
// and mirrorings of the voxel array — with the physical metadata updated so that every voxel keeps
// its world position (LPS mm, voxel/imaging/volume.h). No value is interpolated.
//
// An axes spec is three comma-separated tokens, one per *new* index axis i, j, k, each naming an
// *old* axis x, y or z (i, j, k are accepted as synonyms), optionally signed:
//   "x,-z,y": new i = old x; new j = old z reversed; new k = old y.
// Each old axis appears exactly once. With n the new index and o the old one:
//   o[axis(a)] = n[a]                      for a "+" token,
//   o[axis(a)] = dims_old[axis(a)] − 1 − n[a] for a "−" token,
// and the new geometry is
//   dims'[a] = dims[axis(a)],  spacing'[a] = spacing[axis(a)],
//   direction'.col(a) = ±direction.col(axis(a)),  origin' = world position of old voxel o(n = 0).

#include <array>
#include <string>

#include "voxel/base/error.h"
#include "voxel/imaging/volume.h"

namespace jointsynth {

struct AxesSpec {
  std::array<int, 3> old_axis = {0, 1, 2};  // new axis a takes old axis old_axis[a] (0 = x …)
  std::array<bool, 3> flip = {false, false, false};  // new axis a runs the old axis backwards

  /// "x,-z,y" form (always with the old axis letters x, y, z).
  std::string ToString() const;
};

/// Parses an axes spec such as "x,-z,y". Errors (field "axes") name what was found.
Expected<AxesSpec> ParseAxesSpec(const std::string& text);

/// The spec that best aligns the index axes with the LPS world axes: new i along ±L (x), j along
/// ±P (y), k along ±S (z), each with a positive direction (the largest |cosine| picks the axis,
/// the sign of that cosine the flip). After it the sagittal plane (normal L–R) is the j–k plane.
/// Pre: the direction matrix is invertible.
AxesSpec AxesTowardsLps(const ImageGeometry& geometry);

/// The geometry after reformatting (see the header comment).
ImageGeometry ReformatGeometry(const ImageGeometry& geometry, const AxesSpec& axes);

/// Reformats an image. Pre: image.data.size() == image.geometry.size().
ScalarImage ReformatImage(const ScalarImage& image, const AxesSpec& axes);
LabelImage ReformatImage(const LabelImage& image, const AxesSpec& axes);

}  // namespace jointsynth
