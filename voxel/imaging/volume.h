#pragma once
// Scalar and label volumes from scans, with their physical geometry.
//
// World convention: **LPS** (DICOM's and ITK's patient frame: +x towards the patient's Left, +y
// Posterior, +z Superior), in mm. NIfTI files store RAS; the IO layer (ITK) converts, so a volume
// read from NIfTI and one read from DICOM of the same patient agree here. The index-to-world map is
//   p_W = origin_mm + direction · diag(spacing_mm) · ijk,
// with ijk the voxel *centre* index (x fastest in memory, as VoxelGrid) and direction a 3×3 matrix of
// orthonormal columns (the direction cosines of the i, j and k axes).

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

namespace jointsynth {

struct ImageGeometry {
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  Eigen::Vector3d spacing_mm = Eigen::Vector3d::Ones();
  Eigen::Vector3d origin_mm = Eigen::Vector3d::Zero();       // world position of voxel (0, 0, 0)'s centre
  Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();  // columns: i, j, k axes in world

  int64_t size() const { return static_cast<int64_t>(dims.x()) * dims.y() * dims.z(); }
  int64_t LinearIndex(int i, int j, int k) const {
    return i + static_cast<int64_t>(dims.x()) * (j + static_cast<int64_t>(dims.y()) * k);
  }
  /// World mm of the centre of voxel ijk (may be fractional).
  Eigen::Vector3d IndexToWorld_mm(const Eigen::Vector3d& ijk) const {
    return origin_mm + direction * spacing_mm.asDiagonal() * ijk;
  }
  Eigen::Vector3d WorldToIndex(const Eigen::Vector3d& p_W_mm) const {
    return spacing_mm.cwiseInverse().asDiagonal() * (direction.transpose() * (p_W_mm - origin_mm));
  }
};

template <class T>
struct Image {
  ImageGeometry geometry;
  std::vector<T> data;  // geometry.size() values, x fastest

  T at(int i, int j, int k) const { return data[geometry.LinearIndex(i, j, k)]; }
  T& at(int i, int j, int k) { return data[geometry.LinearIndex(i, j, k)]; }
};

using ScalarImage = Image<float>;    // intensities (CT HU, MR values)
using LabelImage = Image<uint16_t>;  // label maps: 0 is background

}  // namespace jointsynth
