#include "voxel/geometry/marching_cubes.h"

#include <cmath>
#include <limits>
#include <unordered_map>

#include <Eigen/Geometry>

#include "voxel/base/demand.h"

namespace jointsynth {
namespace {

Eigen::Vector3d CornerOffset(int c) { return Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1); }

int EdgeOf(int c0, int c1) {
  for (int e = 0; e < 12; ++e)
    if ((kMcEdgeCorners[e][0] == c0 && kMcEdgeCorners[e][1] == c1) ||
        (kMcEdgeCorners[e][0] == c1 && kMcEdgeCorners[e][1] == c0))
      return e;
  JOINTSYNTH_DEMAND(false);
  return -1;
}

double TriangleArea(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

// Builds one case of the table. See the header for the rule; the comments here say why it works.
MarchingCubesCase BuildCase(int case_index) {
  MarchingCubesCase out;
  auto inside = [&](int c) { return ((case_index >> c) & 1) != 0; };
  Eigen::Vector3d mid[12];
  for (int e = 0; e < 12; ++e)
    mid[e] = 0.5 * (CornerOffset(kMcEdgeCorners[e][0]) + CornerOffset(kMcEdgeCorners[e][1]));

  int next[12], prev[12];
  for (int e = 0; e < 12; ++e) next[e] = prev[e] = -1;
  bool same_ambiguous_face[12][12] = {};

  // The surface S inside the cube and the inside faces bound the inside part of the cube. So S's
  // boundary, oriented counter-clockwise seen from outside the body, runs with the inside region on
  // its *right* when a face is seen from outside the cube: n_f · (d × (p_in − m)) < 0.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      int cyc[4];
      const int uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (int q = 0; q < 4; ++q) cyc[q] = (side << axis) | (uv[q][0] << u) | (uv[q][1] << v);
      int fe[4];  // fe[q] joins cyc[q] and cyc[q + 1]
      for (int q = 0; q < 4; ++q) fe[q] = EdgeOf(cyc[q], cyc[(q + 1) % 4]);
      int crossed[4], n_crossed = 0;
      for (int q = 0; q < 4; ++q)
        if (inside(cyc[q]) != inside(cyc[(q + 1) % 4])) crossed[n_crossed++] = fe[q];
      std::vector<std::array<int, 2>> segments;
      if (n_crossed == 2) {
        segments.push_back({crossed[0], crossed[1]});
      } else if (n_crossed == 4) {
        // Ambiguous face: cut off each inside corner on its own (its two face edges).
        for (int q = 0; q < 4; ++q)
          if (inside(cyc[q])) segments.push_back({fe[(q + 3) % 4], fe[q]});
        for (int a = 0; a < 4; ++a)
          for (int b = 0; b < 4; ++b) same_ambiguous_face[fe[a]][fe[b]] = true;
      }
      Eigen::Vector3d n_f = Eigen::Vector3d::Zero();
      n_f[axis] = side ? 1.0 : -1.0;
      for (std::array<int, 2> s : segments) {
        const int c_in = inside(kMcEdgeCorners[s[0]][0]) ? kMcEdgeCorners[s[0]][0] : kMcEdgeCorners[s[0]][1];
        const Eigen::Vector3d d = mid[s[1]] - mid[s[0]];
        if (n_f.dot(d.cross(CornerOffset(c_in) - mid[s[0]])) > 0) std::swap(s[0], s[1]);
        JOINTSYNTH_DEMAND(next[s[0]] == -1 && prev[s[1]] == -1);
        next[s[0]] = s[1];
        prev[s[1]] = s[0];
      }
    }

  bool visited[12] = {};
  for (int start = 0; start < 12; ++start) {
    if (next[start] == -1 || visited[start]) continue;
    std::vector<int> loop;
    for (int e = start; !visited[e]; e = next[e]) {
      JOINTSYNTH_DEMAND(next[e] != -1 && prev[e] != -1);
      visited[e] = true;
      loop.push_back(e);
    }
    JOINTSYNTH_DEMAND(loop.size() >= 3);
    // Least-area triangulation (at edge midpoints) of the loop, without a diagonal between two
    // edges of one ambiguous face: the neighbour across that face sees the same two edges and might
    // use the same diagonal, and the mesh edge would then belong to four triangles.
    const int m = static_cast<int>(loop.size());
    auto valid = [&](int i, int j) {
      return j == i + 1 || (i == 0 && j == m - 1) || !same_ambiguous_face[loop[i]][loop[j]];
    };
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::vector<double> best(m * m, kInf);
    std::vector<int> choice(m * m, -1);
    for (int i = 0; i + 1 < m; ++i) best[i * m + i + 1] = 0;
    for (int len = 2; len < m; ++len)
      for (int i = 0; i + len < m; ++i) {
        const int j = i + len;
        if (!valid(i, j)) continue;
        for (int k = i + 1; k < j; ++k) {
          const double cost = best[i * m + k] + best[k * m + j] +
                              TriangleArea(mid[loop[i]], mid[loop[k]], mid[loop[j]]);
          if (cost < best[i * m + j] - 1e-12) {
            best[i * m + j] = cost;
            choice[i * m + j] = k;
          }
        }
      }
    JOINTSYNTH_DEMAND(best[m - 1] < kInf);
    std::vector<std::array<int, 2>> stack = {{0, m - 1}};
    while (!stack.empty()) {
      const auto [i, j] = stack.back();
      stack.pop_back();
      if (j - i < 2) continue;
      const int k = choice[i * m + j];
      JOINTSYNTH_DEMAND(out.triangle_count < 12);
      out.triangles[out.triangle_count++] = {static_cast<int8_t>(loop[i]), static_cast<int8_t>(loop[k]),
                                             static_cast<int8_t>(loop[j])};
      stack.push_back({k, j});
      stack.push_back({i, k});
    }
  }
  return out;
}

struct Table {
  MarchingCubesCase cases[256];
  Table() {
    for (int c = 0; c < 256; ++c) cases[c] = BuildCase(c);
  }
};

const Table& GetTable() {
  static const Table table;
  return table;
}

template <class T>
MarchingCubesResult Run(const Eigen::Vector3i& dims, std::span<const T> values, double h, double iso) {
  JOINTSYNTH_DEMAND(dims.minCoeff() >= 1);
  JOINTSYNTH_DEMAND(static_cast<int64_t>(values.size()) ==
                    static_cast<int64_t>(dims.x()) * dims.y() * dims.z());
  JOINTSYNTH_DEMAND(h > 0);
  JOINTSYNTH_DEMAND(iso > 0);
  const Table& table = GetTable();
  const int nx = dims.x(), ny = dims.y(), nz = dims.z();
  auto value = [&](int i, int j, int k) -> double {
    if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) return 0.0;
    return static_cast<double>(values[i + static_cast<int64_t>(nx) * (j + static_cast<int64_t>(ny) * k)]);
  };
  // Lattice edge id: the padded linear index of its lower end, times 3, plus its axis.
  const int64_t px = nx + 2, py = ny + 2;
  auto padded = [&](int i, int j, int k) { return (i + 1) + px * ((j + 1) + py * (k + 1)); };

