// Tests voxel/contact/smooth_overlap_volume.h: the robust overlap measures the geometric overlap of the
// voxel bodies' surfaces (analytic box penetration), is exactly 0 beyond its reach, varies smoothly
// with sub-voxel motion where the thesis kernel jumps, does not reward lattice alignment, and the
// broad phase's mask contract (masked bricks beyond reach leave V bitwise unchanged).
#include "voxel/contact/smooth_overlap_volume.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "voxel/base/grid.h"
#include "voxel/support/hash.h"
#include "voxel/support/parallel.h"
#include "voxel/contact/overlap_volume.h"
#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

VoxelBody Box(const Eigen::Vector3d& size_vox, const Eigen::Vector3d& center_mm, double h = 1.0) {
  ShapeSpec box;
  box.kind = ShapeSpec::Kind::kBox;
  box.size_vox = size_vox;
  return VoxelBody("box", MakeShapeGrid(box, h, center_mm));
}

Eigen::Isometry3d Relative(const VoxelBody& fixed, const VoxelBody& moving, const Eigen::Isometry3d& motion_W) {
  return fixed.grid().X_WG().inverse() * motion_W * moving.grid().X_WG();
}

Eigen::Isometry3d Translation(const Eigen::Vector3d& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = t;
  return X;
}

// A 20³ fixed box (faces at ±10 mm as a union of unit cubes) and an 8³ moving box whose lower face
// is pushed p mm into the fixed box's upper face: the overlap of the two solids is 64·p mm³.
TEST(SmoothOverlap, MeasuresTheGeometricPenetrationOfBoxes) {
  const VoxelBody fixed = Box(Eigen::Vector3d::Constant(20), Eigen::Vector3d::Zero());
  const VoxelBody moving = Box(Eigen::Vector3d::Constant(8), Eigen::Vector3d(0, 14, 0));  // lower face at y = 10
  const SmoothOverlap overlap = SmoothOverlap::Build(fixed, moving, 0.8, 2);
  for (double p : {1.0, 1.37, 2.0, 2.5, 3.9}) {
    const double v = overlap.Volume(Relative(fixed, moving, Translation({0.3, -p, 0.1}))).volume_mm3;
    EXPECT_NEAR(v, 64 * p, 0.01 * 64 * p) << "p = " << p;
  }
}

TEST(SmoothOverlap, IsExactlyZeroBeyondItsReach) {
  const VoxelBody fixed = Box(Eigen::Vector3d::Constant(20), Eigen::Vector3d::Zero());
  const VoxelBody moving = Box(Eigen::Vector3d::Constant(8), Eigen::Vector3d(0, 14, 0));
  const SmoothOverlap overlap = SmoothOverlap::Build(fixed, moving, 0.8, 2);
  // Centres: fixed top row at y = 9.5, moving bottom row at 10.5 + lift.
  const double gap_vox = overlap.reach_vox() - 1.0;
  EXPECT_EQ(overlap.Volume(Relative(fixed, moving, Translation({0, gap_vox + 1e-6, 0}))).volume_mm3, 0.0);
  EXPECT_GT(overlap.Volume(Relative(fixed, moving, Translation({0, -0.2, 0}))).volume_mm3, 0.0);
}

// Sub-voxel motion: pressing the box in by 1/40 voxel at a time, V rises in steps of 64/40 mm³ to
// within 10% everywhere (smooth), while the thesis kernel's steps vary far more (it is piecewise
// smooth with kinks at every lattice crossing); and sliding sideways by a sub-voxel amount, which
// changes no geometric overlap, leaves V within 0.5% (no reward for lattice alignment).
TEST(SmoothOverlap, VariesSmoothlyAndDoesNotRewardAlignment) {
  const VoxelBody fixed = Box(Eigen::Vector3d::Constant(20), Eigen::Vector3d::Zero());
  const VoxelBody moving = Box(Eigen::Vector3d::Constant(8), Eigen::Vector3d(0, 14, 0));
  const SmoothOverlap overlap = SmoothOverlap::Build(fixed, moving, 0.8, 2);
  const auto V = [&](const Eigen::Vector3d& t) { return overlap.Volume(Relative(fixed, moving, Translation(t))).volume_mm3; };
  double worst = 0, worst_thesis = 0;
  for (int i = 0; i < 40; ++i) {
    const double p0 = 1.0 + i / 40.0, p1 = p0 + 1 / 40.0;
    worst = std::max(worst, std::abs((V({0, -p1, 0}) - V({0, -p0, 0})) / (64 / 40.0) - 1));
    const double t0 = ComputeOverlapVolume(fixed, moving, Relative(fixed, moving, Translation({0, -p0, 0}))).volume_mm3;
    const double t1 = ComputeOverlapVolume(fixed, moving, Relative(fixed, moving, Translation({0, -p1, 0}))).volume_mm3;
    worst_thesis = std::max(worst_thesis, std::abs((t1 - t0) / (64 / 40.0) - 1));
  }
  EXPECT_LT(worst, 0.10);
  EXPECT_GT(worst_thesis, 3 * worst);
  const double aligned = V({0, -1.5, 0});
  for (double dx : {0.125, 0.25, 0.5, 0.75})
    EXPECT_NEAR(V({dx, -1.5, dx / 2}), aligned, 0.005 * aligned) << "dx = " << dx;
}

