// Per-evaluation cost of the contact measures at a subtalar-size grid (docs/method.md#speed): two thick
// ellipsoidal shells of ~40,000 voxels each, each on its own 256×256×86 lattice at h = 0.6 mm, placed
// in partial contact: their outer surfaces interpenetrate at the poles by 1.5 or 4 voxels (the
// benchmark argument, in tenths of a voxel). Argument 720 (72 voxels) puts the two shells on top of
// each other, tilted: the worst case, where every voxel of one reaches the other's occupied box.
// Single thread, no culling mask (the plain evaluation that culled runs are compared with).
//
//   build-*/tests/bench/contact_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "voxel/contact/contact_area.h"
#include "voxel/geometry/marching_cubes.h"
#include "voxel/contact/overlap_volume.h"
#include "voxel/contact/smooth_contact_area.h"
#include "voxel/contact/smooth_overlap_volume.h"

namespace jointsynth {
namespace {

constexpr double kH = 0.6;  // mm
const Eigen::Vector3d kSemiAxes(46, 36, 23);  // outer, voxels
constexpr double kThickness = 3.0;            // voxels

VoxelGrid Shell() {
  const Eigen::Vector3i dims(256, 256, 86);
  const Eigen::Vector3d centre(127.5, 127.5, 42.5);
  const Eigen::Vector3d inner = kSemiAxes.array() - kThickness;
  VoxelGrid g(dims, kH);
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i) {
        const Eigen::Vector3d q = Eigen::Vector3d(i, j, k) - centre;
        const double outer_r2 = (q.array() / kSemiAxes.array()).square().sum();
        const double inner_r2 = (q.array() / inner.array()).square().sum();
        if (outer_r2 <= 1.0 && inner_r2 > 1.0) g.Set({i, j, k}, true);
      }
  return g;
}

// Stacks the moving shell on top (+y), tilted 4° about x and 3° about z about its centre, so that its
// lower pole presses `depth_vox` voxels into the fixed shell's upper pole.
Eigen::Isometry3d Placement(double depth_vox) {
  const Eigen::Vector3d c_mm = Eigen::Vector3d(127.5, 127.5, 42.5) * kH;
  Eigen::Isometry3d X_FM = Eigen::Isometry3d::Identity();
  X_FM.translate(c_mm + Eigen::Vector3d(0, (2 * kSemiAxes.y() - depth_vox) * kH, 0));
  X_FM.rotate(Eigen::AngleAxisd(4 * std::numbers::pi / 180, Eigen::Vector3d::UnitX()));
  X_FM.rotate(Eigen::AngleAxisd(3 * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()));
  X_FM.translate(-c_mm);
  return X_FM;
}

struct Fixture {
  VoxelBody fixed{"fixed", Shell()};
  VoxelBody moving{"moving", Shell()};
  ContactSurface fixed_surface = ContactSurface::Build(fixed);
  ContactSurface moving_surface = ContactSurface::Build(moving);
};

const Fixture& GetFixture() {
  static const Fixture f;
  return f;
}

// Benchmark argument: the penetration depth in tenths of a voxel.
double Depth(const benchmark::State& state) { return state.range(0) / 10.0; }

void BM_OverlapVolume(benchmark::State& state) {
  const Fixture& f = GetFixture();
  const Eigen::Isometry3d X_FM = Placement(Depth(state));
  OverlapResult r;
  for (auto _ : state) {
    r = ComputeOverlapVolume(f.fixed, f.moving, X_FM);
    benchmark::DoNotOptimize(r);
  }
  state.counters["voxels_visited"] = static_cast<double>(r.voxels_visited);
  state.counters["volume_mm3"] = r.volume_mm3;
  state.counters["moving_voxels"] = static_cast<double>(f.moving.voxel_count());
}
BENCHMARK(BM_OverlapVolume)->Arg(15)->Arg(40)->Arg(720)->Unit(benchmark::kMillisecond);

// The robust method's measures (docs/method.md#robust-method): the smooth overlap (2³ jittered sub-samples on the
// blurred fixed field, voxels beyond its ramp skipped) and the smooth area, on the same shells; each
// is built once per scene (not timed here).
const SmoothOverlap& GetSmoothOverlap() {
  static const SmoothOverlap o = SmoothOverlap::Build(GetFixture().fixed, GetFixture().moving, 0.8, 2);
  return o;
}

void BM_SmoothOverlapVolume(benchmark::State& state) {
  const SmoothOverlap& o = GetSmoothOverlap();
  const Eigen::Isometry3d X_FM = Placement(Depth(state));
  OverlapResult r;
  for (auto _ : state) {
    r = o.Volume(X_FM);
    benchmark::DoNotOptimize(r);
  }
  state.counters["volume_mm3"] = r.volume_mm3;
}
BENCHMARK(BM_SmoothOverlapVolume)->Arg(15)->Arg(40)->Arg(720)->Unit(benchmark::kMillisecond);

void BM_SmoothContactArea(benchmark::State& state) {
  static const SmoothContactSurface surface = SmoothContactSurface::Build(GetFixture().fixed, GetFixture().moving);
  // X_OM: the fixed (measured) grid frame into the moving grid frame.
  const Eigen::Isometry3d X_OM = Placement(Depth(state)).inverse();
  double area = 0;
  for (auto _ : state) {
    area = surface.Area_mm2(X_OM);
    benchmark::DoNotOptimize(area);
  }
  state.counters["area_mm2"] = area;
}
BENCHMARK(BM_SmoothContactArea)->Arg(15)->Arg(40)->Arg(720)->Unit(benchmark::kMillisecond);

void ReportArea(benchmark::State& state, const ContactAreaResult& r) {
  state.counters["voxels_visited"] = static_cast<double>(r.voxels_visited);
  state.counters["area_mm2"] = r.area_mm2;
  state.counters["intersection"] = static_cast<double>(r.intersection_voxels);
  state.counters["contact"] = static_cast<double>(r.contact_voxels);
  state.counters["cells"] = static_cast<double>(r.cells_counted);
}

// The default: area over the static (fixed) body.
void BM_ContactAreaOverFixed(benchmark::State& state) {
  const Fixture& f = GetFixture();
  const Eigen::Isometry3d X_FM = Placement(Depth(state));
  ContactAreaScratch scratch;
  ContactAreaResult r;
  for (auto _ : state) {
    r = ComputeContactArea(f.fixed, f.fixed_surface, f.moving, X_FM, scratch);
    benchmark::DoNotOptimize(r);
  }
  ReportArea(state, r);
}
BENCHMARK(BM_ContactAreaOverFixed)->Arg(15)->Arg(40)->Arg(720)->Unit(benchmark::kMillisecond);

void BM_ContactAreaOverMoving(benchmark::State& state) {
  const Fixture& f = GetFixture();
  const Eigen::Isometry3d X_MF = Placement(Depth(state)).inverse();
  ContactAreaScratch scratch;
  ContactAreaResult r;
  for (auto _ : state) {
    r = ComputeContactArea(f.moving, f.moving_surface, f.fixed, X_MF, scratch);
    benchmark::DoNotOptimize(r);
  }
  ReportArea(state, r);
}
BENCHMARK(BM_ContactAreaOverMoving)->Arg(15)->Arg(40)->Unit(benchmark::kMillisecond);

// One-time work per body.
void BM_ContactSurfaceBuild(benchmark::State& state) {
  const Fixture& f = GetFixture();
  for (auto _ : state) benchmark::DoNotOptimize(ContactSurface::Build(f.fixed));
}
BENCHMARK(BM_ContactSurfaceBuild)->Unit(benchmark::kMillisecond);

// Whole-surface marching cubes (export and rendering only, never per evaluation).
void BM_MarchingCubesWholeShell(benchmark::State& state) {
  const Fixture& f = GetFixture();
  size_t triangles = 0;
  for (auto _ : state) {
    const MarchingCubesResult r = RunMarchingCubes(f.fixed.grid());
    triangles = r.mesh.triangles.size();
  }
  state.counters["triangles"] = static_cast<double>(triangles);
}
BENCHMARK(BM_MarchingCubesWholeShell)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace jointsynth

BENCHMARK_MAIN();
