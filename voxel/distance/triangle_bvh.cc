#include "voxel/distance/triangle_bvh.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include <Eigen/Geometry>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "voxel/base/demand.h"

namespace jointsynth {

namespace {

struct OnTriangle {
  Eigen::Vector3d point;
  TriangleFeature feature;
  int local = 0;  // edge 0..2 or corner 0..2; unused for the face
};

// The closest point of segment [a, b] to p, as the parameter t ∈ [0, 1] along it.
double SegmentParameter(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  if (l2 <= 0) return 0;
  return std::clamp((p - a).dot(ab) / l2, 0.0, 1.0);
}

// Ericson's region test: the closest point of triangle abc to p, and the feature holding it. The
// tests run in his order (corner a, corner b, edge ab, corner c, edge ca, edge bc, face); each
// compares dot products, so the region boundaries are consistent between neighbouring regions.
OnTriangle ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, TriangleFeature::kVertex, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, TriangleFeature::kVertex, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {a + (d1 / (d1 - d3)) * ab, TriangleFeature::kEdge, 0};
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, TriangleFeature::kVertex, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {a + (d2 / (d2 - d6)) * ac, TriangleFeature::kEdge, 2};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), TriangleFeature::kEdge, 1};
  }
  const double sum = va + vb + vc;  // = |ab × ac|², 0 only for collinear corners
  if (!(sum > 0)) {
    // A zero-area triangle is its longest edge: the nearest of the three segments.
    const std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, 3> edges = {{{a, b}, {b, c}, {c, a}}};
    OnTriangle best{a, TriangleFeature::kVertex, 0};
    double best_d2 = (p - a).squaredNorm();
    for (int e = 0; e < 3; ++e) {
      const double t = SegmentParameter(p, edges[e].first, edges[e].second);
      const Eigen::Vector3d q = edges[e].first + t * (edges[e].second - edges[e].first);
      const double d2q = (p - q).squaredNorm();
      if (d2q < best_d2) {
        best_d2 = d2q;
        if (t <= 0) best = {q, TriangleFeature::kVertex, e};
        else if (t >= 1) best = {q, TriangleFeature::kVertex, (e + 1) % 3};
        else best = {q, TriangleFeature::kEdge, e};
      }
    }
    return best;
  }
  const double v = vb / sum, w = vc / sum;
  return {a + ab * v + ac * w, TriangleFeature::kFace, 0};
}

// A float at or below (RoundDown) / at or above (RoundUp) x, so that a float box contains the double one.
float RoundDown(double x) {
  float f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float RoundUp(double x) {
  float f = static_cast<float>(x);
  return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}
// The angle of the triangle at corner `at` between the edges to u and v (0 for a zero-length edge).
double CornerAngle(const Eigen::Vector3d& at, const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  const Eigen::Vector3d e1 = u - at, e2 = v - at;
  const double s = e1.cross(e2).norm(), c = e1.dot(e2);
  if (s == 0 && c == 0) return 0;
  return std::atan2(s, c);
}

// The angle-weighted pseudo-normals' parts, in mesh order: each triangle's unit normal (zero for a
// zero-area one), each vertex's Σ αᵢ nᵢ, and per triangle each edge's sum of the normals of the
// triangles that share it (two on a closed manifold; edges grouped by their sorted vertex pair).
struct PseudoNormals {
  std::vector<Eigen::Vector3d> face, vertex;
  std::vector<std::array<Eigen::Vector3d, 3>> edge;
};

PseudoNormals ComputePseudoNormals(const TriangleMesh& mesh) {
  const int32_t n = static_cast<int32_t>(mesh.triangles.size());
  const std::vector<Eigen::Vector3d>& v = mesh.vertices;
  PseudoNormals out;
  out.face.resize(n);
  out.vertex.assign(v.size(), Eigen::Vector3d::Zero());
  for (int32_t t = 0; t < n; ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d& a = v[tri[0]];
    const Eigen::Vector3d& b = v[tri[1]];
    const Eigen::Vector3d& c = v[tri[2]];
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double len = cross.norm();
    out.face[t] = len > 0 ? Eigen::Vector3d(cross / len) : Eigen::Vector3d::Zero();
    out.vertex[tri[0]] += CornerAngle(a, b, c) * out.face[t];
    out.vertex[tri[1]] += CornerAngle(b, c, a) * out.face[t];
    out.vertex[tri[2]] += CornerAngle(c, a, b) * out.face[t];
  }
  struct EdgeUse {
    uint64_t key;
    int32_t triangle;
    int32_t local;
  };
  std::vector<EdgeUse> uses;
  uses.reserve(3 * static_cast<size_t>(n));
  for (int32_t t = 0; t < n; ++t) {
    for (int e = 0; e < 3; ++e) {
      const auto [lo, hi] = std::minmax(mesh.triangles[t][e], mesh.triangles[t][(e + 1) % 3]);
      uses.push_back({(static_cast<uint64_t>(static_cast<uint32_t>(lo)) << 32) | static_cast<uint32_t>(hi), t, e});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.key != y.key ? x.key < y.key : (x.triangle != y.triangle ? x.triangle < y.triangle : x.local < y.local);
  });
  out.edge.resize(n);
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (; j < uses.size() && uses[j].key == uses[i].key; ++j) sum += out.face[uses[j].triangle];
    for (size_t k = i; k < j; ++k) out.edge[uses[k].triangle][uses[k].local] = sum;
    i = j;
  }
  return out;
}

}  // namespace

