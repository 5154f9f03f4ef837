#pragma once
// Resampling to cubic voxels (docs/method.md#modelling): trilinear interpolation for scalar images, nearest
// neighbour for label maps. The direction cosines are kept; only the lattice changes.
//
// The new lattice, per index axis a, with h the new edge:
//   dims'[a]    = max(1, round(dims[a]·spacing[a] / h))       (the field of view dims·spacing kept,
//                                                              to within half a new voxel per side)
//   spacing'[a] = h
//   centre      = the world position of the old lattice's centre, index (dims − 1)/2, is also the
//                 centre of the new lattice, index (dims' − 1)/2:
//   origin'     = origin + direction · (spacing ∘ (dims − 1)/2 − h·(dims' − 1)/2).
// So new voxel n sits at old continuous index x_a(n) = ((dims_a − 1)/2·s_a + h·(n_a − (dims'_a − 1)/2)) / s_a,
// axis by axis (the direction is shared, so the map is separable).
//
// Samples outside the old lattice of centres (at most about half an old voxel beyond the outer
// centres, at the faces) are clamped to it: they take the value of the nearest face. Nearest
// neighbour rounds x to floor(x + ½) (ties go up). Trilinear interpolation is exact for fields
// linear in the world coordinates, inside the old lattice.
//
// Thesis Table 1: (256, 256, 60) voxels of 0.625 × 0.625 × 1.05 mm (160 × 160 × 63 mm) become
// (256, 256, 101) here with h = 0.625 mm (63/0.625 = 100.8); the thesis reports (256, 256, 86),
// which fits neither this rule nor (dims − 1)·spacing/h + 1 = 100.1 (86 × 0.625 = 53.75 mm, i.e.
// a 0.9 mm slice pitch; its 63 mm perhaps counted the slice thickness, not the pitch).
//
// Work is split over slices k' of the output with ParallelFor; every output voxel is computed
// independently, so the result does not depend on the thread count.

#include "voxel/base/error.h"
#include "voxel/imaging/volume.h"

namespace jointsynth {

struct ResampleOptions {
  double voxel_mm = 0;  // the new cubic edge h; 0 means the smallest input spacing
  int threads = 0;      // 0 means DefaultThreadCount()
};

/// The cubic lattice described above. Error (field "voxel_mm") when voxel_mm < 0, or when the new
/// lattice would exceed 2^31 voxels per axis or 2^33 voxels in all.
Expected<ImageGeometry> CubicGeometry(const ImageGeometry& geometry, double voxel_mm);

/// Resamples by trilinear interpolation to cubic voxels. Pre: image non-empty, data sized.
Expected<ScalarImage> ResampleToCubic(const ScalarImage& image, const ResampleOptions& options = {});

/// Resamples a label map by nearest neighbour to cubic voxels. Pre: image non-empty, data sized.
Expected<LabelImage> ResampleToCubic(const LabelImage& image, const ResampleOptions& options = {});

/// Trilinear value of `image` at the continuous index ijk (clamped to the lattice). Pre: non-empty.
double SampleTrilinear(const ScalarImage& image, const Eigen::Vector3d& ijk);

}  // namespace jointsynth
