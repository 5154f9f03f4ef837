#include "voxel/distance/signed_distance_field.h"

// The field's queries (its build is in signed_distance_field_build.cc).

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define JOINTSYNTH_SDF_AVX 1
#endif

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

// The tricubic's sums over x and y for each of the four z-planes k of the 4×4×4 nodes at `block`
// (row (j, k) at block + kN·(j + kN·k)): the plane's value Σⱼ wyⱼ Σᵢ wxᵢ nᵢⱼₖ and the derivatives
// asked for. Every sum runs in the order written in the scalar version; the SSE2 version computes two
// planes at once, one per lane, with the same operations in the same order, so both give the same
// bits (x86-64 has no fused multiply-add without -mfma, which the build does not ask for).
#if defined(__SSE2__)
// Rows (j, k) and (j, k + 1) as four lane pairs: (n₀ⱼₖ, n₀ⱼₖ₊₁) … (n₃ⱼₖ, n₃ⱼₖ₊₁), in double.
inline void LoadRowPair(const float* row_k, const float* row_k1, __m128d r[4]) {
  const __m128 a = _mm_loadu_ps(row_k), b = _mm_loadu_ps(row_k1);
  const __m128d a01 = _mm_cvtps_pd(a), a23 = _mm_cvtps_pd(_mm_movehl_ps(a, a));
  const __m128d b01 = _mm_cvtps_pd(b), b23 = _mm_cvtps_pd(_mm_movehl_ps(b, b));
  r[0] = _mm_unpacklo_pd(a01, b01);
  r[1] = _mm_unpackhi_pd(a01, b01);
  r[2] = _mm_unpacklo_pd(a23, b23);
  r[3] = _mm_unpackhi_pd(a23, b23);
}
// ((w₀n₀ + w₁n₁) + w₂n₂) + w₃n₃, per lane.
inline __m128d Dot4(const double* w, const __m128d r[4]) {
  __m128d sum = _mm_add_pd(_mm_mul_pd(_mm_set1_pd(w[0]), r[0]), _mm_mul_pd(_mm_set1_pd(w[1]), r[1]));
  sum = _mm_add_pd(sum, _mm_mul_pd(_mm_set1_pd(w[2]), r[2]));
  return _mm_add_pd(sum, _mm_mul_pd(_mm_set1_pd(w[3]), r[3]));
}
// acc + w·x, per lane.
inline __m128d AddScaled(__m128d acc, double w, __m128d x) { return _mm_add_pd(acc, _mm_mul_pd(_mm_set1_pd(w), x)); }
#endif

#if defined(JOINTSYNTH_SDF_AVX)
// The same sums for all four planes at once, one per lane of 256-bit AVX registers, on processors
// that have it (chosen at run time; AVX alone, without FMA, so the compiler cannot fuse a multiply
// and an add, and each lane does exactly the scalar operations: the same bits). Rows (j, 0..3) are
// loaded as four floats each and transposed, so that lane k holds plane k's node.
bool avx_enabled = [] {
  __builtin_cpu_init();  // this runs as a static initialiser, perhaps before libgcc's own
  return __builtin_cpu_supports("avx") != 0;
}();

