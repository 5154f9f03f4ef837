#pragma once
// Size caps for grids built from a description (a shape, a lattice, a phantom, an exhaustive search
// grid), checked *before* allocating so that a typo fails with a one-line error instead of
// std::bad_alloc or an endless run.
//  - any grid: at most 2^16 voxels along an axis and 2^31 in all (as a voxelised mesh,
//    VoxelizeOptions);
//  - a body's grid (a scene shape or lattice, a screw phantom's label map): at most 2^28 voxels,
//    because a body keeps ~12 bytes per occupied voxel (its brick index) besides the grid itself,
//    so a solid 1000^3 box (10^9 voxels) would need > 12 GiB.
// Real data passes: a 512 x 512 x 400 CT is 1.05e8 voxels.

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

namespace jointsynth {

inline constexpr double kMaxGridDim = 65536;            // 2^16 voxels along one axis
inline constexpr double kMaxGridVoxels = 2147483648.0;  // 2^31 voxels in all
inline constexpr double kMaxBodyVoxels = 268435456.0;   // 2^28 voxels in a body's grid
inline constexpr double kMaxExhaustiveNodes = 1e6;      // pose samples per step of the exhaustive search

/// Why a grid of nx x ny x nz voxels (computed in double, so huge or non-finite sizes are seen as
/// such) is too large, or "" when it is within the caps (2^16 per axis, `cap_voxels` in all): the
/// message says the size and the cap.
inline std::string GridSizeProblem(double nx, double ny, double nz, double cap_voxels = kMaxGridVoxels) {
  std::ostringstream msg;
  msg.precision(6);
  const double n[3] = {nx, ny, nz};
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(n[a]) || n[a] > kMaxGridDim) {
      msg << "a grid of " << nx << " x " << ny << " x " << nz << " voxels has " << n[a] << " along "
          << "xyz"[a] << ", more than the cap of " << static_cast<int64_t>(kMaxGridDim) << " (2^16) per axis";
      return msg.str();
    }
  }
  const double total = nx * ny * nz;
  if (total > cap_voxels) {
    const int log2 = static_cast<int>(std::lround(std::log2(cap_voxels)));
    msg << "a grid of " << nx << " x " << ny << " x " << nz << " = " << total << " voxels is more than the cap of "
        << static_cast<int64_t>(cap_voxels) << " (2^" << log2 << ") voxels";
    return msg.str();
  }
  return "";
}

}  // namespace jointsynth
