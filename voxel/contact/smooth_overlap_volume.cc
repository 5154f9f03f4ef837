#include "voxel/contact/smooth_overlap_volume.h"

#include <algorithm>
#include <cmath>

#include "voxel/base/demand.h"
#include "voxel/support/hash.h"

namespace jointsynth {
namespace {

// out[p] = OR (kAll false) or AND (kAll true) of in[p + r·e_axis] over r in [lo, hi], a point outside
// the lattice reading 0. Every loop runs over long contiguous runs (a whole slab, or a slab's block of
// rows) so that it vectorises; along x, the runs are a slab's rows end to end, and the few points of
// each row whose window leaves the row are then recomputed one by one.
template <bool kAll>
void WindowAlongAxis(const std::vector<uint8_t>& in, std::vector<uint8_t>& out, const int64_t extent[3], int axis,
                     int lo, int hi, int threads) {
  const int64_t nx = extent[0], ny = extent[1], nz = extent[2], slab = nx * ny;
  const auto combine = [](uint8_t m, uint8_t x) -> uint8_t { return kAll ? (m & x) : (m | x); };
  const uint8_t init = kAll ? 1 : 0;
  ParallelFor(nz, threads, [&](int, int64_t k) {
    uint8_t* __restrict b = out.data() + k * slab;
    std::fill(b, b + slab, init);
    for (int r = lo; r <= hi; ++r) {
      // The output run [first, end) of this slab and the input it reads, r·stride further on.
      int64_t first = 0, end = slab, offset = 0;
      if (axis == 0) {
        first = std::max(0, -r), end = slab - std::max(0, r), offset = r;
      } else if (axis == 1) {
        first = std::max(0, -r) * nx, end = (ny - std::max(0, r)) * nx, offset = r * nx;
      } else if (k + r < 0 || k + r >= nz) {
        first = end = 0;
      } else {
        offset = r * slab;
      }
      if (end > first) {
        const uint8_t* __restrict a = in.data() + (k * slab + first + offset);
        uint8_t* __restrict d = b + first;
        for (int64_t q = 0; q < end - first; ++q) d[q] = combine(d[q], a[q]);
      }
      if (kAll) {  // the points whose tap r leaves the lattice read 0
        std::fill(b, b + std::clamp<int64_t>(first, 0, slab), uint8_t{0});
        std::fill(b + std::clamp<int64_t>(end, 0, slab), b + slab, uint8_t{0});
      }
    }
    if (axis == 0) {
      // The points i < −lo and i ≥ nx − hi of each row, whose window leaves the row.
      const uint8_t* a = in.data() + k * slab;
      const int64_t head = std::min<int64_t>(nx, std::max(0, -lo));
      const int64_t tail = std::max<int64_t>(head, nx - std::max(0, hi));
      const auto exact = [&](int64_t row, int64_t i) {
        uint8_t m = init;
        for (int r = lo; r <= hi; ++r) m = combine(m, i + r >= 0 && i + r < nx ? a[row + i + r] : uint8_t{0});
        b[row + i] = m;
      };
      for (int64_t row = 0; row < slab; row += nx) {
        for (int64_t i = 0; i < head; ++i) exact(row, i);
        for (int64_t i = tail; i < nx; ++i) exact(row, i);
      }
    }
  });
}

// The window along the three axes in turn, into `out` (which may be `in`: only the first pass reads
// it); `scratch` is a buffer of in's size.
template <bool kAll>
void Window(const std::vector<uint8_t>& in, std::vector<uint8_t>& out, std::vector<uint8_t>& scratch,
            const int64_t extent[3], int lo, int hi, int threads) {
  out.resize(in.size());
  scratch.resize(in.size());
  WindowAlongAxis<kAll>(in, scratch, extent, 0, lo, hi, threads);
  WindowAlongAxis<kAll>(scratch, out, extent, 1, lo, hi, threads);
  WindowAlongAxis<kAll>(out, scratch, extent, 2, lo, hi, threads);
  out.swap(scratch);
}

template <bool kAll>
std::vector<uint8_t> Window(const std::vector<uint8_t>& in, const int64_t extent[3], int lo, int hi, int threads) {
  std::vector<uint8_t> out, scratch;
  Window<kAll>(in, out, scratch, extent, lo, hi, threads);
  return out;
}

}  // namespace

SmoothOverlap SmoothOverlap::Build(const VoxelBody& fixed, const VoxelBody& moving, double sigma_vox,
                                   int subsamples, int threads) {
  const double h = moving.voxel_mm();
  JOINTSYNTH_DEMAND(std::abs(fixed.voxel_mm() - h) <= 1e-12 * h);
  JOINTSYNTH_DEMAND(sigma_vox >= 0.5 && subsamples >= 1 && subsamples <= 8);
  SmoothOverlap s;
  s.field_ = SmoothField(fixed.grid(), sigma_vox, threads);
  s.gain_ = sigma_vox * std::sqrt(2.0 * M_PI);
  s.voxel_mm_ = h;
  const int n = subsamples;
  s.samples_per_voxel_ = n * n * n;
  const auto& voxels = moving.bricks().voxels();
  // Each voxel's sub-samples in their own slots, chunks of voxels on the workers.
  s.samples_G_mm_.resize(voxels.size() * s.samples_per_voxel_);
  constexpr int64_t kVoxelChunk = 4096;
  const int64_t voxel_count = static_cast<int64_t>(voxels.size());
  ParallelFor((voxel_count + kVoxelChunk - 1) / kVoxelChunk, threads, [&](int, int64_t chunk) {
    for (int64_t q = chunk * kVoxelChunk; q < std::min(voxel_count, (chunk + 1) * kVoxelChunk); ++q) {
      const Eigen::Vector3i& v = voxels[q];
      Eigen::Vector3d* out = s.samples_G_mm_.data() + q * s.samples_per_voxel_;
      const uint64_t voxel_hash = HashLattice(v.x(), v.y(), v.z());
      uint32_t k = 0;
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
          for (int c = 0; c < n; ++c, ++k) {
            const uint64_t key = HashTag(voxel_hash, k);  // HashIndex(v, k)
            const Eigen::Vector3d o((a + UnitFromHash(key)) / n - 0.5, (b + UnitFromHash(key + 1)) / n - 0.5,
                                    (c + UnitFromHash(key + 2)) / n - 0.5);
            out[k] = (v.cast<double>() + o) * h;
          }
    }
  });
  for (const Eigen::Vector3i& v : voxels) s.centres_G_mm_.push_back(v.cast<double>() * h);
  s.voxels_ = voxels;
  s.BuildCellFlags(threads);
  s.BuildSlabs(moving.bricks().bricks());
  return s;
}

void SmoothOverlap::BuildCellFlags(int threads) {
  // The per-cell flags (see cell_flags_ in the header): thresholds at the lattice points, then separable
  // windows along each axis. Out of the lattice a point counts as neither above zero nor sure.
  const Eigen::Vector3i d = field_.dims();
  const int64_t nx = d.x(), ny = d.y(), nz = d.z();
  const double zero = 0.5 - 0.5 / gain_;
  const size_t points = static_cast<size_t>(nx * ny * nz);
  // The trilinear value lies between its corners' least and greatest up to a few ulps of rounding;
  // the per-cell tests keep a margin of 1e-9 beyond that (the voxel-level kNear test was exact before
  // them and stays so, so that the skipped voxels stay the same).
  constexpr double kMargin = 1e-9;
  std::vector<uint8_t> above_zero(points), maybe_above_zero(points), surely_one(points);
  const std::span<const float> values = field_.values();
  for (size_t i = 0; i < points; ++i) {
    const double phi = values[i];
    above_zero[i] = phi > zero;
    maybe_above_zero[i] = phi > zero - kMargin;
    surely_one[i] = 0.5 + gain_ * ((phi - kMargin) - 0.5) >= 1.0;  // ψ's own arithmetic, before the clamp
  }
  const int64_t extent[3] = {nx, ny, nz};
  const std::vector<uint8_t> a = Window<false>(above_zero, extent, -1, 2, threads);
  const std::vector<uint8_t> voxel_one = Window<true>(surely_one, extent, -1, 2, threads);
  const std::vector<uint8_t> cell_any = Window<false>(maybe_above_zero, extent, 0, 1, threads);
  const std::vector<uint8_t> cell_one = Window<true>(surely_one, extent, 0, 1, threads);
  cell_flags_.assign(points, 0);
  for (size_t i = 0; i < points; ++i) {
    uint8_t f = 0;
    if (a[i]) f |= kNear;
    if (voxel_one[i]) f |= kVoxelSurelyOne;
    if (cell_one[i]) f |= kCellSurelyOne;
    else if (cell_any[i]) f |= kCellMixed;
    cell_flags_[i] = f;
  }
  // Chebyshev distance to the nearest kNear cell, by repeated 3×3×3 dilation (separable): after t
  // dilations `reached` holds the cells within distance t.
  near_distance_.assign(a.size(), kMaxNearDistance + 1);
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i]) near_distance_[i] = 0;
  std::vector<uint8_t> reached = a, scratch(a.size());
  for (int t = 1; t <= kMaxNearDistance; ++t) {
    Window<false>(reached, reached, scratch, extent, -1, 1, threads);
    const uint8_t tt = static_cast<uint8_t>(t);
    for (size_t i = 0; i < reached.size(); ++i)
      near_distance_[i] = reached[i] && near_distance_[i] > tt ? tt : near_distance_[i];
  }
}

