#include "voxel/distance/signed_distance_field.h"

// The field's queries (its build is in signed_distance_field_build.cc).

#include <algorithm>
#include <cmath>

#include "voxel/geometry/marching_cubes.h"

namespace jointsynth {

namespace {

constexpr int kN = SignedDistanceField::kBrickNodes;
constexpr int64_t kBrickValues = static_cast<int64_t>(kN) * kN * kN;

// Catmull-Rom weights of the nodes at offsets −1, 0, 1, 2 from a cell's lower node, at t ∈ [0, 1]
// along the cell, and their first and second derivatives in t.
inline void CatmullRom(double t, double* w) {
  const double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
}
inline void CatmullRomDerivative(double t, double* d) {
  const double t2 = t * t;
  d[0] = 0.5 * (-3 * t2 + 4 * t - 1);
  d[1] = 0.5 * (9 * t2 - 10 * t);
  d[2] = 0.5 * (-9 * t2 + 8 * t + 1);
  d[3] = 0.5 * (3 * t2 - 2 * t);
}
inline void CatmullRomSecond(double t, double* dd) {
  dd[0] = 2 - 3 * t;
  dd[1] = 9 * t - 5;
  dd[2] = 4 - 9 * t;
  dd[3] = 3 * t - 1;
}

}  // namespace

DistanceSample SignedDistanceField::Clamped(bool inside) const {
  DistanceSample s;
  s.distance_mm = inside ? -options_.band_inside_mm : options_.band_outside_mm;
  s.in_band = false;
  return s;
}

Expected<SignedDistanceField> SignedDistanceField::FromOccupancy(const VoxelGrid& grid,
                                                                 const SignedDistanceFieldOptions& options, int threads) {
  return FromMesh(OccupancySurface_G(grid), options, threads);
}

DistanceSample SignedDistanceField::Evaluate(const Eigen::Vector3d& p_F, bool want_hessian) const {
  if (values_.empty()) return Clamped(false);
  // Cell coordinates relative to brick 0's cell 0.
  double u[3];
  int cell[3], brick[3];
  for (int a = 0; a < 3; ++a) {
    const double ua = p_F[a] * inverse_spacing_ - origin_cell_[a];
    const double fa = std::floor(ua);
    if (!(fa >= 0 && fa < static_cast<double>(brick_dims_[a]) * kBrickCells)) return Clamped(false);
    cell[a] = static_cast<int>(fa);
    u[a] = ua - fa;
    brick[a] = cell[a] / kBrickCells;
    cell[a] -= brick[a] * kBrickCells;
  }
  const int32_t slot =
      brick_slot_[brick[0] + static_cast<int64_t>(brick_dims_[0]) * (brick[1] + static_cast<int64_t>(brick_dims_[1]) * brick[2])];
  if (slot < 0) return Clamped(slot == kInside);
  const uint8_t flag = cell_flags_[slot * kCellsPerBrick + cell[0] + kBrickCells * (cell[1] + kBrickCells * cell[2])];
  if (flag != kCellExact) return Clamped(flag == kCellInside);
  // The 4×4×4 nodes −1..2 around the cell are nodes cell..cell+3 of the brick's block.
  const float* block = &values_[slot * kBrickValues + cell[0] + kN * (cell[1] + kN * cell[2])];
  double wx[4], wy[4], wz[4], dx[4], dy[4], dz[4];
  CatmullRom(u[0], wx);
  CatmullRom(u[1], wy);
  CatmullRom(u[2], wz);
  CatmullRomDerivative(u[0], dx);
  CatmullRomDerivative(u[1], dy);
  CatmullRomDerivative(u[2], dz);
  DistanceSample s;
  if (!want_hessian) {
    double v = 0, gx = 0, gy = 0, gz = 0;
    for (int k = 0; k < 4; ++k) {
      double pv = 0, px = 0, py = 0;  // this z-plane's value, x- and y-derivative
      for (int j = 0; j < 4; ++j) {
        const float* row = block + kN * (j + kN * k);
        const double r0 = row[0], r1 = row[1], r2 = row[2], r3 = row[3];
        const double rv = wx[0] * r0 + wx[1] * r1 + wx[2] * r2 + wx[3] * r3;
        const double rd = dx[0] * r0 + dx[1] * r1 + dx[2] * r2 + dx[3] * r3;
        pv += wy[j] * rv;
        px += wy[j] * rd;
        py += dy[j] * rv;
      }
      v += wz[k] * pv;
      gx += wz[k] * px;
      gy += wz[k] * py;
      gz += dz[k] * pv;
    }
    if (v > options_.band_outside_mm) return Clamped(false);
    if (v < -options_.band_inside_mm) return Clamped(true);
    s.distance_mm = v;
    s.gradient_F = Eigen::Vector3d(gx, gy, gz) * inverse_spacing_;
    s.in_band = true;
    return s;
  }
  double ddx[4], ddy[4], ddz[4];
  CatmullRomSecond(u[0], ddx);
  CatmullRomSecond(u[1], ddy);
  CatmullRomSecond(u[2], ddz);
  double v = 0, gx = 0, gy = 0, gz = 0, hxx = 0, hyy = 0, hzz = 0, hxy = 0, hxz = 0, hyz = 0;
  for (int k = 0; k < 4; ++k) {
    double pv = 0, px = 0, py = 0, pxx = 0, pyy = 0, pxy = 0;
    for (int j = 0; j < 4; ++j) {
      const float* row = block + kN * (j + kN * k);
      const double r0 = row[0], r1 = row[1], r2 = row[2], r3 = row[3];
      const double rv = wx[0] * r0 + wx[1] * r1 + wx[2] * r2 + wx[3] * r3;
      const double rd = dx[0] * r0 + dx[1] * r1 + dx[2] * r2 + dx[3] * r3;
      const double rdd = ddx[0] * r0 + ddx[1] * r1 + ddx[2] * r2 + ddx[3] * r3;
      pv += wy[j] * rv;
      px += wy[j] * rd;
      py += dy[j] * rv;
      pxx += wy[j] * rdd;
      pyy += ddy[j] * rv;
      pxy += dy[j] * rd;
    }
    v += wz[k] * pv;
    gx += wz[k] * px;
    gy += wz[k] * py;
    gz += dz[k] * pv;
    hxx += wz[k] * pxx;
    hyy += wz[k] * pyy;
    hzz += ddz[k] * pv;
    hxy += wz[k] * pxy;
    hxz += dz[k] * px;
    hyz += dz[k] * py;
  }
  if (v > options_.band_outside_mm) return Clamped(false);
  if (v < -options_.band_inside_mm) return Clamped(true);
  s.distance_mm = v;
  s.gradient_F = Eigen::Vector3d(gx, gy, gz) * inverse_spacing_;
  const double i2 = inverse_spacing_ * inverse_spacing_;
  s.hessian_F << hxx, hxy, hxz, hxy, hyy, hyz, hxz, hyz, hzz;
  s.hessian_F *= i2;
  s.in_band = true;
  return s;
}

double SignedDistanceField::Distance_mm(const Eigen::Vector3d& p_F) const {
  if (values_.empty()) return options_.band_outside_mm;
  double u[3];
  int cell[3], brick[3];
  for (int a = 0; a < 3; ++a) {
    const double ua = p_F[a] * inverse_spacing_ - origin_cell_[a];
    const double fa = std::floor(ua);
    if (!(fa >= 0 && fa < static_cast<double>(brick_dims_[a]) * kBrickCells)) return options_.band_outside_mm;
    cell[a] = static_cast<int>(fa);
    u[a] = ua - fa;
    brick[a] = cell[a] / kBrickCells;
    cell[a] -= brick[a] * kBrickCells;
  }
  const int32_t slot =
      brick_slot_[brick[0] + static_cast<int64_t>(brick_dims_[0]) * (brick[1] + static_cast<int64_t>(brick_dims_[1]) * brick[2])];
  if (slot < 0) return slot == kInside ? -options_.band_inside_mm : options_.band_outside_mm;
  const uint8_t flag = cell_flags_[slot * kCellsPerBrick + cell[0] + kBrickCells * (cell[1] + kBrickCells * cell[2])];
  if (flag != kCellExact) return flag == kCellInside ? -options_.band_inside_mm : options_.band_outside_mm;
  const float* block = &values_[slot * kBrickValues + cell[0] + kN * (cell[1] + kN * cell[2])];
  double wx[4], wy[4], wz[4];
  CatmullRom(u[0], wx);
  CatmullRom(u[1], wy);
  CatmullRom(u[2], wz);
  double v = 0;
  for (int k = 0; k < 4; ++k) {
    double pv = 0;
    for (int j = 0; j < 4; ++j) {
      const float* row = block + kN * (j + kN * k);
      pv += wy[j] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3]);
    }
    v += wz[k] * pv;
  }
  return std::clamp(v, -options_.band_inside_mm, options_.band_outside_mm);
}

