#include "voxel/geometry/mesh_clean.h"

#include <algorithm>
#include <map>

#include <Eigen/Geometry>

#include "voxel/base/demand.h"

namespace jointsynth {

std::vector<float> CleanedMesh::MapScalar(std::span<const float> per_input_vertex) const {
  JOINTSYNTH_DEMAND(per_input_vertex.size() == new_index.size());
  std::vector<float> out(mesh.vertices.size(), 0.0f);
  std::vector<bool> set(mesh.vertices.size(), false);
  for (size_t i = 0; i < new_index.size(); ++i) {
    const int32_t j = new_index[i];
    if (j < 0) continue;
    out[j] = set[j] ? std::max(out[j], per_input_vertex[i]) : per_input_vertex[i];
    set[j] = true;
  }
  return out;
}

std::vector<float> CleanedMesh::MapTriangleScalar(std::span<const float> per_input_triangle) const {
  JOINTSYNTH_DEMAND(per_input_triangle.size() == new_triangle.size());
  std::vector<float> out(mesh.triangles.size(), 0.0f);
  for (size_t t = 0; t < new_triangle.size(); ++t)
    if (new_triangle[t] >= 0) out[new_triangle[t]] = per_input_triangle[t];
  return out;
}

CleanedMesh CleanMesh(const TriangleMesh& mesh) {
  const size_t nv = mesh.vertices.size();
  CleanedMesh out;
  // 1. Weld: the first vertex at each position represents it (exact comparison of coordinates).
  const auto less = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::map<Eigen::Vector3d, int32_t, decltype(less)> first(less);
  std::vector<int32_t> rep(nv);
  for (size_t i = 0; i < nv; ++i) {
    const auto [it, inserted] = first.emplace(mesh.vertices[i], static_cast<int32_t>(i));
    rep[i] = it->second;
    out.welded_vertices += !inserted;
  }
  // 2. Keep the non-degenerate triangles (on representatives).
  std::vector<std::array<int32_t, 3>> kept;
  kept.reserve(mesh.triangles.size());
  out.new_triangle.assign(mesh.triangles.size(), -1);
  for (size_t ti = 0; ti < mesh.triangles.size(); ++ti) {
    const std::array<int32_t, 3>& t = mesh.triangles[ti];
    for (int32_t v : t) JOINTSYNTH_DEMAND(v >= 0 && static_cast<size_t>(v) < nv);
    const std::array<int32_t, 3> r = {rep[t[0]], rep[t[1]], rep[t[2]]};
    const Eigen::Vector3d &a = mesh.vertices[r[0]], &b = mesh.vertices[r[1]], &c = mesh.vertices[r[2]];
    const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    const bool degenerate = r[0] == r[1] || r[1] == r[2] || r[2] == r[0] ||
                            (b - a).cross(c - a).norm() <= 1e-12 * longest2;
    if (degenerate) {
      ++out.dropped_triangles;
      continue;
    }
    out.new_triangle[ti] = static_cast<int32_t>(kept.size());
    kept.push_back(r);
  }
  // 3. Number the used representatives in first-use order.
  std::vector<int32_t> index_of(nv, -1);
  for (auto& t : kept)
    for (int32_t& v : t) {
      if (index_of[v] < 0) {
        index_of[v] = static_cast<int32_t>(out.mesh.vertices.size());
        out.mesh.vertices.push_back(mesh.vertices[v]);
      }
      v = index_of[v];
    }
  out.mesh.triangles = std::move(kept);
  out.new_index.resize(nv);
  for (size_t i = 0; i < nv; ++i) out.new_index[i] = index_of[rep[i]];
  if (mesh.vertex_scalar.size() == nv) out.mesh.vertex_scalar = out.MapScalar(mesh.vertex_scalar);
  return out;
}

}  // namespace jointsynth