struct TriangleBvh::Binary {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  int32_t first = 0;  // leaf: tree-order triangles [first, first + count); inner: children first, first + 1
  int32_t count = 0;  // > 0 for a leaf
};

// The binary tree: top-down median splits of the centroids along the longest axis of their bounds
// (ties by triangle index, so the tree depends on the mesh alone), leaves of at most kLeafSize
// triangles. `order` receives the tree order (mesh triangle indices). A binned surface-area-heuristic
// build was measured too: 5% fewer instructions per query on the calcaneus field's build, for five
// times the build's instructions.
std::vector<TriangleBvh::Binary> TriangleBvh::BuildBinaryTree(const TriangleMesh& mesh, std::vector<int32_t>* order) {
  constexpr int leaf_size = kLeafSize;
  const int32_t n = static_cast<int32_t>(mesh.triangles.size());
  const std::vector<Eigen::Vector3d>& v = mesh.vertices;
  std::vector<Eigen::Vector3d> centroid(n);
  for (int32_t t = 0; t < n; ++t) {
    const auto& tri = mesh.triangles[t];
    centroid[t] = (v[tri[0]] + v[tri[1]] + v[tri[2]]) / 3.0;
  }
  order->resize(n);
  std::iota(order->begin(), order->end(), 0);
  std::vector<Binary> binary;
  binary.reserve(2 * static_cast<size_t>(n / leaf_size + 1));
  binary.push_back({});
  struct Task {
    int32_t node, first, count;
  };
  std::vector<Task> tasks = {{0, 0, n}};
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    Eigen::Vector3d clo = lo, chi = hi;
    for (int32_t i = task.first; i < task.first + task.count; ++i) {
      const auto& tri = mesh.triangles[(*order)[i]];
      for (int k = 0; k < 3; ++k) {
        lo = lo.cwiseMin(v[tri[k]]);
        hi = hi.cwiseMax(v[tri[k]]);
      }
      clo = clo.cwiseMin(centroid[(*order)[i]]);
      chi = chi.cwiseMax(centroid[(*order)[i]]);
    }
    binary[task.node].lo = lo;
    binary[task.node].hi = hi;
    if (task.count <= leaf_size) {
      binary[task.node].first = task.first;
      binary[task.node].count = task.count;
      continue;
    }
    int axis = 0;
    (chi - clo).maxCoeff(&axis);
    const int32_t half = task.count / 2;
    auto begin = order->begin() + task.first;
    std::nth_element(begin, begin + half, begin + task.count, [&](int32_t x, int32_t y) {
      const double cx = centroid[x][axis], cy = centroid[y][axis];
      return cx != cy ? cx < cy : x < y;
    });
    const int32_t left = static_cast<int32_t>(binary.size());
    binary.push_back({});
    binary.push_back({});
    binary[task.node].first = left;
    binary[task.node].count = 0;
    tasks.push_back({left + 1, task.first + half, task.count - half});
    tasks.push_back({left, task.first, half});
  }
  return binary;
}

