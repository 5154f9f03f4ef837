#include "voxel/contact/smooth_contact_area.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "voxel/base/demand.h"
#include "voxel/support/hash.h"
#include "voxel/geometry/marching_cubes.h"

namespace jointsynth {
namespace {

// C¹ smoothstep from 0 at lo to 1 at hi.
double Ramp(double v, double lo, double hi) {
  const double t = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

}  // namespace

SmoothContactSurface SmoothContactSurface::Build(const VoxelBody& measured, const VoxelBody& other,
                                                 const SmoothContactOptions& options, int threads) {
  JOINTSYNTH_DEMAND(options.contact_hi > options.contact_lo && options.contact_lo >= 0);
  SmoothContactSurface s;
  s.options_ = options;
  const double h = measured.voxel_mm();
  const SmoothField field(measured.grid(), options.sigma_vox, threads);
  MarchingCubesOptions mc;
  mc.iso = 0.5;
  const MarchingCubesResult surface = RunMarchingCubes(field.dims(), field.values(), h, mc);
  const Eigen::Vector3d shift = Eigen::Vector3d::Constant(-field.pad() * h);  // padded lattice → G

  // Triangles binned by 8³-voxel blocks of their centroid, bins in lexicographic order.
  std::map<std::tuple<int, int, int>, std::vector<int32_t>> by_bin;
  std::vector<Eigen::Vector3d> centroids;
  std::vector<double> areas;
  for (const auto& tri : surface.mesh.triangles) {
    const Eigen::Vector3d& a = surface.mesh.vertices[tri[0]];
    const Eigen::Vector3d& b = surface.mesh.vertices[tri[1]];
    const Eigen::Vector3d& c = surface.mesh.vertices[tri[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    if (area <= 0) continue;
    // The triangle is sampled at a point drawn uniformly within it by a hash of its index (fixed to
    // the body): centroids of marching-cubes triangles share a few phases relative to the lattice,
    // which would make the other field's trilinear ripple add up coherently at aligned poses.
    const uint64_t jitter = SplitMix64(static_cast<uint64_t>(centroids.size()) ^ 0x5a17u);
    double r1 = UnitFromHash(jitter), r2 = UnitFromHash(jitter + 1);
    if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
    const Eigen::Vector3d centroid = a + r1 * (b - a) + r2 * (c - a) + shift;
    const Eigen::Vector3i key = (centroid / (8 * h)).array().floor().cast<int>();
    by_bin[{key.z(), key.y(), key.x()}].push_back(static_cast<int32_t>(centroids.size()));
    centroids.push_back(centroid);
    areas.push_back(area);
    s.surface_area_mm2_ += area;
  }
  for (const auto& [key, members] : by_bin) {
    Bin bin;
    bin.first = static_cast<int32_t>(s.centroids_G_mm_.size());
    bin.count = static_cast<int32_t>(members.size());
    Eigen::Vector3d lo = centroids[members[0]], hi = lo;
    for (int32_t m : members) {
      s.centroids_G_mm_.push_back(centroids[m]);
      s.areas_.push_back(areas[m]);
      lo = lo.cwiseMin(centroids[m]);
      hi = hi.cwiseMax(centroids[m]);
    }
    bin.centre_G_mm = 0.5 * (lo + hi);
    bin.radius_mm = 0.5 * (hi - lo).norm();
    s.bins_.push_back(bin);
  }
  s.other_field_ = SmoothField(other.grid(), options.sigma_vox, threads);
  const double ho = other.voxel_mm();
  s.other_lo_G_mm_ = Eigen::Vector3d::Constant(-s.other_field_.pad() * ho);
  s.other_hi_G_mm_ = (s.other_field_.dims().cast<double>().array() - 1 - s.other_field_.pad()) * ho;
  // The coarse max of φ_O per kBlock³ block of lattice points.
  const Eigen::Vector3i d = s.other_field_.dims();
  s.coarse_dims_ = (d.array() + kBlock - 1) / kBlock;
  s.coarse_max_.assign(static_cast<size_t>(s.coarse_dims_.prod()), 0.0f);
  const std::span<const float> values = s.other_field_.values();
  for (int k = 0; k < d.z(); ++k)
    for (int j = 0; j < d.y(); ++j)
      for (int i = 0; i < d.x(); ++i) {
        const float v = values[i + static_cast<int64_t>(d.x()) * (j + static_cast<int64_t>(d.y()) * k)];
        float& m = s.coarse_max_[(i / kBlock) + s.coarse_dims_.x() * ((j / kBlock) + s.coarse_dims_.y() * (k / kBlock))];
        m = std::max(m, v);
      }
  return s;
}

bool SmoothContactSurface::FarFromOther(const Eigen::Vector3d& centre_O_mm, double radius_mm) const {
  // Sample(p) reads the lattice points floor(q) … floor(q) + 1 per axis, q = p/h + pad, and is a
  // convex combination of them (to rounding, ~1e-16; the margin below absorbs it).
  const double h = other_field_.voxel_mm(), pad = other_field_.pad();
  const Eigen::Vector3i d = other_field_.dims();
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const double q_lo = std::floor((centre_O_mm[a] - radius_mm) / h + pad);
    const double q_hi = std::floor((centre_O_mm[a] + radius_mm) / h + pad) + 1;
    if (!(q_lo == q_lo) || !(q_hi == q_hi)) return false;  // NaN: say nothing
    if (q_hi < 0 || q_lo > d[a] - 1) return true;          // wholly outside the lattice: φ_O = 0
    lo[a] = static_cast<int>(std::max(0.0, q_lo)) / kBlock;
    hi[a] = static_cast<int>(std::min<double>(d[a] - 1, q_hi)) / kBlock;
  }
  const float threshold = static_cast<float>(options_.contact_lo - 1e-6);
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i)
        if (coarse_max_[i + coarse_dims_.x() * (j + static_cast<int64_t>(coarse_dims_.y()) * k)] > threshold)
          return false;
  return true;
}

bool SmoothContactSurface::BinSum(size_t b, const Eigen::Isometry3d& X_OM, double* sum) const {
  const Bin& bin = bins_[b];
  const Eigen::Vector3d c = X_OM * bin.centre_G_mm;
  if (((c.array() + bin.radius_mm) < other_lo_G_mm_.array()).any() ||
      ((c.array() - bin.radius_mm) > other_hi_G_mm_.array()).any())
    return false;  // the whole bin lies where φ_O = 0: it adds exactly 0
  if (options_.skip_far_bins && FarFromOther(c, bin.radius_mm)) return false;  // every φ_O ≤ contact_lo: 0
  double bin_sum = 0;
  for (int32_t t = bin.first; t < bin.first + bin.count; ++t) {
    const double phi = other_field_.Sample(X_OM * centroids_G_mm_[t]);
    if (phi <= options_.contact_lo) continue;
    bin_sum += areas_[t] * Ramp(phi, options_.contact_lo, options_.contact_hi);
  }
  *sum = bin_sum;
  return true;
}

double SmoothContactSurface::Area_mm2(const Eigen::Isometry3d& X_OM, WorkerTeam* team) const {
  double total = 0;
  if (team && team->size() > 1) {
    // Chunks of consecutive bins on the team; the sums are then added in bin order, as below. A
    // skipped bin keeps its +0, and adding +0 to the (non-negative) total changes no bit.
    std::vector<double> sums(bins_.size(), 0.0);
    constexpr int64_t kChunk = 16;
    const int64_t bins = static_cast<int64_t>(bins_.size());
    team->Run((bins + kChunk - 1) / kChunk, [&](int64_t chunk) {
      for (int64_t b = chunk * kChunk; b < std::min(bins, (chunk + 1) * kChunk); ++b)
        BinSum(static_cast<size_t>(b), X_OM, &sums[b]);
    });
    for (const double sum : sums) total += sum;
    return total;
  }
  for (size_t b = 0; b < bins_.size(); ++b) {
    double bin_sum;
    if (BinSum(b, X_OM, &bin_sum)) total += bin_sum;
  }
  return total;
}

}  // namespace jointsynth