__attribute__((target("avx"))) inline void LoadRowQuad(const float* block, int j, __m256d r[4]) {
  __m128 a = _mm_loadu_ps(block + kN * (j + kN * 0)), b = _mm_loadu_ps(block + kN * (j + kN * 1));
  __m128 c = _mm_loadu_ps(block + kN * (j + kN * 2)), d = _mm_loadu_ps(block + kN * (j + kN * 3));
  _MM_TRANSPOSE4_PS(a, b, c, d);
  r[0] = _mm256_cvtps_pd(a);
  r[1] = _mm256_cvtps_pd(b);
  r[2] = _mm256_cvtps_pd(c);
  r[3] = _mm256_cvtps_pd(d);
}
__attribute__((target("avx"))) inline __m256d Dot4Quad(const double* w, const __m256d r[4]) {
  __m256d sum = _mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(w[0]), r[0]), _mm256_mul_pd(_mm256_set1_pd(w[1]), r[1]));
  sum = _mm256_add_pd(sum, _mm256_mul_pd(_mm256_set1_pd(w[2]), r[2]));
  return _mm256_add_pd(sum, _mm256_mul_pd(_mm256_set1_pd(w[3]), r[3]));
}
__attribute__((target("avx"))) inline __m256d AddScaledQuad(__m256d acc, double w, __m256d x) {
  return _mm256_add_pd(acc, _mm256_mul_pd(_mm256_set1_pd(w), x));
}
__attribute__((target("avx"))) void PlaneValuesAvx(const float* block, const double* wx, const double* wy, double* pv) {
  __m256d v = _mm256_setzero_pd();
  for (int j = 0; j < 4; ++j) {
    __m256d r[4];
    LoadRowQuad(block, j, r);
    v = AddScaledQuad(v, wy[j], Dot4Quad(wx, r));
  }
  _mm256_storeu_pd(pv, v);
}
__attribute__((target("avx"))) void PlaneSumsAvx(const float* block, const double* wx, const double* dx, const double* wy,
                                                 const double* dy, double* pv, double* px, double* py) {
  __m256d v = _mm256_setzero_pd(), x = v, y = v;
  for (int j = 0; j < 4; ++j) {
    __m256d r[4];
    LoadRowQuad(block, j, r);
    const __m256d rv = Dot4Quad(wx, r), rd = Dot4Quad(dx, r);
    v = AddScaledQuad(v, wy[j], rv);
    x = AddScaledQuad(x, wy[j], rd);
    y = AddScaledQuad(y, dy[j], rv);
  }
  _mm256_storeu_pd(pv, v);
  _mm256_storeu_pd(px, x);
  _mm256_storeu_pd(py, y);
}
__attribute__((target("avx"))) void PlaneSumsSecondAvx(const float* block, const double* wx, const double* dx,
                                                       const double* ddx, const double* wy, const double* dy,
                                                       const double* ddy, double* pv, double* px, double* py,
                                                       double* pxx, double* pyy, double* pxy) {
  __m256d v = _mm256_setzero_pd(), x = v, y = v, xx = v, yy = v, xy = v;
  for (int j = 0; j < 4; ++j) {
    __m256d r[4];
    LoadRowQuad(block, j, r);
    const __m256d rv = Dot4Quad(wx, r), rd = Dot4Quad(dx, r), rdd = Dot4Quad(ddx, r);
    v = AddScaledQuad(v, wy[j], rv);
    x = AddScaledQuad(x, wy[j], rd);
    y = AddScaledQuad(y, dy[j], rv);
    xx = AddScaledQuad(xx, wy[j], rdd);
    yy = AddScaledQuad(yy, ddy[j], rv);
    xy = AddScaledQuad(xy, dy[j], rd);
  }
  _mm256_storeu_pd(pv, v);
  _mm256_storeu_pd(px, x);
  _mm256_storeu_pd(py, y);
  _mm256_storeu_pd(pxx, xx);
  _mm256_storeu_pd(pyy, yy);
  _mm256_storeu_pd(pxy, xy);
}
#endif

inline void PlaneValues(const float* block, const double* wx, const double* wy, double* pv) {
#if defined(JOINTSYNTH_SDF_AVX)
  if (avx_enabled) return PlaneValuesAvx(block, wx, wy, pv);
#endif
#if defined(__SSE2__)
  for (int k = 0; k < 4; k += 2) {
    __m128d v = _mm_setzero_pd();
    for (int j = 0; j < 4; ++j) {
      __m128d r[4];
      LoadRowPair(block + kN * (j + kN * k), block + kN * (j + kN * (k + 1)), r);
      v = AddScaled(v, wy[j], Dot4(wx, r));
    }
    _mm_storeu_pd(pv + k, v);
  }
#else
  for (int k = 0; k < 4; ++k) {
    pv[k] = 0;
    for (int j = 0; j < 4; ++j) {
      const float* row = block + kN * (j + kN * k);
      pv[k] += wy[j] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3]);
    }
  }
#endif
}

inline void PlaneSums(const float* block, const double* wx, const double* dx, const double* wy, const double* dy,
                      double* pv, double* px, double* py) {
#if defined(JOINTSYNTH_SDF_AVX)
  if (avx_enabled) return PlaneSumsAvx(block, wx, dx, wy, dy, pv, px, py);
#endif
#if defined(__SSE2__)
  for (int k = 0; k < 4; k += 2) {
    __m128d v = _mm_setzero_pd(), x = v, y = v;
    for (int j = 0; j < 4; ++j) {
      __m128d r[4];
      LoadRowPair(block + kN * (j + kN * k), block + kN * (j + kN * (k + 1)), r);
      const __m128d rv = Dot4(wx, r), rd = Dot4(dx, r);
      v = AddScaled(v, wy[j], rv);
      x = AddScaled(x, wy[j], rd);
      y = AddScaled(y, dy[j], rv);
    }
    _mm_storeu_pd(pv + k, v);
    _mm_storeu_pd(px + k, x);
    _mm_storeu_pd(py + k, y);
  }
#else
  for (int k = 0; k < 4; ++k) {
    pv[k] = px[k] = py[k] = 0;
    for (int j = 0; j < 4; ++j) {
      const float* row = block + kN * (j + kN * k);
      const double r0 = row[0], r1 = row[1], r2 = row[2], r3 = row[3];
      const double rv = wx[0] * r0 + wx[1] * r1 + wx[2] * r2 + wx[3] * r3;
      const double rd = dx[0] * r0 + dx[1] * r1 + dx[2] * r2 + dx[3] * r3;
      pv[k] += wy[j] * rv;
      px[k] += wy[j] * rd;
      py[k] += dy[j] * rv;
    }
  }
#endif
}