// The children of binary node b for one 4-wide node: its two, each inner one replaced by its own two
// while there is room (the one with the larger box first); a leaf root is its own only child.
std::vector<int32_t> TriangleBvh::FourChildren(const std::vector<Binary>& binary, int32_t b) {
  if (binary[b].count > 0) return {b};
  auto area = [&binary](int32_t i) {
    const Eigen::Vector3d e = binary[i].hi - binary[i].lo;
    return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
  };
  std::vector<int32_t> kids = {binary[b].first, binary[b].first + 1};
  while (kids.size() < 4) {
    int widest = -1;
    for (int c = 0; c < static_cast<int>(kids.size()); ++c) {
      if (binary[kids[c]].count == 0 && (widest < 0 || area(kids[c]) > area(kids[widest]))) widest = c;
    }
    if (widest < 0) break;
    const int32_t inner = kids[widest];
    kids[widest] = binary[inner].first;
    kids.insert(kids.begin() + widest + 1, binary[inner].first + 1);
  }
  return kids;
}

TriangleBvh::TriangleBvh(const TriangleMesh& mesh) {
  const int32_t n = static_cast<int32_t>(mesh.triangles.size());
  if (n == 0) return;
  const PseudoNormals normals = ComputePseudoNormals(mesh);
  std::vector<int32_t> order;
  Collapse(BuildBinaryTree(mesh, &order));
  corners_.resize(n);
  normals_.resize(n);
  slot_of_mesh_triangle_.resize(n);
  for (int32_t slot = 0; slot < n; ++slot) {
    const int32_t t = order[slot];
    const auto& tri = mesh.triangles[t];
    Corners& co = corners_[slot];
    co.a = mesh.vertices[tri[0]];
    co.b = mesh.vertices[tri[1]];
    co.c = mesh.vertices[tri[2]];
    co.unit_normal = normals.face[t];
    Normals& nm = normals_[slot];
    nm.face = normals.face[t];
    nm.edge = normals.edge[t];
    for (int k = 0; k < 3; ++k) nm.vertex[k] = normals.vertex[tri[k]];
    nm.mesh_vertex = tri;
    nm.mesh_triangle = t;
    slot_of_mesh_triangle_[t] = slot;
  }
}

// The 4-wide tree from the binary one, its boxes relative to the mesh box's centre (small floats).
void TriangleBvh::Collapse(const std::vector<Binary>& binary) {
  origin_ = 0.5 * (binary[0].lo + binary[0].hi);
  box_extent_ = std::max((binary[0].hi - origin_).cwiseAbs().maxCoeff(), (binary[0].lo - origin_).cwiseAbs().maxCoeff());
  struct Job {
    int32_t binary, node;
  };
  std::vector<Job> pending = {{0, 0}};
  nodes_.push_back({});
  while (!pending.empty()) {
    const Job job = pending.back();
    pending.pop_back();
    const std::vector<int32_t> kids = FourChildren(binary, job.binary);
    Node node;
    for (int c = 0; c < 4; ++c) {
      if (c >= static_cast<int>(kids.size())) {
        for (int k = 0; k < 3; ++k) {
          node.lo[k][c] = std::numeric_limits<float>::infinity();
          node.hi[k][c] = -std::numeric_limits<float>::infinity();
        }
        node.child[c] = -1;
        node.count[c] = 0;
        continue;
      }
      const Binary& b = binary[kids[c]];
      for (int k = 0; k < 3; ++k) {
        node.lo[k][c] = RoundDown(b.lo[k] - origin_[k]);
        node.hi[k][c] = RoundUp(b.hi[k] - origin_[k]);
      }
      node.child[c] = b.count > 0 ? b.first : static_cast<int32_t>(nodes_.size());
      node.count[c] = b.count;
      if (b.count == 0) {
        nodes_.push_back({});
        pending.push_back({kids[c], node.child[c]});
      }
    }
    nodes_[job.node] = node;
  }
}

