// The fixed body's signed distance field (voxel/distance/signed_distance_field.h): build and query.
//  - BM_BuildBumpy/threads: a fixed synthetic closed mesh (icosphere level 5, 20,480 triangles,
//    radius ≈ 15 mm with bumps: a third of a calcaneus's area) at the default options (0.5 mm,
//    band −2 .. 3 mm), 1 and 2 threads.
//  - BM_QueryBumpy_{Value,Gradient,Hessian}: Distance_mm, Evaluate(p, false) and Evaluate(p, true)
//    at 4096 fixed points of the band, cycled (time per query).
//  - BM_BuildReal/threads, BM_QueryReal_{Gradient,Hessian} and BM_ExactReal: the same on the JMA
//    Norm_01 calcaneus (58,334 triangles) when $JOINTSYNTH_DATA is set, and the exact BVH distance
//    at the same points for comparison; BM_QueryReal_GradientCoherent at points taken in the mesh's
//    triangle order (as surface samples come) rather than at random; skipped otherwise.
// Counters: the field's memory (MB), kept bricks and exact nodes computed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "tests/voxel/geometry/mesh_fixtures.h"
#include "voxel/distance/signed_distance_field.h"
#include "voxel/distance/triangle_bvh.h"
#include "voxel/geometry/mesh_io.h"

namespace jointsynth {

namespace {

TriangleMesh BumpySphere(int levels, double r) {
  mesh_test::SubdividedIcosahedron ico = mesh_test::SubdivideIcosahedron(levels);
  TriangleMesh mesh;
  for (const auto& p : ico.vertices) {
    const Eigen::Vector3d n = p.normalized();
    const double bump = 1.0 + 0.15 * std::sin(5 * n.x()) * std::cos(4 * n.y()) + 0.1 * n.z();
    mesh.vertices.push_back(Eigen::Vector3d(1.0, 1.3, 0.8).cwiseProduct(n) * r * bump +
                            Eigen::Vector3d(12.3, -45.6, 78.9));
  }
  mesh.triangles = ico.triangles;
  return mesh;
}

const TriangleMesh& Bumpy() {
  static const TriangleMesh mesh = BumpySphere(5, 15.0);
  return mesh;
}

// 4096 points of the band: on random triangles (by area), moved along the normal by −2 .. 3 mm.
std::vector<Eigen::Vector3d> BandPoints(const TriangleMesh& mesh) {
  std::vector<double> area;
  for (const auto& t : mesh.triangles) {
    area.push_back((mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm());
  }
  std::mt19937_64 rng(7);
  std::discrete_distribution<size_t> pick(area.begin(), area.end());
  std::uniform_real_distribution<double> u(0.0, 1.0), offset(-2.0, 3.0);
  std::vector<Eigen::Vector3d> points;
  while (points.size() < 4096) {
    const auto& t = mesh.triangles[pick(rng)];
    const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    double x = u(rng), y = u(rng);
    if (x + y > 1) {
      x = 1 - x;
      y = 1 - y;
    }
    points.push_back(a + x * (b - a) + y * (c - a) + offset(rng) * (b - a).cross(c - a).normalized());
  }
  return points;
}

// The field each query benchmark reads: the last one a build benchmark made (the builds run first,
// so that the smoke run builds each field no more often than it must), or built here.
SignedDistanceField& Cached(std::optional<SignedDistanceField>& cache, const TriangleMesh& mesh) {
  if (!cache) cache = std::move(SignedDistanceField::FromMesh(mesh, SignedDistanceFieldOptions{}, 2)).value();
  return *cache;
}

// 4096 points at the centroids of consecutive triangles (the file's order, as a body's surface samples
// come), moved along the normal by −2 .. 3 mm: coherent in memory, unlike BandPoints.
std::vector<Eigen::Vector3d> CoherentPoints(const TriangleMesh& mesh) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> offset(-2.0, 3.0);
  std::vector<Eigen::Vector3d> points;
  for (size_t i = 0; points.size() < 4096; ++i) {
    const auto& t = mesh.triangles[(i * 3) % mesh.triangles.size()];
    const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    points.push_back((a + b + c) / 3 + offset(rng) * (b - a).cross(c - a).normalized());
  }
  return points;
}

void Build(benchmark::State& state, const TriangleMesh& mesh, std::optional<SignedDistanceField>& cache) {
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    Expected<SignedDistanceField> field = SignedDistanceField::FromMesh(mesh, SignedDistanceFieldOptions{}, threads);
    if (!field.ok()) {
      state.SkipWithError(field.error().ToString().c_str());
      return;
    }
    state.counters["MB"] = static_cast<double>(field->MemoryBytes()) / 1e6;
    state.counters["bricks"] = static_cast<double>(field->stats().bricks_kept);
    state.counters["nodes"] = static_cast<double>(field->stats().nodes_computed);
    benchmark::DoNotOptimize(field->MemoryBytes());
    state.PauseTiming();
    cache = std::move(field).value();
    state.ResumeTiming();
  }
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
}

enum class Query { kValue, kGradient, kHessian };

void QueryLoop(benchmark::State& state, const SignedDistanceField& field, const std::vector<Eigen::Vector3d>& points,
               Query query) {
  size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& p = points[i++ & (points.size() - 1)];
    if (query == Query::kValue) {
      benchmark::DoNotOptimize(field.Distance_mm(p));
    } else {
      const DistanceSample s = field.Evaluate(p, query == Query::kHessian);
      benchmark::DoNotOptimize(s.distance_mm);
      benchmark::DoNotOptimize(s.gradient_F.data());
      benchmark::DoNotOptimize(s.hessian_F.data());
    }
  }
}

