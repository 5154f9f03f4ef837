#include "voxel/imaging/label_body.h"

#include <cmath>
#include <set>
#include <sstream>
#include <vector>

#include "voxel/imaging/resample.h"

namespace jointsynth {
namespace {

std::string LabelList(std::span<const int> labels) {
  std::string s;
  for (size_t i = 0; i < labels.size(); ++i) s += (i ? ", " : "") + std::to_string(labels[i]);
  return s;
}

/// The labels in the map (first 20, then "…"), or "none".
std::string PresentLabels(const LabelImage& image) {
  std::set<int> present;
  for (uint16_t v : image.data)
    if (v) present.insert(v);
  std::string list;
  int shown = 0;
  for (int v : present) {
    if (shown++ == 20) {
      list += ", …";
      break;
    }
    list += (list.empty() ? "" : ", ") + std::to_string(v);
  }
  return list.empty() ? std::string("none") : list;
}

/// The index box [lo, hi] of the voxels whose label is wanted; hi.x() < 0 when there are none.
void OccupiedBounds(const LabelImage& map, const std::vector<uint8_t>& wanted, Eigen::Vector3i& lo, Eigen::Vector3i& hi) {
  const ImageGeometry& g = map.geometry;
  lo = g.dims;
  hi = Eigen::Vector3i::Constant(-1);
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j) {
      const uint16_t* row = map.data.data() + g.LinearIndex(0, j, k);
      for (int i = 0; i < g.dims.x(); ++i) {
        if (!wanted[row[i]]) continue;
        lo = lo.cwiseMin(Eigen::Vector3i(i, j, k));
        hi = hi.cwiseMax(Eigen::Vector3i(i, j, k));
      }
    }
}

}  // namespace

Expected<VoxelGrid> GridFromLabels(const LabelImage& labels_image, std::span<const int> labels,
                                   double voxel_mm, const std::string& file_for_errors) {
  const std::string& file = file_for_errors;
  if (!(voxel_mm > 0) || !std::isfinite(voxel_mm)) {
    std::ostringstream msg;
    msg << "must be > 0 mm, got " << voxel_mm;
    return Error{file, 0, "voxel_mm", msg.str()};
  }
  if (labels.empty()) return Error{file, 0, "label", "no label given"};
  std::vector<uint8_t> wanted(65536, 0);
  for (int l : labels) {
    if (l < 1 || l > 65535) {
      return Error{file, 0, "label", "label " + std::to_string(l) +
                                         " is not in 1 … 65535 (0 is background)"};
    }
    wanted[l] = 1;
  }
  const ImageGeometry& g0 = labels_image.geometry;
  JOINTSYNTH_DEMAND(static_cast<int64_t>(labels_image.data.size()) == g0.size());
  const double ortho_err =
      (g0.direction.transpose() * g0.direction - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(ortho_err <= 1e-6)) {
    std::ostringstream msg;
    msg << "the direction matrix is not orthonormal (|DᵀD − I| = " << ortho_err
        << "); expected direction cosines of a rigid scan";
    return Error{file, 0, "direction", msg.str()};
  }
  if (g0.size() == 0) return Error{file, 0, "label", "the label map is empty"};

  // Resample by nearest neighbour only when the spacing is not already cubic voxel_mm.
  const bool cubic = (g0.spacing_mm.array() - voxel_mm).abs().maxCoeff() <= 1e-6;
  LabelImage resampled;
  const LabelImage* map = &labels_image;
  if (!cubic) {
    ResampleOptions options;
    options.voxel_mm = voxel_mm;
    auto r = ResampleToCubic(labels_image, options);
    if (!r) {
      Error e = r.error();
      e.file = file;
      return e;
    }
    resampled = std::move(*r);
    map = &resampled;
  }
  const ImageGeometry& g = map->geometry;
  const double h = cubic ? voxel_mm : g.spacing_mm.x();

  Eigen::Vector3i lo, hi;
  OccupiedBounds(*map, wanted, lo, hi);
  if (hi.x() < 0) {
    return Error{file, 0, "label",
                 "no voxel has label " + LabelList(labels) + " (labels present: " + PresentLabels(labels_image) + ")"};
  }

  // Grid voxel gi ↔ map voxel m = lo − 1 + gi (with i run backwards for a left-handed direction).
  const bool flip_i = g.direction.determinant() < 0;
  const Eigen::Vector3i dims = hi - lo + Eigen::Vector3i::Constant(3);
  Eigen::Matrix3d R = g.direction;
  Eigen::Vector3d first = (lo - Eigen::Vector3i::Ones()).cast<double>();  // map index of grid 0
  if (flip_i) {
    R.col(0) = -R.col(0);
    first.x() = hi.x() + 1;
  }
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.linear() = R;
  // The map's own spacing is h on every axis here, so index·h is the grid-frame position.
  X_WG.translation() = g.origin_mm + g.direction * (h * first);
  VoxelGrid grid(dims, h, X_WG);
  std::vector<uint8_t>& occ = grid.mutable_occupancy();
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j) {
      const uint16_t* row = map->data.data() + g.LinearIndex(0, j, k);
      for (int i = lo.x(); i <= hi.x(); ++i) {
        if (!wanted[row[i]]) continue;
        const int gi = flip_i ? hi.x() + 1 - i : i - lo.x() + 1;
        occ[grid.LinearIndex(gi, j - lo.y() + 1, k - lo.z() + 1)] = 1;
      }
    }
  return grid;
}

}  // namespace jointsynth
