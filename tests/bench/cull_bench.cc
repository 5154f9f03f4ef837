// Broad-phase culling (bridge/collision/broad_phase.h) against the plain unculled, single-threaded narrow
// phase, side by side in the same run (docs/method.md#speed). Scenes:
//  - domes: two thick hemispherical shells (outer diameter 108 voxels, 6 voxels thick, h = 0.5 mm,
//    ~10⁵ voxels each) touching apex to apex, pressed 1 voxel: a small contact patch.
//  - cubes2: the thesis's two 2³ cubes (Table 2), t = 1.5; cube9_sphere7: a 9³ cube and a d = 7
//    sphere (Table 5), T = 7. These must not be slower with culling on (the self-bypass).
//  - sphereN: a sphere of diameter N resting on a (N + 8) × 8 × (N + 8) slab, culling forced on
//    (min_bricks_to_cull = 0): where the break-even between FCL's cost and the voxels it saves lies.
// Each "culled" timing includes BroadPhase::Update at a new pose every iteration (16 poses cycled).
// At exit a table prints culled/unculled time ratios.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bridge/collision/broad_phase.h"
#include "voxel/base/body.h"
#include "voxel/contact/contact_area.h"
#include "voxel/contact/overlap_volume.h"
#include "voxel/geometry/shapes.h"

namespace jointsynth {
namespace {

struct BenchScene {
  std::string name;
  VoxelBody fixed, moving;
  std::vector<Eigen::Isometry3d> X_WM;  // poses cycled through
  std::vector<Eigen::Isometry3d> X_FM;  // the same, in the fixed grid frame
};

VoxelGrid HalfShell(double d_out, double t, double h, const Eigen::Vector3d& centre_W_mm, bool upper) {
  const int n = static_cast<int>(std::ceil(d_out)) + 2;
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.translation() = centre_W_mm - Eigen::Vector3d::Constant((n - 1) / 2.0 * h);
  VoxelGrid grid(Eigen::Vector3i::Constant(n), h, X_WG);
  const double r_out = d_out / 2, r_in = r_out - t, c = (n - 1) / 2.0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d q(i - c, j - c, k - c);
        if (upper ? q.y() < 0 : q.y() > 0) continue;
        const double r = q.norm();
        if (r <= r_out && r > r_in) grid.Set({i, j, k}, true);
      }
  return grid;
}

VoxelBody Shape(const std::string& name, ShapeSpec::Kind kind, const Eigen::Vector3d& size_vox,
                double h, const Eigen::Vector3d& centre, std::optional<Eigen::Vector3i> lattice = {}) {
  ShapeSpec s;
  s.kind = kind;
  s.size_vox = size_vox;
  s.lattice = lattice;
  return VoxelBody(name, MakeShapeGrid(s, h, centre));
}

// 16 poses: small seeded rotations (≤ max_angle) about `pivot` and translations (≤ jitter per axis).
void AddPoses(BenchScene* s, const Eigen::Vector3d& pivot, double jitter_mm, double max_angle) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Isometry3d X_WF_inv = s->fixed.grid().X_WG().inverse(Eigen::Isometry);
  for (int i = 0; i < 16; ++i) {
    Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(max_angle * u(rng), axis.normalized()).toRotationMatrix();
    Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
    move.linear() = R;
    move.translation() = pivot - R * pivot + jitter_mm * Eigen::Vector3d(u(rng), u(rng), u(rng));
    s->X_WM.push_back(move * s->moving.grid().X_WG());
    s->X_FM.push_back(X_WF_inv * s->X_WM.back());
  }
}

const BenchScene& Domes() {
  static const BenchScene* scene = [] {
    const double h = 0.5, d = 108, t = 6;
    const double r_mm = d / 2 * h;
    auto* s = new BenchScene{"domes",
                             VoxelBody("dome", HalfShell(d, t, h, {0, 0, 0}, /*upper=*/true)),
                             VoxelBody("cap", HalfShell(d, t, h, {0, 2 * r_mm - h, 0}, false)),
                             {}, {}};
    AddPoses(s, {0, r_mm - 0.5 * h, 0}, 0.25, 0.03);
    return s;
  }();
  return *scene;
}

const BenchScene& Cubes2() {
  static const BenchScene* scene = [] {
    auto* s = new BenchScene{"cubes2", Shape("a", ShapeSpec::Kind::kBox, {2, 2, 2}, 1, {0, 0, 0}),
                             Shape("b", ShapeSpec::Kind::kBox, {2, 2, 2}, 1, {0, 1.5, 0}), {}, {}};
    AddPoses(s, {0, 1, 0}, 0.2, 0.2);
    return s;
  }();
  return *scene;
}

