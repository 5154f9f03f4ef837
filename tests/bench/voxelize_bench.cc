// Mesh voxelisation speed (voxel/mesh_voxelize.h) and mesh reading (voxel/mesh_io.h).
//  - BM_VoxelizeBumpySphere/threads: a fixed synthetic bone-sized closed mesh (icosphere level 6,
//    81,920 triangles, radius ≈ 25 mm with bumps) at 0.5 mm, 1 and 2 threads.
//  - BM_VoxelizeReal/threads and BM_ReadReal: the largest real bone (JMA Norm_03 calcaneus, 72,210
//    triangles) when $JOINTSYNTH_DATA is set; skipped otherwise.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "voxel/mesh_io.h"
#include "voxel/mesh_voxelize.h"

namespace jointsynth {

namespace {

TriangleMesh BumpySphere(int levels, double r) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int32_t, 3>> f = {
      {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int32_t> mid;
    auto midpoint = [&](int32_t a, int32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]) / 2);
      return mid[key] = static_cast<int32_t>(v.size() - 1);
    };
    std::vector<std::array<int32_t, 3>> next;
    for (const auto& tri : f) {
      const int32_t ab = midpoint(tri[0], tri[1]), bc = midpoint(tri[1], tri[2]),
                    ca = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], ab, ca});
      next.push_back({tri[1], bc, ab});
      next.push_back({tri[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }
  TriangleMesh mesh;
  for (const auto& p : v) {
    const Eigen::Vector3d n = p.normalized();
    const double bump = 1.0 + 0.15 * std::sin(5 * n.x()) * std::cos(4 * n.y()) + 0.1 * n.z();
    mesh.vertices.push_back(Eigen::Vector3d(1.0, 1.3, 0.8).cwiseProduct(n) * r * bump +
                            Eigen::Vector3d(12.3, -45.6, 78.9));
  }
  mesh.triangles = f;
  return mesh;
}

void BM_VoxelizeBumpySphere(benchmark::State& state) {
  static const TriangleMesh mesh = BumpySphere(6, 25.0);
  VoxelizeOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  int64_t voxels = 0;
  for (auto _ : state) {
    Expected<VoxelGrid> grid = VoxelizeMesh(mesh, 0.5, options);
    if (!grid.ok()) {
      state.SkipWithError(grid.error().ToString().c_str());
      return;
    }
    voxels = grid->CountOccupied();
    benchmark::DoNotOptimize(grid->occupancy().data());
  }
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
  state.counters["occupied"] = static_cast<double>(voxels);
}
BENCHMARK(BM_VoxelizeBumpySphere)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

std::filesystem::path RealFile() {
  const char* data = std::getenv("JOINTSYNTH_DATA");
  if (data == nullptr) return {};
  return std::filesystem::path(data) / "jma-subtalar-walk/Norm_03/Norm_03_Calcaneus_Right.stl";
}

void BM_ReadReal(benchmark::State& state) {
  const std::filesystem::path file = RealFile();
  if (file.empty()) {
    state.SkipWithError("JOINTSYNTH_DATA is not set");
    return;
  }
  for (auto _ : state) {
    Expected<TriangleMesh> mesh = ReadMesh(file);
    if (!mesh.ok()) {
      state.SkipWithError(mesh.error().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(mesh->vertices.data());
  }
}

void BM_VoxelizeReal(benchmark::State& state) {
  const std::filesystem::path file = RealFile();
  if (file.empty()) {
    state.SkipWithError("JOINTSYNTH_DATA is not set");
    return;
  }
  const Expected<TriangleMesh> mesh = ReadMesh(file);
  if (!mesh.ok()) {
    state.SkipWithError(mesh.error().ToString().c_str());
    return;
  }
  VoxelizeOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    Expected<VoxelGrid> grid = VoxelizeMesh(*mesh, 0.5, options);
    benchmark::DoNotOptimize(grid.ok());
  }
  state.counters["triangles"] = static_cast<double>(mesh->triangles.size());
}

}  // namespace jointsynth

// The real-mesh benchmarks are registered only when the data is there, so that the ctest smoke run
// stays clean without it.
int main(int argc, char** argv) {
  if (!jointsynth::RealFile().empty()) {
    benchmark::RegisterBenchmark("BM_ReadReal", jointsynth::BM_ReadReal)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("BM_VoxelizeReal", jointsynth::BM_VoxelizeReal)
        ->Arg(1)
        ->Arg(2)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
