#include "voxel/imaging/resample.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "voxel/support/parallel.h"

namespace jointsynth {
namespace {

// Per output index n along one axis: the lower old index, the upper one (clamped) and the weight
// of the upper one; for nearest neighbour, the nearest old index.
struct AxisTable {
  std::vector<int> lo, hi, nearest;
  std::vector<double> w_hi;
};

AxisTable MakeAxisTable(int old_dims, double old_spacing, int new_dims, double h) {
  AxisTable t;
  t.lo.resize(new_dims);
  t.hi.resize(new_dims);
  t.nearest.resize(new_dims);
  t.w_hi.resize(new_dims);
  const double max_index = old_dims - 1;
  for (int n = 0; n < new_dims; ++n) {
    const double x_mm = 0.5 * max_index * old_spacing + h * (n - 0.5 * (new_dims - 1));
    const double x = std::clamp(x_mm / old_spacing, 0.0, max_index);
    const int lo = std::min(static_cast<int>(std::floor(x)), old_dims - 1);
    t.lo[n] = lo;
    t.hi[n] = std::min(lo + 1, old_dims - 1);
    t.w_hi[n] = x - lo;
    t.nearest[n] = std::min(static_cast<int>(std::floor(x + 0.5)), old_dims - 1);
  }
  return t;
}

int Threads(const ResampleOptions& o) { return o.threads > 0 ? o.threads : DefaultThreadCount(); }

}  // namespace

Expected<ImageGeometry> CubicGeometry(const ImageGeometry& g, double voxel_mm) {
  JOINTSYNTH_DEMAND(g.dims.minCoeff() >= 1);
  const double h = voxel_mm == 0 ? g.spacing_mm.minCoeff() : voxel_mm;
  if (!(h > 0) || !std::isfinite(h)) {
    std::ostringstream msg;
    msg << "voxel edge must be > 0 mm, got " << voxel_mm;
    return Error{"", 0, "voxel_mm", msg.str()};
  }
  ImageGeometry out;
  out.direction = g.direction;
  out.spacing_mm = Eigen::Vector3d::Constant(h);
  double total = 1;
  for (int a = 0; a < 3; ++a) {
    const double n = std::max(1.0, std::round(g.dims[a] * g.spacing_mm[a] / h));
    total *= n;
    if (n > 2147483647.0 || total > 8589934592.0) {
      std::ostringstream msg;
      msg << "voxel edge " << h << " mm gives too many voxels for a field of view of "
          << g.dims[a] * g.spacing_mm[a] << " mm";
      return Error{"", 0, "voxel_mm", msg.str()};
    }
    out.dims[a] = static_cast<int>(n);
  }
  const Eigen::Vector3d old_half = g.spacing_mm.cwiseProduct((g.dims.cast<double>() -
                                                               Eigen::Vector3d::Ones()) * 0.5);
  const Eigen::Vector3d new_half = h * (out.dims.cast<double>() - Eigen::Vector3d::Ones()) * 0.5;
  out.origin_mm = g.origin_mm + g.direction * (old_half - new_half);
  return out;
}

namespace {

// The cubic output image for `image` (CubicGeometry(image.geometry, options.voxel_mm), data sized,
// values unset) and the per-axis tables from output to input indices. Error if voxel_mm is invalid.
template <class T>
Expected<Image<T>> CubicTarget(const Image<T>& image, const ResampleOptions& options, AxisTable* tx,
                               AxisTable* ty, AxisTable* tz) {
  const ImageGeometry& g = image.geometry;
  JOINTSYNTH_DEMAND(static_cast<int64_t>(image.data.size()) == g.size() && g.size() > 0);
  auto geometry = CubicGeometry(g, options.voxel_mm);
  if (!geometry) return geometry.error();
  Image<T> out;
  out.geometry = *geometry;
  const Eigen::Vector3i& nd = out.geometry.dims;
  const double h = out.geometry.spacing_mm.x();
  *tx = MakeAxisTable(g.dims.x(), g.spacing_mm.x(), nd.x(), h);
  *ty = MakeAxisTable(g.dims.y(), g.spacing_mm.y(), nd.y(), h);
  *tz = MakeAxisTable(g.dims.z(), g.spacing_mm.z(), nd.z(), h);
  out.data.resize(out.geometry.size());
  return out;
}

}  // namespace

Expected<ScalarImage> ResampleToCubic(const ScalarImage& image, const ResampleOptions& options) {
  const ImageGeometry& g = image.geometry;
  AxisTable tx, ty, tz;
  Expected<ScalarImage> target = CubicTarget(image, options, &tx, &ty, &tz);
  if (!target) return target.error();
  ScalarImage& out = *target;
  const Eigen::Vector3i& nd = out.geometry.dims;
  const float* src = image.data.data();
  const int64_t nx = g.dims.x(), nxy = nx * g.dims.y();
  ParallelFor(nd.z(), Threads(options), [&](int, int64_t k) {
    const double wz = tz.w_hi[k];
    const int64_t z0 = tz.lo[k] * nxy, z1 = tz.hi[k] * nxy;
    for (int j = 0; j < nd.y(); ++j) {
      const double wy = ty.w_hi[j];
      const int64_t y0 = ty.lo[j] * nx, y1 = ty.hi[j] * nx;
      const float* r00 = src + z0 + y0;
      const float* r01 = src + z0 + y1;
      const float* r10 = src + z1 + y0;
      const float* r11 = src + z1 + y1;
      float* dst = out.data.data() + out.geometry.LinearIndex(0, j, static_cast<int>(k));
      for (int i = 0; i < nd.x(); ++i) {
        const int x0 = tx.lo[i], x1 = tx.hi[i];
        const double wx = tx.w_hi[i];
        const double c00 = r00[x0] + wx * (r00[x1] - r00[x0]);
        const double c01 = r01[x0] + wx * (r01[x1] - r01[x0]);
        const double c10 = r10[x0] + wx * (r10[x1] - r10[x0]);
        const double c11 = r11[x0] + wx * (r11[x1] - r11[x0]);
        const double c0 = c00 + wy * (c01 - c00);
        const double c1 = c10 + wy * (c11 - c10);
        dst[i] = static_cast<float>(c0 + wz * (c1 - c0));
      }
    }
  });
  return target;
}

Expected<LabelImage> ResampleToCubic(const LabelImage& image, const ResampleOptions& options) {
  const ImageGeometry& g = image.geometry;
  AxisTable tx, ty, tz;
  Expected<LabelImage> target = CubicTarget(image, options, &tx, &ty, &tz);
  if (!target) return target.error();
  LabelImage& out = *target;
  const Eigen::Vector3i& nd = out.geometry.dims;
  ParallelFor(nd.z(), Threads(options), [&](int, int64_t k) {
    for (int j = 0; j < nd.y(); ++j) {
      const uint16_t* row = image.data.data() + g.LinearIndex(0, ty.nearest[j], tz.nearest[k]);
      uint16_t* dst = out.data.data() + out.geometry.LinearIndex(0, j, static_cast<int>(k));
      for (int i = 0; i < nd.x(); ++i) dst[i] = row[tx.nearest[i]];
    }
  });
  return target;
}

double SampleTrilinear(const ScalarImage& image, const Eigen::Vector3d& ijk) {
  const ImageGeometry& g = image.geometry;
  JOINTSYNTH_DEMAND(g.size() > 0);
  int lo[3], hi[3];
  double w[3];
  for (int a = 0; a < 3; ++a) {
    const double x = std::clamp(ijk[a], 0.0, static_cast<double>(g.dims[a] - 1));
    lo[a] = std::min(static_cast<int>(std::floor(x)), g.dims[a] - 1);
    hi[a] = std::min(lo[a] + 1, g.dims[a] - 1);
    w[a] = x - lo[a];
  }
  double v = 0;
  for (int c = 0; c < 8; ++c) {
    const int i = (c & 1) ? hi[0] : lo[0], j = (c & 2) ? hi[1] : lo[1], k = (c & 4) ? hi[2] : lo[2];
    const double wc = ((c & 1) ? w[0] : 1 - w[0]) * ((c & 2) ? w[1] : 1 - w[1]) *
                      ((c & 4) ? w[2] : 1 - w[2]);
    v += wc * image.at(i, j, k);
  }
  return v;
}

}  // namespace jointsynth