TEST(SmoothOverlap, MaskedBricksBeyondReachLeaveVBitwiseUnchanged) {
  const VoxelBody fixed = Box(Eigen::Vector3d::Constant(20), Eigen::Vector3d::Zero());
  const VoxelBody moving = Box(Eigen::Vector3d(8, 30, 8), Eigen::Vector3d(0, 24.5, 0));  // tall: bricks far above
  const SmoothOverlap overlap = SmoothOverlap::Build(fixed, moving, 0.8, 2);
  const Eigen::Isometry3d X = Relative(fixed, moving, Translation({0.2, -1.3, 0}));
  const double full = overlap.Volume(X).volume_mm3;
  std::vector<uint8_t> mask(moving.bricks().bricks().size(), 1);
  int dropped = 0;
  for (size_t b = 0; b < mask.size(); ++b) {
    const Brick& brick = moving.bricks().bricks()[b];
    int lowest = 1 << 30;
    for (int32_t q = 0; q < brick.count; ++q)
      lowest = std::min(lowest, moving.bricks().voxels()[brick.first + q].y());
    // Moving grid index y → world y = index·h + origin; drop bricks whose lowest voxel is > 6 voxels up.
    if ((moving.grid().X_WG() * Eigen::Vector3d(0, lowest, 0)).y() - 1.3 > 10 + 6) mask[b] = 0, ++dropped;
  }
  ASSERT_GT(dropped, 0);
  EXPECT_EQ(overlap.Volume(X, mask).volume_mm3, full);
}

// The slab skip and the helper team change nothing: V bitwise equal with and without either, at
// poses apart, touching, pressed and rotated; and the slope dV/ds along a direction is the
// derivative of V (central differences of V itself, h = 1e-4 mm, within 1% where V is smooth).
TEST(SmoothOverlap, SlabSkipTeamAndSlopeAgreeWithThePlainSum) {
  const VoxelBody fixed = Box(Eigen::Vector3d(30, 12, 30), Eigen::Vector3d::Zero());
  ShapeSpec sphere;
  sphere.kind = ShapeSpec::Kind::kSphere;
  sphere.size_vox = Eigen::Vector3d::Constant(17);
  const VoxelBody moving("sphere", MakeShapeGrid(sphere, 1.0, Eigen::Vector3d(0, 15, 0)));
  const SmoothOverlap overlap = SmoothOverlap::Build(fixed, moving, 0.8, 2);
  WorkerTeam team(3);
  const Eigen::Vector3d down(0, -1, 0);
  int pressed = 0;
  int64_t skipped = 0;
  for (int i = 0; i < 16; ++i) {
    Eigen::Isometry3d motion = Translation({0.31 * i - 2, 1.0 - 0.3 * i, 0.17 * i});
    motion.linear() = Eigen::AngleAxisd(0.07 * i, Eigen::Vector3d(0.2, 1, -0.4).normalized()).toRotationMatrix();
    const Eigen::Isometry3d X = Relative(fixed, moving, motion);
    SmoothOverlap::Query plain;
    plain.skip_far_slabs = false;
    const double reference = overlap.Evaluate(X, plain).volume_mm3;
    SmoothOverlap::Query fast;
    fast.slope_direction_F = &down;
    const SmoothOverlap::Result r = overlap.Evaluate(X, fast);
    fast.team = &team;
    const SmoothOverlap::Result parallel = overlap.Evaluate(X, fast);
    EXPECT_EQ(r.volume_mm3, reference) << i;
    EXPECT_EQ(parallel.volume_mm3, reference) << i;
    EXPECT_EQ(parallel.slope_mm2, r.slope_mm2) << i;
    EXPECT_EQ(overlap.Volume(X).volume_mm3, reference) << i;
    skipped += r.slabs_skipped;
    if (reference > 1.0) {
      ++pressed;
      const double e = 1e-4;
      const auto at = [&](double s) {
        return overlap.Volume(Relative(fixed, moving, Translation(s * down) * motion)).volume_mm3;
      };
      EXPECT_NEAR(r.slope_mm2, (at(e) - at(-e)) / (2 * e), 0.01 * std::abs(r.slope_mm2) + 1e-6) << i;
    }
  }
  EXPECT_GT(pressed, 5);
  EXPECT_GT(skipped, 0);
}