SmoothOverlap::Slab SmoothOverlap::MakeSlab(int32_t first, int32_t count) const {
  Slab slab;
  slab.first = first;
  slab.count = count;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int32_t u = first; u < first + count; ++u) sum += centres_G_mm_[u];
  slab.centre_G_mm = sum / count;
  double r = 0;
  for (int32_t u = first; u < first + count; ++u) r = std::max(r, (centres_G_mm_[u] - slab.centre_G_mm).norm());
  slab.reach_cells = static_cast<int>(std::ceil(r / voxel_mm_ + 1e-9));
  return slab;
}

void SmoothOverlap::BuildSlabs(std::span<const Brick> bricks) {
  for (const Brick& brick : bricks) {
    brick_first_.push_back(brick.first);
    brick_count_.push_back(brick.count);
    brick_slab_first_.push_back(static_cast<int32_t>(slabs_.size()));
    for (int32_t q = brick.first; q < brick.first + brick.count;) {
      const int32_t first = q;
      const int z = voxels_[q].z();
      while (q < brick.first + brick.count && voxels_[q].z() == z) ++q;
      slabs_.push_back(MakeSlab(first, q - first));
    }
    brick_slab_count_.push_back(static_cast<int32_t>(slabs_.size()) - brick_slab_first_.back());
    brick_wholes_.push_back(MakeSlab(brick.first, brick.count));  // the brick as a whole, the same way as a slab
  }
}