  MarchingCubesResult result;
  std::unordered_map<int64_t, int32_t> vertex_of_edge;
  for (int k = -1; k < nz; ++k)
    for (int j = -1; j < ny; ++j)
      for (int i = -1; i < nx; ++i) {
        double v[8];
        int case_index = 0;
        for (int c = 0; c < 8; ++c) {
          v[c] = value(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          if (v[c] >= iso) case_index |= 1 << c;
        }
        const MarchingCubesCase& mc = table.cases[case_index];
        if (mc.triangle_count == 0) continue;
        MarchingCubesCell cell;
        cell.cell_ijk = Eigen::Vector3i(i, j, k);
        cell.inside_corners = static_cast<uint8_t>(case_index);
        cell.first_triangle = static_cast<int32_t>(result.mesh.triangles.size());
        cell.triangle_count = mc.triangle_count;
        for (int t = 0; t < mc.triangle_count; ++t) {
          std::array<int32_t, 3> tri;
          for (int q = 0; q < 3; ++q) {
            const int e = mc.triangles[t][q];
            const int c0 = kMcEdgeCorners[e][0], c1 = kMcEdgeCorners[e][1];  // c0 is the lower end
            const int64_t id = 3 * padded(i + (c0 & 1), j + ((c0 >> 1) & 1), k + ((c0 >> 2) & 1)) + e / 4;
            auto [it, inserted] =
                vertex_of_edge.try_emplace(id, static_cast<int32_t>(result.mesh.vertices.size()));
            if (inserted) {
              const bool in0 = v[c0] >= iso;
              const int ci = in0 ? c0 : c1, co = in0 ? c1 : c0;
              const double s = (iso - v[ci]) / (v[co] - v[ci]);
              const Eigen::Vector3d p_in = Eigen::Vector3d(i, j, k) + CornerOffset(ci);
              const Eigen::Vector3d p_out = Eigen::Vector3d(i, j, k) + CornerOffset(co);
              result.mesh.vertices.push_back((p_in + s * (p_out - p_in)) * h);
            }
            tri[q] = it->second;
          }
          result.mesh.triangles.push_back(tri);
          const auto& P = result.mesh.vertices;
          cell.area_mm2 += TriangleArea(P[tri[0]], P[tri[1]], P[tri[2]]);
        }
        result.area_mm2 += cell.area_mm2;
        result.cells.push_back(cell);
      }
  return result;
}

}  // namespace