// The formula of the header summed by brute force: every sub-sample of every moving voxel read
// trilinearly (no near mask, no slab or run skip, no cell flags), per brick in voxel order, then over
// bricks, as the fast path adds them, so that the two agree bitwise.
SmoothOverlap::Result BruteForce(const VoxelBody& fixed, const VoxelBody& moving, double sigma_vox, int n,
                                 const Eigen::Isometry3d& X_FM, const Eigen::Vector3d& direction_F) {
  const SmoothField field(fixed.grid(), sigma_vox);
  const double gain = sigma_vox * std::sqrt(2.0 * M_PI), zero = 0.5 - 0.5 / gain, h = moving.voxel_mm();
  const double weight = 1.0 / (n * n * n);
  const auto& voxels = moving.bricks().voxels();
  double total = 0, total_slope = 0;
  for (const Brick& brick : moving.bricks().bricks()) {
    double sum = 0, slope = 0;
    for (int32_t q = brick.first; q < brick.first + brick.count; ++q) {
      const Eigen::Vector3i& v = voxels[q];
      uint32_t k = 0;
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
          for (int c = 0; c < n; ++c, ++k) {
            const uint64_t key = HashIndex(v.x(), v.y(), v.z(), k);
            const Eigen::Vector3d o((a + UnitFromHash(key)) / n - 0.5, (b + UnitFromHash(key + 1)) / n - 0.5,
                                    (c + UnitFromHash(key + 2)) / n - 0.5);
            const Eigen::Vector3d p_M_mm = (v.cast<double>() + o) * h;
            Eigen::Vector3d gradient;
            const double phi = field.SampleWithGradient(X_FM.linear() * p_M_mm + X_FM.translation(), &gradient);
            if (phi <= zero) continue;
            const double psi = 0.5 + gain * (phi - 0.5);
            sum += std::clamp(psi, 0.0, 1.0);
            if (psi > 0 && psi < 1) slope += gain * gradient.dot(direction_F);
          }
    }
    total += sum * weight;
    total_slope += slope * weight;
  }
  SmoothOverlap::Result r;
  r.volume_mm3 = total * h * h * h;
  r.slope_mm2 = total_slope * h * h * h;
  return r;
}

// The fast path's shortcuts (voxels and sub-samples decided as ψ = 0 or ψ = 1 from the cell flags,
// runs of voxels skipped near a far one, slabs skipped whole) leave V and dV/ds bitwise those of the
// brute-force sum, from apart to pressed deep enough that whole voxels sit where ψ = 1; and the
// shortcuts do decide most sub-samples there.
TEST(SmoothOverlap, ShortcutsAgreeBitwiseWithABruteForceSum) {
  const VoxelBody fixed = Box(Eigen::Vector3d(30, 16, 30), Eigen::Vector3d::Zero(), 0.5);
  ShapeSpec sphere;
  sphere.kind = ShapeSpec::Kind::kSphere;
  sphere.size_vox = Eigen::Vector3d::Constant(21);
  const VoxelBody moving("sphere", MakeShapeGrid(sphere, 0.5, Eigen::Vector3d(0, 9.5, 0)));
  const double sigma = 1.0;
  const SmoothOverlap overlap = SmoothOverlap::Build(fixed, moving, sigma, 2);
  const Eigen::Vector3d down(0, -1, 0);
  int deep = 0;
  for (int i = 0; i < 12; ++i) {
    Eigen::Isometry3d motion = Translation({0.23 * i - 1.1, 0.5 - 0.55 * i, 0.13 * i});
    motion.linear() = Eigen::AngleAxisd(0.11 * i, Eigen::Vector3d(0.5, 1, -0.3).normalized()).toRotationMatrix();
    const Eigen::Isometry3d X = Relative(fixed, moving, motion);
    const SmoothOverlap::Result reference = BruteForce(fixed, moving, sigma, 2, X, down);
    SmoothOverlap::Query query;
    query.slope_direction_F = &down;
    const SmoothOverlap::Result r = overlap.Evaluate(X, query);
    EXPECT_EQ(r.volume_mm3, reference.volume_mm3) << i;
    EXPECT_EQ(r.slope_mm2, reference.slope_mm2) << i;
    EXPECT_EQ(overlap.Volume(X).volume_mm3, reference.volume_mm3) << i;
    if (reference.volume_mm3 > 200) {
      ++deep;
      EXPECT_LT(r.samples_interpolated, 8 * moving.voxel_count() / 2) << i;
    }
  }
  EXPECT_GT(deep, 3);
}