void TriangleBvh::Descend(const Eigen::Vector3d& p, Best& best) const {
  if (nodes_.empty()) return;
  // The four box distances of a node in float, relative to origin_. A float box distance may
  // exceed the exact one by the rounding of p and of the differences, each within 2^-24 of the
  // magnitudes involved; the margin (2^-21 of them) is subtracted first, and a distance² is
  // compared after shrinking it by 2^-20, so that no box nearer than the best is pruned.
  const Eigen::Vector3d rel = p - origin_;
  if (!(rel.cwiseAbs().maxCoeff() < 1e30)) return;  // also NaN: nothing found
  const float pf[3] = {static_cast<float>(rel.x()), static_cast<float>(rel.y()), static_cast<float>(rel.z())};
  const float margin = static_cast<float>(std::ldexp(rel.cwiseAbs().maxCoeff() + box_extent_, -21));
  constexpr double kShrink = 1.0 - 0x1p-20;
  auto box_distances = [&](const Node& node, float* d2f) {
#if defined(__SSE2__)
    __m128 sum = _mm_setzero_ps();
    for (int k = 0; k < 3; ++k) {
      const __m128 pk = _mm_set1_ps(pf[k]);
      const __m128 out = _mm_max_ps(_mm_sub_ps(_mm_loadu_ps(node.lo[k]), pk), _mm_sub_ps(pk, _mm_loadu_ps(node.hi[k])));
      const __m128 ek = _mm_max_ps(_mm_sub_ps(out, _mm_set1_ps(margin)), _mm_setzero_ps());
      sum = _mm_add_ps(sum, _mm_mul_ps(ek, ek));
    }
    _mm_storeu_ps(d2f, sum);
#else
    for (int c = 0; c < 4; ++c) d2f[c] = 0;
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 4; ++c) {
        const float a = node.lo[k][c] - pf[k], b = pf[k] - node.hi[k][c];
        const float out = (a > b ? a : b) - margin;
        const float ek = out > 0.0f ? out : 0.0f;
        d2f[c] += ek * ek;
      }
    }
#endif
  };
  auto test_leaf = [&](int32_t first, int32_t count) {
    for (int32_t s = first; s < first + count; ++s) {
      const Corners& t = corners_[s];
      // A cheap lower bound first: the distance to the triangle's plane.
      const double plane = t.unit_normal.dot(p - t.a);
      if (!(plane * plane < best.distance2)) continue;
      const double d2 = (p - ClosestOnTriangle(p, t.a, t.b, t.c).point).squaredNorm();
      if (d2 < best.distance2) best = {d2, s};
    }
  };
  float d2f[4];
  if (best.slot < 0) {
    // No bound yet: one dive to the nearest leaf gives one, so that the search below prunes.
    int32_t n = 0;
    for (int depth = 0; depth < 64; ++depth) {
      const Node& node = nodes_[n];
      box_distances(node, d2f);
      int nearest = -1;
      for (int c = 0; c < 4; ++c) {
        if (node.child[c] >= 0 && (nearest < 0 || d2f[c] < d2f[nearest])) nearest = c;
      }
      if (nearest < 0 || !(static_cast<double>(d2f[nearest]) * kShrink < best.distance2)) break;
      if (node.count[nearest] > 0) {
        test_leaf(node.child[nearest], node.count[nearest]);
        break;
      }
      n = node.child[nearest];
    }
  }
  struct Entry {
    int32_t node;
    double distance2;
  };
  // Inner children pushed in slot order: at most three entries per level wait on the stack. With
  // the tight bound a hint (or the dive) gives, visiting children by distance saved nothing and
  // cost mispredicted branches.
  Entry stack[3 * 64 + 4];
  int top = 0;
  stack[top++] = {0, 0.0};
  while (top > 0) {
    const Entry e = stack[--top];
    if (!(e.distance2 < best.distance2)) continue;
    const Node& node = nodes_[e.node];
    box_distances(node, d2f);
    int inner[4], inners = 0;
    for (int c = 0; c < 4; ++c) {
      if (!(static_cast<double>(d2f[c]) * kShrink < best.distance2)) continue;
      if (node.count[c] == 0) {
        inner[inners++] = c;
      } else {
        test_leaf(node.child[c], node.count[c]);
      }
    }
    JOINTSYNTH_DEMAND(top + inners <= static_cast<int>(sizeof(stack) / sizeof(stack[0])));
    for (int i = inners - 1; i >= 0; --i) {
      const int c = inner[i];
      stack[top++] = {node.child[c], static_cast<double>(d2f[c]) * kShrink};
    }
  }
}