OverlapResult SmoothOverlap::Volume(const Eigen::Isometry3d& X_FM, std::span<const uint8_t> moving_brick_mask) const {
  Query query;
  query.moving_brick_mask = moving_brick_mask;
  const Result r = Evaluate(X_FM, query);
  OverlapResult result;
  result.volume_mm3 = r.volume_mm3;
  result.voxels_visited = r.voxels_visited;
  return result;
}

SmoothOverlap::Result SmoothOverlap::Evaluate(const Eigen::Isometry3d& X_FM, const Query& query) const {
  return query.slope_direction_F ? EvaluateImpl<true>(X_FM, query) : EvaluateImpl<false>(X_FM, query);
}

bool SmoothOverlap::CellIndex(const Eigen::Vector3d& c, int64_t* index) const {
  // The lattice cell of c (lattice units): floor(c) inside [0, dims), by truncation (c ≥ 0 there).
  const Eigen::Vector3i dims = field_.dims();
  if (!(c.x() >= 0 && c.y() >= 0 && c.z() >= 0 && c.x() < dims.x() && c.y() < dims.y() && c.z() < dims.z()))
    return false;
  *index = static_cast<int64_t>(c.x()) + dims.x() * (static_cast<int64_t>(c.y()) + dims.y() * static_cast<int64_t>(c.z()));
  return true;
}

