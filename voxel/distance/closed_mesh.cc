#include "voxel/distance/closed_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "voxel/support/format.h"

namespace jointsynth {

namespace {

Error MeshError(std::string message) { return Error{"", 0, "mesh", std::move(message)}; }

std::string EdgeName(int32_t a, int32_t b) {
  return "edge (" + std::to_string(a) + ", " + std::to_string(b) + ")";
}

std::string Edges(int64_t n) { return std::to_string(n) + (n == 1 ? " edge" : " edges"); }

// Union–find over triangles, for the component count.
int32_t Find(std::vector<int32_t>& parent, int32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// At least one triangle, indices in range, finite coordinates, no repeated vertex in a triangle.
std::optional<Error> CheckIndices(const TriangleMesh& mesh) {
  const int64_t nv = static_cast<int64_t>(mesh.vertices.size());
  const int64_t nf = static_cast<int64_t>(mesh.triangles.size());
  if (nf == 0) return MeshError("has no triangles; a signed distance needs a closed surface");
  for (int64_t t = 0; t < nf; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int32_t i = mesh.triangles[t][k];
      if (i < 0 || i >= nv) {
        return MeshError("triangle " + std::to_string(t) + " has vertex index " + std::to_string(i) +
                         ", expected one in [0, " + std::to_string(nv) + ")");
      }
    }
  }
  for (int64_t i = 0; i < nv; ++i) {
    if (!mesh.vertices[i].allFinite()) return MeshError("vertex " + std::to_string(i) + " is not finite");
  }
  for (int64_t t = 0; t < nf; ++t) {
    const auto& f = mesh.triangles[t];
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) {
      return MeshError("triangle " + std::to_string(t) + " repeats a vertex (" + std::to_string(f[0]) + ", " +
                       std::to_string(f[1]) + ", " + std::to_string(f[2]) + ")");
    }
  }

  return std::nullopt;
}

// Every edge shared by exactly two triangles that run it in opposite directions; the edge count and
// the components (triangles connected through shared edges).
std::optional<Error> CheckEdges(const TriangleMesh& mesh, int64_t* edge_count, int64_t* component_count) {
  const int64_t nf = static_cast<int64_t>(mesh.triangles.size());
  // Directed edges a → b, grouped by the undirected pair.
  struct Use {
    int32_t lo, hi;
    int32_t triangle;
    bool forward;  // a == lo
  };
  std::vector<Use> uses;
  uses.reserve(3 * static_cast<size_t>(nf));
  for (int64_t t = 0; t < nf; ++t) {
    for (int e = 0; e < 3; ++e) {
      const int32_t a = mesh.triangles[t][e], b = mesh.triangles[t][(e + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), static_cast<int32_t>(t), a < b});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const Use& x, const Use& y) {
    if (x.lo != y.lo) return x.lo < y.lo;
    if (x.hi != y.hi) return x.hi < y.hi;
    return x.triangle < y.triangle;
  });
  int64_t edges = 0, open = 0, crowded = 0, misoriented = 0;
  std::string first_open, first_crowded, first_misoriented;
  std::vector<int32_t> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    ++edges;
    if (j - i == 1) {
      if (open++ == 0) first_open = EdgeName(uses[i].lo, uses[i].hi) + " of triangle " + std::to_string(uses[i].triangle);
    } else if (j - i > 2) {
      if (crowded++ == 0) {
        first_crowded = EdgeName(uses[i].lo, uses[i].hi) + ", shared by " + std::to_string(j - i) + " triangles";
      }
    } else if (uses[i].forward == uses[i + 1].forward) {
      if (misoriented++ == 0) {
        first_misoriented = "triangles " + std::to_string(uses[i].triangle) + " and " +
                            std::to_string(uses[i + 1].triangle) + " both run " +
                            EdgeName(uses[i].forward ? uses[i].lo : uses[i].hi,
                                     uses[i].forward ? uses[i].hi : uses[i].lo);
      }
    }
    for (size_t k = i + 1; k < j; ++k) {
      parent[Find(parent, uses[k].triangle)] = Find(parent, uses[i].triangle);
    }
    i = j;
  }
  if (open > 0) {
    return MeshError("is open: " + Edges(open) + (open == 1 ? " belongs" : " belong") + " to one triangle only (first: " +
                     first_open + "); a signed distance needs a closed surface");
  }
  if (crowded > 0) {
    return MeshError("is non-manifold: " + Edges(crowded) + (crowded == 1 ? " is" : " are") +
                     " shared by more than two triangles (first: " + first_crowded + ")");
  }
  if (misoriented > 0) {
    return MeshError("is inconsistently oriented: " + Edges(misoriented) + (misoriented == 1 ? " is" : " are") +
                     " run in the same direction by both its triangles (first: " +
                     first_misoriented + "); every triangle must be counter-clockwise seen from outside");
  }

  int64_t components = 0;
  for (int64_t t = 0; t < nf; ++t) components += Find(parent, static_cast<int32_t>(t)) == t ? 1 : 0;
  *edge_count = edges;
  *component_count = components;
  return std::nullopt;
}