// The per-cell flags and near distances that drive the shortcuts, against their definitions
// (smooth_overlap_volume.h), computed point by point: the windows of lattice values around each cell,
// and the Chebyshev distance to the nearest kNear cell by a search over all of them.
TEST(SmoothOverlap, CellFlagsAndNearDistancesMatchTheirDefinitions) {
  // A ball of radius 4.5 voxels at one end of a 40 × 12 × 13 grid: the other end lies beyond the
  // near distances' saturation.
  VoxelGrid grid(Eigen::Vector3i(40, 12, 13), 0.5);
  for (int k = 0; k < 13; ++k)
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 40; ++i)
        if (Eigen::Vector3d(i - 6.2, j - 5.6, k - 6.1).norm() <= 4.5) grid.Set({i, j, k}, true);
  const VoxelBody fixed("ball", grid);
  const VoxelBody moving = Box(Eigen::Vector3d(4, 4, 4), Eigen::Vector3d(0, 4, 0), 0.5);
  const double sigma = 0.8;
  const SmoothOverlap overlap = SmoothOverlap::Build(fixed, moving, sigma, 2);
  const SmoothField& field = overlap.field();
  const Eigen::Vector3i d = field.dims();
  const std::span<const float> values = field.values();
  ASSERT_EQ(overlap.cell_flags().size(), values.size());
  ASSERT_EQ(overlap.near_distance().size(), values.size());
  const double gain = sigma * std::sqrt(2.0 * M_PI), zero = 0.5 - 0.5 / gain, margin = 1e-9;
  const auto inside = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < d.x() && j < d.y() && k < d.z();
  };
  const auto value = [&](int i, int j, int k) -> double {
    return values[i + d.x() * (j + static_cast<int64_t>(d.y()) * k)];
  };
  const auto surely_one = [&](double phi) { return 0.5 + gain * ((phi - margin) - 0.5) >= 1.0; };
  // any / all of a test over the points cell + lo … cell + hi per axis; a point outside the lattice
  // fails the test.
  const auto over = [&](int i, int j, int k, int lo, int hi, bool all, auto test) {
    bool any_true = false, all_true = true;
    for (int c = lo; c <= hi; ++c)
      for (int b = lo; b <= hi; ++b)
        for (int a = lo; a <= hi; ++a) {
          const bool t = inside(i + a, j + b, k + c) && test(value(i + a, j + b, k + c));
          any_true = any_true || t;
          all_true = all_true && t;
        }
    return all ? all_true : any_true;
  };
  std::vector<Eigen::Vector3i> near_cells;
  int counts[4] = {0, 0, 0, 0};
  for (int k = 0; k < d.z(); ++k)
    for (int j = 0; j < d.y(); ++j)
      for (int i = 0; i < d.x(); ++i) {
        uint8_t expected = 0;
        if (over(i, j, k, -1, 2, false, [&](double phi) { return phi > zero; })) expected |= SmoothOverlap::kNear;
        if (over(i, j, k, -1, 2, true, surely_one)) expected |= SmoothOverlap::kVoxelSurelyOne;
        if (over(i, j, k, 0, 1, true, surely_one)) expected |= SmoothOverlap::kCellSurelyOne;
        else if (over(i, j, k, 0, 1, false, [&](double phi) { return phi > zero - margin; }))
          expected |= SmoothOverlap::kCellMixed;
        const int64_t index = i + d.x() * (j + static_cast<int64_t>(d.y()) * k);
        ASSERT_EQ(overlap.cell_flags()[index], expected) << i << " " << j << " " << k;
        if (expected & SmoothOverlap::kNear) near_cells.push_back({i, j, k});
        for (int f = 0; f < 4; ++f) counts[f] += (expected >> f) & 1;
      }
  for (int f = 0; f < 4; ++f) EXPECT_GT(counts[f], 0) << "flag " << (1 << f) << " never set: the test says little";
  int saturated = 0;
  for (int k = 0; k < d.z(); ++k)
    for (int j = 0; j < d.y(); ++j)
      for (int i = 0; i < d.x(); ++i) {
        int nearest = SmoothOverlap::kMaxNearDistance + 1;
        for (const Eigen::Vector3i& c : near_cells)
          nearest = std::min(nearest, (c - Eigen::Vector3i(i, j, k)).cwiseAbs().maxCoeff());
        saturated += nearest == SmoothOverlap::kMaxNearDistance + 1;
        ASSERT_EQ(overlap.near_distance()[i + d.x() * (j + static_cast<int64_t>(d.y()) * k)], nearest)
            << i << " " << j << " " << k;
      }
  EXPECT_GT(saturated, 0);  // the lattice reaches beyond the saturation distance somewhere
}

}  // namespace
}  // namespace jointsynth