Closest TriangleBvh::Finish(const Eigen::Vector3d& p, const Best& best) const {
  Closest out;
  if (best.slot < 0) return out;
  const Corners& t = corners_[best.slot];
  const Normals& nm = normals_[best.slot];
  const OnTriangle on = ClosestOnTriangle(p, t.a, t.b, t.c);
  out.point = on.point;
  out.distance_mm = (p - on.point).norm();
  out.triangle = nm.mesh_triangle;
  out.feature = on.feature;
  switch (on.feature) {
    case TriangleFeature::kFace:
      out.feature_index = nm.mesh_triangle;
      out.pseudo_normal = nm.face;
      break;
    case TriangleFeature::kEdge:
      out.feature_index = on.local;
      out.pseudo_normal = nm.edge[on.local];
      break;
    case TriangleFeature::kVertex:
      out.feature_index = nm.mesh_vertex[on.local];
      out.pseudo_normal = nm.vertex[on.local];
      break;
  }
  if (out.distance_mm == 0) {
    out.signed_distance_mm = 0;
  } else {
    out.signed_distance_mm = (p - on.point).dot(out.pseudo_normal) < 0 ? -out.distance_mm : out.distance_mm;
  }
  return out;
}

Closest TriangleBvh::ClosestPoint(const Eigen::Vector3d& p_F, double max_distance_mm) const {
  Best best;
  best.distance2 = max_distance_mm * max_distance_mm;  // +inf stays +inf
  Descend(p_F, best);
  return Finish(p_F, best);
}

Closest TriangleBvh::ClosestPointWithHint(const Eigen::Vector3d& p_F, int32_t hint_triangle,
                                          double max_distance_mm) const {
  JOINTSYNTH_DEMAND(hint_triangle >= 0 && hint_triangle < triangle_count());
  const int32_t slot = slot_of_mesh_triangle_[hint_triangle];
  const Corners& t = corners_[slot];
  Best best;
  best.distance2 = max_distance_mm * max_distance_mm;
  const double hint2 = (p_F - ClosestOnTriangle(p_F, t.a, t.b, t.c).point).squaredNorm();
  if (hint2 < best.distance2) best = {hint2, slot};
  Descend(p_F, best);
  return Finish(p_F, best);
}

double TriangleBvh::SignedDistance_mm(const Eigen::Vector3d& p_F) const {
  JOINTSYNTH_DEMAND(triangle_count() > 0);
  return ClosestPoint(p_F).signed_distance_mm;
}

int64_t TriangleBvh::MemoryBytes() const {
  return static_cast<int64_t>(corners_.capacity() * sizeof(Corners) + normals_.capacity() * sizeof(Normals) +
                              slot_of_mesh_triangle_.capacity() * sizeof(int32_t) +
                              nodes_.capacity() * sizeof(Node));
}

}  // namespace jointsynth