const BenchScene& Cube9Sphere7() {
  static const BenchScene* scene = [] {
    auto* s = new BenchScene{
        "cube9_sphere7", Shape("cube", ShapeSpec::Kind::kBox, {9, 9, 9}, 1, {0, 0, 0}),
        Shape("sphere", ShapeSpec::Kind::kSphere, {7, 7, 7}, 1, {0.5, 7, 0.5}, Eigen::Vector3i(8, 7, 8)),
        {}, {}};
    AddPoses(s, {0.5, 4.5, 0.5}, 0.2, 0.2);
    return s;
  }();
  return *scene;
}

const BenchScene& SphereOnSlab(int n) {
  static std::map<int, std::unique_ptr<BenchScene>> scenes;
  auto& slot = scenes[n];
  if (!slot) {
    const double h = 1;
    slot.reset(new BenchScene{
        "sphere" + std::to_string(n),
        Shape("slab", ShapeSpec::Kind::kBox, {n + 8.0, 8, n + 8.0}, h, {0, 0, 0}),
        // Resting on the slab with the lowest sphere centre 0.5 voxel into the slab's top layer.
        Shape("ball", ShapeSpec::Kind::kSphere, Eigen::Vector3d::Constant(n), h, {0, 3.5 + n / 2.0, 0}),
        {}, {}});
    AddPoses(slot.get(), {0, 4, 0}, 0.25, 0.1);
  }
  return *slot;
}

void SetCounters(benchmark::State& state, const BenchScene& s, BroadPhase* broad) {
  state.counters["moving_voxels"] = static_cast<double>(s.moving.voxel_count());
  state.counters["moving_bricks"] = static_cast<double>(s.moving.bricks().bricks().size());
  if (broad == nullptr) return;
  // Averages over the 16 poses, measured outside the timed loop.
  double kept = 0, pairs = 0;
  for (const Eigen::Isometry3d& X : s.X_WM) {
    const CullResult& r = broad->Update(X);
    kept += static_cast<double>(r.moving_voxels_kept);
    pairs += static_cast<double>(r.candidate_pairs);
  }
  const double n = static_cast<double>(s.X_WM.size());
  state.counters["culled_voxel_share"] = 1.0 - kept / n / static_cast<double>(s.moving.voxel_count());
  state.counters["candidate_pairs"] = pairs / n;
}

void OverlapUnculled(benchmark::State& state, const BenchScene* s) {
  size_t i = 0;
  for (int w = 0; w < 16; ++w)  // warm-up
    benchmark::DoNotOptimize(ComputeOverlapVolume(s->fixed, s->moving, s->X_FM[w % 16]));
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeOverlapVolume(s->fixed, s->moving, s->X_FM[i]).volume_mm3);
    i = (i + 1) % s->X_FM.size();
  }
  SetCounters(state, *s, nullptr);
}

void OverlapCulled(benchmark::State& state, const BenchScene* s, CullOptions options) {
  BroadPhase broad(s->fixed, s->moving, options);
  size_t i = 0;
  for (int w = 0; w < 16; ++w) {
    const CullResult& r = broad.Update(s->X_WM[w % 16]);
    benchmark::DoNotOptimize(
        ComputeOverlapVolume(s->fixed, s->moving, s->X_FM[w % 16], r.moving_brick_mask));
  }
  for (auto _ : state) {
    const CullResult& r = broad.Update(s->X_WM[i]);
    benchmark::DoNotOptimize(
        ComputeOverlapVolume(s->fixed, s->moving, s->X_FM[i], r.moving_brick_mask).volume_mm3);
    i = (i + 1) % s->X_FM.size();
  }
  SetCounters(state, *s, &broad);
}

void UpdateOnly(benchmark::State& state, const BenchScene* s, CullOptions options) {
  BroadPhase broad(s->fixed, s->moving, options);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(broad.Update(s->X_WM[i]).candidate_pairs);
    i = (i + 1) % s->X_WM.size();
  }
  SetCounters(state, *s, &broad);
}

void Construct(benchmark::State& state, const BenchScene* s) {
  for (auto _ : state) {
    BroadPhase broad(s->fixed, s->moving, CullOptions{});
    benchmark::DoNotOptimize(broad.moving_brick_count());
  }
}

// Contact area over the fixed body (the default, docs/method.md#contact-area): the moving body's bricks are masked.
struct ContactFixture {
  ContactSurface surface;
  ContactAreaScratch scratch;
};

void ContactUnculled(benchmark::State& state, const BenchScene* s) {
  ContactFixture f{ContactSurface::Build(s->fixed), {}};
  size_t i = 0;
  for (int w = 0; w < 16; ++w)
    benchmark::DoNotOptimize(ComputeContactArea(s->fixed, f.surface, s->moving, s->X_FM[w], f.scratch));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        ComputeContactArea(s->fixed, f.surface, s->moving, s->X_FM[i], f.scratch).area_mm2);
    i = (i + 1) % s->X_FM.size();
  }
  SetCounters(state, *s, nullptr);
}

