// Mesh voxelisation speed (voxel/geometry/mesh_voxelize.h) and mesh reading (voxel/geometry/mesh_io.h).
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

#include "voxel/geometry/mesh_io.h"
#include "voxel/geometry/mesh_voxelize.h"
#include "tests/voxel/geometry/mesh_fixtures.h"

namespace jointsynth {

namespace {

TriangleMesh BumpySphere(int levels, double r) {
  mesh_test::SubdividedIcosahedron ico = mesh_test::SubdivideIcosahedron(levels);
  std::vector<Eigen::Vector3d>& v = ico.vertices;
  std::vector<std::array<int32_t, 3>>& f = ico.triangles;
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