double SignedDistanceField::DistanceLowerBound_mm(const Eigen::Vector3d& p_F) const {
  if (values_.empty()) return options_.band_outside_mm;
  int cell[3], brick[3];
  for (int a = 0; a < 3; ++a) {
    const double fa = std::floor(p_F[a] * inverse_spacing_ - origin_cell_[a]);
    if (!(fa >= 0 && fa < static_cast<double>(brick_dims_[a]) * kBrickCells)) return options_.band_outside_mm;
    cell[a] = static_cast<int>(fa);
    brick[a] = cell[a] / kBrickCells;
    cell[a] -= brick[a] * kBrickCells;
  }
  const int32_t slot =
      brick_slot_[brick[0] + static_cast<int64_t>(brick_dims_[0]) * (brick[1] + static_cast<int64_t>(brick_dims_[1]) * brick[2])];
  if (slot < 0) return slot == kInside ? -options_.band_inside_mm : options_.band_outside_mm;
  return cell_lower_mm_[slot * kCellsPerBrick + cell[0] + kBrickCells * (cell[1] + kBrickCells * cell[2])];
}

int64_t SignedDistanceField::MemoryBytes() const {
  return static_cast<int64_t>(values_.capacity() * sizeof(float) + cell_flags_.capacity() +
                              cell_lower_mm_.capacity() * sizeof(float) + brick_slot_.capacity() * sizeof(int32_t));
}

TriangleMesh OccupancySurface_G(const VoxelGrid& grid) {
  MarchingCubesOptions mc;
  mc.iso = 0.5;
  return RunMarchingCubes(grid, mc).mesh;
}

}  // namespace jointsynth