std::optional<SignedDistanceField> bumpy_field;
const SignedDistanceField& BumpyField() { return Cached(bumpy_field, Bumpy()); }

void BM_BuildBumpy(benchmark::State& state) { Build(state, Bumpy(), bumpy_field); }
BENCHMARK(BM_BuildBumpy)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_QueryBumpy_Value(benchmark::State& state) {
  static const std::vector<Eigen::Vector3d> points = BandPoints(Bumpy());
  QueryLoop(state, BumpyField(), points, Query::kValue);
}
void BM_QueryBumpy_Gradient(benchmark::State& state) {
  static const std::vector<Eigen::Vector3d> points = BandPoints(Bumpy());
  QueryLoop(state, BumpyField(), points, Query::kGradient);
}
void BM_QueryBumpy_Hessian(benchmark::State& state) {
  static const std::vector<Eigen::Vector3d> points = BandPoints(Bumpy());
  QueryLoop(state, BumpyField(), points, Query::kHessian);
}
BENCHMARK(BM_QueryBumpy_Value);
BENCHMARK(BM_QueryBumpy_Gradient);
BENCHMARK(BM_QueryBumpy_Hessian);

}  // namespace

std::filesystem::path RealFile() {
  const char* data = std::getenv("JOINTSYNTH_DATA");
  if (data == nullptr || *data == '\0') return {};
  return std::filesystem::path(data) / "jma-subtalar-walk/Norm_01/Norm_01_Calcaneus_Right.stl";
}

const TriangleMesh& RealMesh() {
  static const TriangleMesh mesh = [] {
    Expected<TriangleMesh> m = ReadMesh(RealFile());
    return m.ok() ? std::move(m).value() : TriangleMesh{};
  }();
  return mesh;
}

std::optional<SignedDistanceField> real_field;
void BM_BuildReal(benchmark::State& state) { Build(state, RealMesh(), real_field); }
const SignedDistanceField& RealField() { return Cached(real_field, RealMesh()); }

void BM_QueryReal_Gradient(benchmark::State& state) {
  static const std::vector<Eigen::Vector3d> points = BandPoints(RealMesh());
  QueryLoop(state, RealField(), points, Query::kGradient);
}
void BM_QueryReal_GradientCoherent(benchmark::State& state) {
  static const std::vector<Eigen::Vector3d> points = CoherentPoints(RealMesh());
  QueryLoop(state, RealField(), points, Query::kGradient);
}
void BM_QueryReal_Hessian(benchmark::State& state) {
  static const std::vector<Eigen::Vector3d> points = BandPoints(RealMesh());
  QueryLoop(state, RealField(), points, Query::kHessian);
}
void BM_ExactReal(benchmark::State& state) {
  static const std::vector<Eigen::Vector3d> points = BandPoints(RealMesh());
  static const TriangleBvh bvh(RealMesh());
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(bvh.SignedDistance_mm(points[i++ & (points.size() - 1)]));
}

}  // namespace jointsynth

// The real-bone benchmarks are registered only when the data is there, so that the ctest smoke run
// stays clean without it.
int main(int argc, char** argv) {
  if (!jointsynth::RealFile().empty()) {
    if (!jointsynth::ReadMesh(jointsynth::RealFile()).ok()) return 1;
    benchmark::RegisterBenchmark("BM_BuildReal", jointsynth::BM_BuildReal)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("BM_QueryReal_Gradient", jointsynth::BM_QueryReal_Gradient);
    benchmark::RegisterBenchmark("BM_QueryReal_GradientCoherent", jointsynth::BM_QueryReal_GradientCoherent);
    benchmark::RegisterBenchmark("BM_QueryReal_Hessian", jointsynth::BM_QueryReal_Hessian);
    benchmark::RegisterBenchmark("BM_ExactReal", jointsynth::BM_ExactReal);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