const MarchingCubesCase& MarchingCubesTableCase(int case_index) {
  JOINTSYNTH_DEMAND(case_index >= 0 && case_index < 256);
  return GetTable().cases[case_index];
}

MarchingCubesResult RunMarchingCubes(const Eigen::Vector3i& dims, std::span<const float> values,
                                     double spacing_mm, const MarchingCubesOptions& options) {
  return Run(dims, values, spacing_mm, options.iso);
}

MarchingCubesResult RunMarchingCubes(const Eigen::Vector3i& dims, std::span<const uint8_t> values,
                                     double spacing_mm, const MarchingCubesOptions& options) {
  return Run(dims, values, spacing_mm, options.iso);
}

MarchingCubesResult RunMarchingCubes(const VoxelGrid& grid, const MarchingCubesOptions& options) {
  return Run(grid.dims(), std::span<const uint8_t>(grid.occupancy()), grid.voxel_mm(), options.iso);
}

double BinaryCellArea_vox2(int case_index, double iso) {
  JOINTSYNTH_DEMAND(case_index >= 0 && case_index < 256);
  JOINTSYNTH_DEMAND(iso > 0 && iso <= 1);
  const MarchingCubesCase& mc = GetTable().cases[case_index];
  const double s = 1.0 - iso;  // (iso − 1)/(0 − 1), measured from the inside end
  double area = 0;
  for (int t = 0; t < mc.triangle_count; ++t) {
    Eigen::Vector3d p[3];
    for (int q = 0; q < 3; ++q) {
      const int e = mc.triangles[t][q];
      const int c0 = kMcEdgeCorners[e][0], c1 = kMcEdgeCorners[e][1];
      const bool in0 = ((case_index >> c0) & 1) != 0;
      const Eigen::Vector3d p_in = CornerOffset(in0 ? c0 : c1), p_out = CornerOffset(in0 ? c1 : c0);
      p[q] = p_in + s * (p_out - p_in);
    }
    area += TriangleArea(p[0], p[1], p[2]);
  }
  return area;
}

}  // namespace jointsynth