template <bool kSlope>
void SmoothOverlap::BrickSums(size_t b, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                              const Eigen::Vector3d& direction, const Query& query, BrickSum* out) const {
  const double zero = 0.5 - 0.5 / gain_;  // ψ(φ) = 0 for φ ≤ zero
  double brick_sum = 0, brick_slope = 0;
  int64_t skipped = 0, interpolated = 0;
  // A voxel found beyond kNear at Chebyshev distance d (near_distance_, in cells) vouches for the
  // voxels after it that lie closer than d − 1 voxels to it: a displacement w (moving voxels) moves
  // the mapped centre by at most |w| cells along each fixed axis, so their cells lie within
  // Chebyshev d − 1 of its cell, none of them kNear. Integer |w|² < (d − 1)² keeps |w| at least
  // 1/16 cell short of d − 1, far beyond the rounding of the mapped centres.
  int32_t far_anchor = -1;
  int far_radius2 = 0;
  if (query.skip_far_slabs) {
    // The whole brick first, by the slabs' argument below.
    const Slab& whole = brick_wholes_[b];
    int64_t cell;
    if (CellIndex(field_.ToLattice(R * whole.centre_G_mm + t), &cell) && near_distance_[cell] > whole.reach_cells) {
      *out = BrickSum{};
      out->skipped = brick_slab_count_[b];
      return;
    }
  }
  for (int32_t g = brick_slab_first_[b]; g < brick_slab_first_[b] + brick_slab_count_[b]; ++g) {
    const Slab& slab = slabs_[g];
    if (query.skip_far_slabs) {
      // Every voxel centre of the slab lies within reach_cells (Chebyshev, in cells) of the slab
      // centre's cell; beyond near_distance_ none of their cells has kNear.
      int64_t cell;
      const Eigen::Vector3d c = field_.ToLattice(R * slab.centre_G_mm + t);
      if (CellIndex(c, &cell) && near_distance_[cell] > slab.reach_cells) {
        ++skipped;
        continue;
      }
    }
    for (int32_t q = slab.first; q < slab.first + slab.count; ++q) {
      if (far_anchor >= 0) {
        if ((voxels_[q] - voxels_[far_anchor]).squaredNorm() < far_radius2) continue;
        far_anchor = -1;
      }
      // Skip a voxel whose sub-samples all read ψ = 0, and count 1 for each sub-sample of a voxel
      // whose sub-samples all read ψ = 1 (see cell_flags_): the sum is bitwise the same.
      const Eigen::Vector3d c = field_.ToLattice(R * centres_G_mm_[q] + t);
      int64_t cell;
      if (!CellIndex(c, &cell)) continue;
      const uint8_t voxel_flags = cell_flags_[cell];
      if (!(voxel_flags & kNear)) {
        if (query.skip_far_slabs && near_distance_[cell] >= 2) {
          far_anchor = q;
          far_radius2 = (near_distance_[cell] - 1) * (near_distance_[cell] - 1);
        }
        continue;
      }
      if (voxel_flags & kVoxelSurelyOne) {
        for (int k = 0; k < samples_per_voxel_; ++k) brick_sum += 1.0;
        continue;
      }
      const Eigen::Vector3d* p = samples_G_mm_.data() + static_cast<size_t>(q) * samples_per_voxel_;
      for (int k = 0; k < samples_per_voxel_; ++k) {
        SmoothField::Location at;
        if (!field_.Locate(R * p[k] + t, &at)) continue;  // φ = 0
        const uint8_t flags = cell_flags_[at.corner];
        if (flags & kCellSurelyOne) {
          brick_sum += 1.0;
          continue;
        }
        if (!(flags & kCellMixed)) continue;  // every corner ≤ zero: φ ≤ zero, ψ = 0
        ++interpolated;
        const double phi = field_.Interpolate(at);
        if (phi <= zero) continue;
        const double psi = 0.5 + gain_ * (phi - 0.5);
        brick_sum += std::clamp(psi, 0.0, 1.0);
        if constexpr (kSlope) {
          if (psi > 0 && psi < 1) brick_slope += gain_ * field_.InterpolateGradient(at).dot(direction);
        }
      }
    }
  }
  out->sum = brick_sum;
  out->slope = brick_slope;
  out->skipped = skipped;
  out->interpolated = interpolated;
}

template <bool kSlope>
SmoothOverlap::Result SmoothOverlap::EvaluateImpl(const Eigen::Isometry3d& X_FM, const Query& query) const {
  const std::span<const uint8_t> moving_brick_mask = query.moving_brick_mask;
  JOINTSYNTH_DEMAND(moving_brick_mask.empty() || moving_brick_mask.size() == brick_first_.size());
  const Eigen::Matrix3d R = X_FM.linear();
  const Eigen::Vector3d& t = X_FM.translation();
  const double weight = 1.0 / samples_per_voxel_;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  if constexpr (kSlope) direction = *query.slope_direction_F;
  const size_t bricks = brick_first_.size();
  const auto visited = [&](size_t b) { return moving_brick_mask.empty() || moving_brick_mask[b] != 0; };
  Result result;
  double total = 0, total_slope = 0;
  if (query.team && query.team->size() > 1) {
    // Brick sums in parallel (chunks of consecutive bricks), then added in brick order as below:
    // bitwise the same V whatever the team's size.
    std::vector<BrickSum> sums(bricks);
    constexpr int64_t kChunk = 8;
    query.team->Run((static_cast<int64_t>(bricks) + kChunk - 1) / kChunk, [&](int64_t chunk) {
      const size_t end = std::min(bricks, static_cast<size_t>((chunk + 1) * kChunk));
      for (size_t b = static_cast<size_t>(chunk * kChunk); b < end; ++b)
        if (visited(b)) BrickSums<kSlope>(b, R, t, direction, query, &sums[b]);
    });
    for (size_t b = 0; b < bricks; ++b) {
      if (!visited(b)) continue;
      result.voxels_visited += brick_count_[b];
      result.slabs_skipped += sums[b].skipped;
      result.samples_interpolated += sums[b].interpolated;
      total += sums[b].sum * weight;
      if constexpr (kSlope) total_slope += sums[b].slope * weight;
    }
  } else {
    for (size_t b = 0; b < bricks; ++b) {
      if (!visited(b)) continue;
      BrickSum sum;
      BrickSums<kSlope>(b, R, t, direction, query, &sum);
      result.voxels_visited += brick_count_[b];
      result.slabs_skipped += sum.skipped;
      result.samples_interpolated += sum.interpolated;
      total += sum.sum * weight;
      if constexpr (kSlope) total_slope += sum.slope * weight;
    }
  }
  const double h3 = voxel_mm_ * voxel_mm_ * voxel_mm_;
  result.volume_mm3 = total * h3;
  if constexpr (kSlope) result.slope_mm2 = total_slope * h3;
  return result;
}

}  // namespace jointsynth
