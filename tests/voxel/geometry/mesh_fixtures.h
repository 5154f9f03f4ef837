#pragma once
// Synthetic closed meshes shared by the mesh tests and benchmarks (tests/voxel/geometry/mesh_io_test.cc,
// tests/voxel/geometry/mesh_voxelize_test.cc, tests/bench/voxelize_bench.cc). Built here, independently of
// the code under test.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace jointsynth::mesh_test {

// The icosahedron subdivided `levels` times (each triangle split into four at its edge midpoints):
// 12 + 30·(4^levels − 1) vertices, 20·4^levels outward (counter-clockwise) triangles. Vertices are
// NOT projected onto a sphere; callers normalise and scale them. Original vertices have norm
// sqrt(1 + φ²), φ the golden ratio.
struct SubdividedIcosahedron {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int32_t, 3>> triangles;
};

inline SubdividedIcosahedron SubdivideIcosahedron(int levels) {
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
  return {std::move(v), std::move(f)};
}

}  // namespace jointsynth::mesh_test