// Every vertex's triangles form one fan. Pre: edge-manifold (CheckEdges).
std::optional<Error> CheckFans(const TriangleMesh& mesh, int64_t* used_vertices) {
  const int64_t nv = static_cast<int64_t>(mesh.vertices.size());
  // Vertex fans. On an edge-manifold mesh each triangle (v, a, b) around v links a to b, and every
  // link vertex is the start of exactly one link and the end of one: the links are cycles, and a
  // manifold vertex has exactly one.
  std::vector<int32_t> start(nv + 1, 0);
  for (const auto& f : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++start[f[k] + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::array<int32_t, 2>> link(start[nv]);
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (const auto& f : mesh.triangles) {
      for (int k = 0; k < 3; ++k) link[fill[f[k]]++] = {f[(k + 1) % 3], f[(k + 2) % 3]};
    }
  }
  int64_t used = 0;
  for (int64_t v = 0; v < nv; ++v) {
    const auto begin = link.begin() + start[v], end = link.begin() + start[v + 1];
    const int64_t count = end - begin;
    if (count == 0) continue;
    ++used;
    std::sort(begin, end);
    // Follow the cycle from the first link; a manifold fan visits every link.
    int64_t visited = 1;
    int32_t at = (*begin)[1];
    while (at != (*begin)[0] && visited <= count) {
      const auto next = std::lower_bound(begin, end, std::array<int32_t, 2>{at, std::numeric_limits<int32_t>::min()});
      if (next == end || (*next)[0] != at) break;  // cannot happen on an edge-manifold mesh
      at = (*next)[1];
      ++visited;
    }
    if (visited != count) {
      return MeshError("is non-manifold at vertex " + std::to_string(v) + ": its " + std::to_string(count) +
                       " triangles form more than one fan (surfaces touching at a point)");
    }
  }

  *used_vertices = used;
  return std::nullopt;
}

}  // namespace

Expected<ClosedMeshSummary> CheckClosedMesh(const TriangleMesh& mesh) {
  if (std::optional<Error> e = CheckIndices(mesh)) return *e;
  ClosedMeshSummary summary;
  if (std::optional<Error> e = CheckEdges(mesh, &summary.edges, &summary.components)) return *e;
  if (std::optional<Error> e = CheckFans(mesh, &summary.vertices)) return *e;
  // Enclosed volume, about the first vertex (keeps the terms small for meshes far from the origin).
  const Eigen::Vector3d o = mesh.vertices[mesh.triangles[0][0]];
  double six_volume = 0;
  int64_t zero_area = 0;
  for (const auto& f : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[f[0]] - o, b = mesh.vertices[f[1]] - o, c = mesh.vertices[f[2]] - o;
    six_volume += a.dot(b.cross(c));
    if ((b - a).cross(c - a).squaredNorm() == 0) ++zero_area;
  }
  const double volume = six_volume / 6;
  if (!(volume > 0)) {
    return MeshError("is inside out: its enclosed volume is " + FormatShort(volume) +
                     " mm^3; triangles must be counter-clockwise seen from outside (flip the file's winding)");
  }
  summary.triangles = static_cast<int64_t>(mesh.triangles.size());
  summary.zero_area_triangles = zero_area;
  summary.volume_mm3 = volume;
  return summary;
}

}  // namespace jointsynth