inline void PlaneSumsSecond(const float* block, const double* wx, const double* dx, const double* ddx, const double* wy,
                            const double* dy, const double* ddy, double* pv, double* px, double* py, double* pxx,
                            double* pyy, double* pxy) {
#if defined(JOINTSYNTH_SDF_AVX)
  if (avx_enabled) return PlaneSumsSecondAvx(block, wx, dx, ddx, wy, dy, ddy, pv, px, py, pxx, pyy, pxy);
#endif
#if defined(__SSE2__)
  for (int k = 0; k < 4; k += 2) {
    __m128d v = _mm_setzero_pd(), x = v, y = v, xx = v, yy = v, xy = v;
    for (int j = 0; j < 4; ++j) {
      __m128d r[4];
      LoadRowPair(block + kN * (j + kN * k), block + kN * (j + kN * (k + 1)), r);
      const __m128d rv = Dot4(wx, r), rd = Dot4(dx, r), rdd = Dot4(ddx, r);
      v = AddScaled(v, wy[j], rv);
      x = AddScaled(x, wy[j], rd);
      y = AddScaled(y, dy[j], rv);
      xx = AddScaled(xx, wy[j], rdd);
      yy = AddScaled(yy, ddy[j], rv);
      xy = AddScaled(xy, dy[j], rd);
    }
    _mm_storeu_pd(pv + k, v);
    _mm_storeu_pd(px + k, x);
    _mm_storeu_pd(py + k, y);
    _mm_storeu_pd(pxx + k, xx);
    _mm_storeu_pd(pyy + k, yy);
    _mm_storeu_pd(pxy + k, xy);
  }
#else
  for (int k = 0; k < 4; ++k) {
    pv[k] = px[k] = py[k] = pxx[k] = pyy[k] = pxy[k] = 0;
    for (int j = 0; j < 4; ++j) {
      const float* row = block + kN * (j + kN * k);
      const double r0 = row[0], r1 = row[1], r2 = row[2], r3 = row[3];
      const double rv = wx[0] * r0 + wx[1] * r1 + wx[2] * r2 + wx[3] * r3;
      const double rd = dx[0] * r0 + dx[1] * r1 + dx[2] * r2 + dx[3] * r3;
      const double rdd = ddx[0] * r0 + ddx[1] * r1 + ddx[2] * r2 + ddx[3] * r3;
      pv[k] += wy[j] * rv;
      px[k] += wy[j] * rd;
      py[k] += dy[j] * rv;
      pxx[k] += wy[j] * rdd;
      pyy[k] += ddy[j] * rv;
      pxy[k] += dy[j] * rd;
    }
  }
#endif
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
    double pv[4], px[4], py[4];  // each z-plane's value, x- and y-derivative
    PlaneSums(block, wx, dx, wy, dy, pv, px, py);
    for (int k = 0; k < 4; ++k) {
      v += wz[k] * pv[k];
      gx += wz[k] * px[k];
      gy += wz[k] * py[k];
      gz += dz[k] * pv[k];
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
  double pv[4], px[4], py[4], pxx[4], pyy[4], pxy[4];
  PlaneSumsSecond(block, wx, dx, ddx, wy, dy, ddy, pv, px, py, pxx, pyy, pxy);
  for (int k = 0; k < 4; ++k) {
    v += wz[k] * pv[k];
    gx += wz[k] * px[k];
    gy += wz[k] * py[k];
    gz += dz[k] * pv[k];
    hxx += wz[k] * pxx[k];
    hyy += wz[k] * pyy[k];
    hzz += ddz[k] * pv[k];
    hxy += wz[k] * pxy[k];
    hxz += dz[k] * px[k];
    hyz += dz[k] * py[k];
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
  double pv[4];
  PlaneValues(block, wx, wy, pv);
  double v = 0;
  for (int k = 0; k < 4; ++k) v += wz[k] * pv[k];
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

namespace internal {
bool SetTricubicAvx(bool enabled) {
#if defined(JOINTSYNTH_SDF_AVX)
  const bool before = avx_enabled;
  avx_enabled = enabled && __builtin_cpu_supports("avx") != 0;
  return before;
#else
  (void)enabled;
  return false;
#endif
}
}  // namespace internal

}  // namespace jointsynth
