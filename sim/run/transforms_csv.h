#pragma once
// Reading a run folder's transforms.csv (sim/run/run_files.h): `step,m00,m01,...,m33`, one row per
// feasible step, the rigid motion (row-major 4×4, world mm) applied to the moving body's placed
// geometry (world → world).

#include <filesystem>
#include <vector>

#include <Eigen/Geometry>

#include "voxel/base/error.h"

namespace jointsynth {

struct StepTransform {
  double step = 0;                                            // the stepped DOF's value (mm or deg)
  Eigen::Isometry3d motion_W = Eigen::Isometry3d::Identity();
};

/// Errors name the file, the line and the column: a missing file, a wrong header, a row with the
/// wrong number of fields, a non-numeric value, a last row other than 0 0 0 1, or a rotation that
/// is not orthonormal with determinant +1 (to 1e-6), a step that repeats or breaks the path's order.
Expected<std::vector<StepTransform>> ReadTransformsCsv(const std::filesystem::path& file);

}  // namespace jointsynth