void ContactCulled(benchmark::State& state, const BenchScene* s, CullOptions options) {
  ContactFixture f{ContactSurface::Build(s->fixed), {}};
  options.reach_vox = std::max(1.0, f.surface.options().field_vox);
  BroadPhase broad(s->fixed, s->moving, options);
  size_t i = 0;
  for (int w = 0; w < 16; ++w) {
    const CullResult& r = broad.Update(s->X_WM[w]);
    benchmark::DoNotOptimize(ComputeContactArea(s->fixed, f.surface, s->moving, s->X_FM[w], f.scratch,
                                                r.moving_brick_mask));
  }
  for (auto _ : state) {
    const CullResult& r = broad.Update(s->X_WM[i]);
    benchmark::DoNotOptimize(ComputeContactArea(s->fixed, f.surface, s->moving, s->X_FM[i], f.scratch,
                                                r.moving_brick_mask)
                                 .area_mm2);
    i = (i + 1) % s->X_FM.size();
  }
  SetCounters(state, *s, &broad);
}

// Both measures at one pose, as the contact search uses them: one Update serves both.
void BothUnculled(benchmark::State& state, const BenchScene* s) {
  ContactFixture f{ContactSurface::Build(s->fixed), {}};
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeOverlapVolume(s->fixed, s->moving, s->X_FM[i]).volume_mm3);
    benchmark::DoNotOptimize(
        ComputeContactArea(s->fixed, f.surface, s->moving, s->X_FM[i], f.scratch).area_mm2);
    i = (i + 1) % s->X_FM.size();
  }
  SetCounters(state, *s, nullptr);
}

void BothCulled(benchmark::State& state, const BenchScene* s, CullOptions options) {
  ContactFixture f{ContactSurface::Build(s->fixed), {}};
  options.reach_vox = std::max(1.0, f.surface.options().field_vox);
  BroadPhase broad(s->fixed, s->moving, options);
  size_t i = 0;
  for (auto _ : state) {
    const CullResult& r = broad.Update(s->X_WM[i]);
    benchmark::DoNotOptimize(
        ComputeOverlapVolume(s->fixed, s->moving, s->X_FM[i], r.moving_brick_mask).volume_mm3);
    benchmark::DoNotOptimize(ComputeContactArea(s->fixed, f.surface, s->moving, s->X_FM[i], f.scratch,
                                                r.moving_brick_mask)
                                 .area_mm2);
    i = (i + 1) % s->X_FM.size();
  }
  SetCounters(state, *s, &broad);
}

// Collects each run's time so that main can print culled/unculled ratios from the same run. The
// ratios use CPU time: every timed path is single-threaded, and on a shared, loaded machine wall time
// mostly measures the other processes.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration) ns[r.benchmark_name()] = r.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
};

void Register() {
  CullOptions defaults;  // self-bypass active
  CullOptions forced;
  forced.min_bricks_to_cull = 0;
  for (const BenchScene* s : {&Domes(), &Cubes2(), &Cube9Sphere7()}) {
    benchmark::RegisterBenchmark(("overlap/" + s->name + "/unculled").c_str(), OverlapUnculled, s);
    benchmark::RegisterBenchmark(("overlap/" + s->name + "/culled").c_str(), OverlapCulled, s, defaults);
    benchmark::RegisterBenchmark(("contact/" + s->name + "/unculled").c_str(), ContactUnculled, s);
    benchmark::RegisterBenchmark(("contact/" + s->name + "/culled").c_str(), ContactCulled, s, defaults);
    benchmark::RegisterBenchmark(("both/" + s->name + "/unculled").c_str(), BothUnculled, s);
    benchmark::RegisterBenchmark(("both/" + s->name + "/culled").c_str(), BothCulled, s, defaults);
  }
  benchmark::RegisterBenchmark("update/domes", UpdateOnly, &Domes(), defaults);
  benchmark::RegisterBenchmark("construct/domes", Construct, &Domes());
  for (int n : {6, 10, 14, 20, 28, 40}) {
    const BenchScene* s = &SphereOnSlab(n);
    benchmark::RegisterBenchmark(("overlap/" + s->name + "/unculled").c_str(), OverlapUnculled, s);
    benchmark::RegisterBenchmark(("overlap/" + s->name + "/culled").c_str(), OverlapCulled, s, forced);
    benchmark::RegisterBenchmark(("update/" + s->name).c_str(), UpdateOnly, s, forced);
  }
}

}  // namespace
}  // namespace jointsynth

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  jointsynth::Register();
  jointsynth::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\n%-28s %14s %14s %9s\n", "culled vs unculled (CPU)", "unculled (us)", "culled (us)",
              "speedup");
  for (const auto& [name, t] : reporter.ns) {
    const std::string suffix = "/unculled";
    if (name.size() < suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix))
      continue;
    const std::string base = name.substr(0, name.size() - suffix.size());
    const auto culled = reporter.ns.find(base + "/culled");
    if (culled == reporter.ns.end()) continue;
    std::printf("%-28s %14.3f %14.3f %8.2fx\n", base.c_str(), t / 1e3, culled->second / 1e3,
                t / culled->second);
  }
  benchmark::Shutdown();
  return 0;
}
