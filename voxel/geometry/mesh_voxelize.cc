#include "voxel/geometry/mesh_voxelize.h"
#include "voxel/support/format.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

namespace jointsynth {
namespace {

// Exact arithmetic. With vertices snapped to 2^-20 voxel and at most 2^16 voxels per axis, every
// coordinate relative to the grid origin is below 2^37 in magnitude, so an edge function (a
// difference of two products of coordinate differences) is below 2^77 and the crossing numerator
// Σ w·x below 2^116: all fit in a signed 128-bit integer.
__extension__ typedef __int128 Int128;
constexpr int kFracBits = 20;
constexpr int64_t kScale = int64_t{1} << kFracBits;

int64_t FloorDiv(int64_t a, int64_t b) {
  int64_t q = a / b;
  if (a % b != 0 && a < 0) --q;
  return q;
}
int64_t CeilDiv(int64_t a, int64_t b) {
  int64_t q = a / b;
  if (a % b != 0 && a > 0) ++q;
  return q;
}
Int128 CeilDiv128(Int128 a, Int128 b) {
  Int128 q = a / b;
  if (a % b != 0 && a > 0) ++q;
  return q;
}

struct Vec3i64 {
  int64_t v[3];
};

// Sign of the edge function of the directed projected edge a→b at q, the point being perturbed by
// (ε, ε²) in (y, z) (Simulation of Simplicity). E(q) = (b−a) × (q−a) in the (y, z) plane; moving q
// by (ε, ε²) adds −(b_z − a_z)·ε + (b_y − a_y)·ε². Returns 0 only for a zero-length projected edge.
// Antisymmetric: EdgeSign(b, a) = −EdgeSign(a, b), so two triangles sharing an edge always agree
// on which side of it the ray passes.
int EdgeSign(int64_t ay, int64_t az, int64_t by, int64_t bz, int64_t qy, int64_t qz, Int128* e) {
  *e = Int128(by - ay) * (qz - az) - Int128(bz - az) * (qy - ay);
  if (*e > 0) return 1;
  if (*e < 0) return -1;
  if (bz != az) return az > bz ? 1 : -1;
  if (by != ay) return by > ay ? 1 : -1;
  return 0;
}

struct Triangle {
  Vec3i64 p[3];  // snapped, relative to the grid's voxel (0, 0, 0) centre
  int sign_nx;   // sign of the normal's x component (projected area in (y, z)); never 0 here
  int32_t jlo, jhi;
};

}  // namespace

MeshTopology AnalyzeMeshTopology(const TriangleMesh& mesh) {
  MeshTopology topology;
  struct Key {
    uint64_t x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = k.x * 0x9E3779B97F4A7C15ULL;
      h ^= k.y + 0x632BE59BD9B4E019ULL + (h << 6) + (h >> 2);
      h ^= k.z + 0x85EBCA77C2B2AE63ULL + (h << 6) + (h >> 2);
      return static_cast<size_t>(h ^ (h >> 29));
    }
  };
  std::unordered_map<Key, int32_t, KeyHash> ids;
  ids.reserve(mesh.vertices.size());
  std::vector<int32_t> welded(mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3d q = mesh.vertices[v] + Eigen::Vector3d::Zero();  // −0 → +0
    const Key key{std::bit_cast<uint64_t>(q.x()), std::bit_cast<uint64_t>(q.y()),
                  std::bit_cast<uint64_t>(q.z())};
    welded[v] = ids.try_emplace(key, static_cast<int32_t>(ids.size())).first->second;
  }
  topology.welded_vertices = static_cast<int64_t>(ids.size());

  // (undirected key, +1 if traversed low→high else −1), sorted so equal edges are adjacent.
  std::vector<std::pair<uint64_t, int>> half_edges;
  half_edges.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    const int32_t u[3] = {welded[t[0]], welded[t[1]], welded[t[2]]};
    if (u[0] == u[1] || u[1] == u[2] || u[2] == u[0]) {
      ++topology.collapsed_triangles;
      continue;
    }
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = static_cast<uint32_t>(u[e]), b = static_cast<uint32_t>(u[(e + 1) % 3]);
      const uint64_t key = a < b ? (uint64_t{a} << 32 | b) : (uint64_t{b} << 32 | a);
      half_edges.emplace_back(key, a < b ? 1 : -1);
    }
  }
  std::sort(half_edges.begin(), half_edges.end());
  for (size_t i = 0; i < half_edges.size();) {
    size_t j = i;
    int balance = 0;
    while (j < half_edges.size() && half_edges[j].first == half_edges[i].first) balance += half_edges[j++].second;
    const int64_t count = static_cast<int64_t>(j - i);
    ++topology.edges;
    if (count == 1) ++topology.boundary_edges;
    if (count > 2) ++topology.nonmanifold_edges;
    if (count % 2 == 1) ++topology.odd_edges;
    if (count == 2 && balance != 0) ++topology.misoriented_edges;
    i = j;
  }
  return topology;
}

Eigen::AlignedBox3d MeshBounds(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;  // empty
  for (const auto& t : mesh.triangles)
    for (int32_t v : t) box.extend(mesh.vertices[v]);
  return box;
}

double SignedVolume_mm3(const TriangleMesh& mesh) {
  // Relative to the bounding-box centre: the same value for a closed mesh, with less cancellation
  // for meshes far from the origin.
  const Eigen::AlignedBox3d box = MeshBounds(mesh);
  if (box.isEmpty()) return 0;
  const Eigen::Vector3d o = box.center();
  double six_volume = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - o, b = mesh.vertices[t[1]] - o,
                          c = mesh.vertices[t[2]] - o;
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

double SurfaceArea_mm2(const TriangleMesh& mesh) {
  double twice_area = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    twice_area += (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
  }
  return twice_area / 2.0;
}

TriangleMesh TransformMesh(const TriangleMesh& mesh_F, const Eigen::Matrix4d& X_WF) {
  JOINTSYNTH_DEMAND(X_WF(3, 0) == 0 && X_WF(3, 1) == 0 && X_WF(3, 2) == 0 && X_WF(3, 3) == 1);
  const Eigen::Matrix3d A = X_WF.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = X_WF.topRightCorner<3, 1>();
  TriangleMesh mesh_W;
  mesh_W.vertices.reserve(mesh_F.vertices.size());
  for (const Eigen::Vector3d& p_F : mesh_F.vertices) mesh_W.vertices.push_back(A * p_F + t);
  mesh_W.triangles = mesh_F.triangles;
  mesh_W.vertex_scalar = mesh_F.vertex_scalar;
  if (A.determinant() < 0) {
    for (auto& tri : mesh_W.triangles) std::swap(tri[1], tri[2]);
  }
  return mesh_W;
}

namespace {

// Fixed-point vertices of the used vertices (world voxel units × kScale) and their bounds.
struct SnappedVertices {
  std::vector<Vec3i64> snapped;
  int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
};

// The input checks (an Error for bad input; demands for our own invariants).
std::optional<Error> CheckVoxelizeInput(const TriangleMesh& mesh_W, double voxel_mm, const VoxelizeOptions& options) {
  const std::string& name = options.mesh_name;
  auto fail = [&](std::string message) { return Error{name, 0, "", std::move(message)}; };
  if (!(voxel_mm > 0) || !std::isfinite(voxel_mm))
    return fail("voxel size must be a positive finite number of mm, got " + FormatDouble(voxel_mm));
  if (mesh_W.triangles.empty()) return fail("cannot voxelise an empty mesh (no triangles)");
  for (const auto& t : mesh_W.triangles)
    for (int32_t v : t) JOINTSYNTH_DEMAND(v >= 0 && static_cast<size_t>(v) < mesh_W.vertices.size());

  if (!options.allow_open) {
    const MeshTopology topology = AnalyzeMeshTopology(mesh_W);
    if (topology.odd_edges > 0) {
      return fail("mesh is not closed: " + std::to_string(topology.boundary_edges) +
                  " boundary edges and " +
                  std::to_string(topology.odd_edges - topology.boundary_edges) +
                  " non-manifold edges shared by an odd number of triangles; voxelising needs a "
                  "closed surface");
    }
  }
  return std::nullopt;
}

// Snaps the used vertices to the fixed-point lattice, 2^20 steps per voxel, in world voxel units.
Expected<SnappedVertices> SnapVertices(const TriangleMesh& mesh_W, double voxel_mm, const std::string& name) {
  auto fail = [&](std::string message) { return Error{name, 0, "", std::move(message)}; };
  SnappedVertices out;
  std::vector<Vec3i64>& snapped = out.snapped;
  int64_t* lo = out.lo;
  int64_t* hi = out.hi;
  std::vector<uint8_t> used(mesh_W.vertices.size(), 0);
  for (const auto& t : mesh_W.triangles)
    for (int32_t v : t) used[v] = 1;
  snapped.assign(mesh_W.vertices.size(), Vec3i64{{0, 0, 0}});
  for (size_t v = 0; v < mesh_W.vertices.size(); ++v) {
    if (!used[v]) continue;
    for (int c = 0; c < 3; ++c) {
      const double g = mesh_W.vertices[v][c] / voxel_mm;
      if (!std::isfinite(g)) return fail("vertex " + std::to_string(v) + " has a non-finite coordinate");
      if (std::abs(g) > 1e12) {
        return fail("vertex " + std::to_string(v) + " lies " + std::to_string(std::abs(g)) +
                    " voxels from the origin; the limit is 1e12");
      }
      const int64_t f = std::llround(g * static_cast<double>(kScale));
      snapped[v].v[c] = f;
      lo[c] = std::min(lo[c], f);
      hi[c] = std::max(hi[c], f);
    }
  }
  return out;
}

// The grid's size and lattice origin (voxel index of its first voxel), within the options' limits.
struct GridPlan {
  Eigen::Vector3i dims;
  int64_t origin[3];
};

Expected<GridPlan> PlanGrid(const SnappedVertices& v, double voxel_mm, const VoxelizeOptions& options) {
  auto fail = [&](std::string message) { return Error{options.mesh_name, 0, "", std::move(message)}; };
  const int64_t* lo = v.lo;
  const int64_t* hi = v.hi;
  GridPlan plan;
  Eigen::Vector3i& dims = plan.dims;
  int64_t* origin = plan.origin;
  // Centres that can be inside: i·S in [lo, hi) (half-open, see the header); plus one voxel of
  // margin each side.
  int64_t total = 1;
  for (int c = 0; c < 3; ++c) {
    const int64_t i_min = CeilDiv(lo[c], kScale);
    const int64_t i_max = CeilDiv(hi[c], kScale) - 1;
    origin[c] = i_min - 1;
    const int64_t n = i_max - i_min + 3;
    if (n > options.max_dim) {
      return fail("the mesh spans " + std::to_string(n) + " voxels of " + FormatDouble(voxel_mm) +
                  " mm along " + "xyz"[c] + ", more than the limit of " +
                  std::to_string(options.max_dim));
    }
    dims[c] = static_cast<int>(n);
    total *= n;
  }
  if (total > options.max_voxels) {
    return fail("the grid would hold " + std::to_string(dims.x()) + "x" + std::to_string(dims.y()) +
                "x" + std::to_string(dims.z()) + " = " + std::to_string(total) +
                " voxels, more than the limit of " + std::to_string(options.max_voxels));
  }
  return plan;
}

// Triangles with a non-degenerate (y, z) projection, binned by the z rows (slabs) they can cover.
struct SlabBins {
  std::vector<Triangle> triangles;
  std::vector<int64_t> slab_start;       // slab k's triangles: slab_triangles[slab_start[k] .. slab_start[k + 1])
  std::vector<int32_t> slab_triangles;
};

SlabBins BinTriangles(const TriangleMesh& mesh_W, const std::vector<Vec3i64>& snapped, const GridPlan& plan) {
  const int64_t* origin = plan.origin;
  const int ny = plan.dims.y(), nz = plan.dims.z();
  SlabBins out;
  std::vector<Triangle>& triangles = out.triangles;
  triangles.reserve(mesh_W.triangles.size());
  std::vector<int32_t> slab_count(nz + 1, 0);
  std::vector<std::pair<int32_t, int32_t>> k_range;
  k_range.reserve(mesh_W.triangles.size());
  for (const auto& t : mesh_W.triangles) {
    Triangle tri;
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c) tri.p[a].v[c] = snapped[t[a]].v[c] - origin[c] * kScale;
    const Int128 nx2 = Int128(tri.p[1].v[1] - tri.p[0].v[1]) * (tri.p[2].v[2] - tri.p[0].v[2]) -
                       Int128(tri.p[1].v[2] - tri.p[0].v[2]) * (tri.p[2].v[1] - tri.p[0].v[1]);
    if (nx2 == 0) continue;  // parallel to the rays: never crossed (see EdgeSign)
    tri.sign_nx = nx2 > 0 ? 1 : -1;
    const int64_t ymin = std::min({tri.p[0].v[1], tri.p[1].v[1], tri.p[2].v[1]});
    const int64_t ymax = std::max({tri.p[0].v[1], tri.p[1].v[1], tri.p[2].v[1]});
    const int64_t zmin = std::min({tri.p[0].v[2], tri.p[1].v[2], tri.p[2].v[2]});
    const int64_t zmax = std::max({tri.p[0].v[2], tri.p[1].v[2], tri.p[2].v[2]});
    const int64_t jlo = std::max<int64_t>(CeilDiv(ymin, kScale), 0);
    const int64_t jhi = std::min<int64_t>(FloorDiv(ymax, kScale), ny - 1);
    const int64_t klo = std::max<int64_t>(CeilDiv(zmin, kScale), 0);
    const int64_t khi = std::min<int64_t>(FloorDiv(zmax, kScale), nz - 1);
    if (jlo > jhi || klo > khi) continue;
    tri.jlo = static_cast<int32_t>(jlo);
    tri.jhi = static_cast<int32_t>(jhi);
    triangles.push_back(tri);
    k_range.emplace_back(static_cast<int32_t>(klo), static_cast<int32_t>(khi));
    for (int64_t k = klo; k <= khi; ++k) ++slab_count[k + 1];
  }
  std::vector<int64_t>& slab_start = out.slab_start;
  slab_start.assign(nz + 1, 0);
  for (int k = 0; k < nz; ++k) slab_start[k + 1] = slab_start[k] + slab_count[k + 1];
  std::vector<int32_t>& slab_triangles = out.slab_triangles;
  slab_triangles.resize(slab_start[nz]);
  {
    std::vector<int64_t> fill(slab_start.begin(), slab_start.end() - 1);
    for (size_t t = 0; t < triangles.size(); ++t)
      for (int k = k_range[t].first; k <= k_range[t].second; ++k) slab_triangles[fill[k]++] = static_cast<int32_t>(t);
  }
  return out;
}

// One z slab: signed crossings are added at the first voxel behind each crossing, then a prefix
// sum along each row gives the winding number of every centre. Slabs write disjoint memory and
// integer sums are order-independent, so the result does not depend on the threads.
void FillSlab(int k, std::vector<int32_t>& diff, const SlabBins& bins, bool even_odd, VoxelGrid& grid) {
  const int nx = grid.dims().x(), ny = grid.dims().y();
  const int64_t row_stride = nx + 1;
  const std::vector<Triangle>& triangles = bins.triangles;
  const std::vector<int64_t>& slab_start = bins.slab_start;
  const std::vector<int32_t>& slab_triangles = bins.slab_triangles;
  uint8_t* occupancy = grid.mutable_occupancy().data();
  std::fill(diff.begin(), diff.end(), 0);
  const int64_t qz = static_cast<int64_t>(k) * kScale;
  bool any = false;
  for (int64_t s = slab_start[k]; s < slab_start[k + 1]; ++s) {
    const Triangle& tri = triangles[slab_triangles[s]];
    const Vec3i64& a = tri.p[0];
    const Vec3i64& b = tri.p[1];
    const Vec3i64& c = tri.p[2];
    for (int j = tri.jlo; j <= tri.jhi; ++j) {
      const int64_t qy = static_cast<int64_t>(j) * kScale;
      Int128 wa, wb, wc;
      const int sa = EdgeSign(b.v[1], b.v[2], c.v[1], c.v[2], qy, qz, &wa);
      const int sb = EdgeSign(c.v[1], c.v[2], a.v[1], a.v[2], qy, qz, &wb);
      if (sa != sb || sa == 0) continue;
      const int sc = EdgeSign(a.v[1], a.v[2], b.v[1], b.v[2], qy, qz, &wc);
      if (sc != sa) continue;
      // The crossing's x is Σ w·x / W (barycentric, exact at q itself). Centre i counts it when
      // x_hit ≤ i·S: the centre, moved by ε₁ ≫ ε₂, ε₃ along x, lies beyond the crossing.
      Int128 num = wa * a.v[0] + wb * b.v[0] + wc * c.v[0];
      Int128 den = wa + wb + wc;
      if (den < 0) {
        num = -num;
        den = -den;
      }
      const Int128 first = CeilDiv128(num, den * kScale);
      if (first >= nx) continue;
      const int64_t i = first < 0 ? 0 : static_cast<int64_t>(first);
      // Entering the body (outward normal along −x) adds +1.
      diff[j * row_stride + i] += -tri.sign_nx;
      any = true;
    }
  }
  if (!any) return;
  for (int j = 0; j < ny; ++j) {
    const int32_t* d = diff.data() + j * row_stride;
    uint8_t* out = occupancy + grid.LinearIndex(0, j, k);
    int32_t winding = 0;
    for (int i = 0; i < nx; ++i) {
      winding += d[i];
      out[i] = even_odd ? static_cast<uint8_t>(winding & 1) : static_cast<uint8_t>(winding != 0);
    }
  }
}

}  // namespace

Expected<VoxelGrid> VoxelizeMesh(const TriangleMesh& mesh_W, double voxel_mm,
                                 const VoxelizeOptions& options) {
  JOINTSYNTH_DEMAND(options.max_dim >= 1 && options.max_dim <= (1 << 16));  // exactness bound
  if (std::optional<Error> bad = CheckVoxelizeInput(mesh_W, voxel_mm, options)) return *bad;
  const Expected<SnappedVertices> snapped = SnapVertices(mesh_W, voxel_mm, options.mesh_name);
  if (!snapped) return snapped.error();
  const Expected<GridPlan> plan = PlanGrid(*snapped, voxel_mm, options);
  if (!plan) return plan.error();
  const SlabBins bins = BinTriangles(mesh_W, snapped->snapped, *plan);

  const Eigen::Vector3i& dims = plan->dims;
  const int ny = dims.y(), nz = dims.z();
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.translation() = Eigen::Vector3d(static_cast<double>(plan->origin[0]), static_cast<double>(plan->origin[1]),
                                       static_cast<double>(plan->origin[2])) * voxel_mm;
  VoxelGrid grid(dims, voxel_mm, X_WG);
  const bool even_odd = options.fill_rule == FillRule::kEvenOdd;
  const int64_t row_stride = dims.x() + 1;

  int threads = options.num_threads > 0 ? options.num_threads
                                        : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, std::max(1, nz));
  std::atomic<int> next_slab{0};
  auto worker = [&]() {
    std::vector<int32_t> diff(static_cast<size_t>(ny) * row_stride);
    for (int k = next_slab++; k < nz; k = next_slab++) FillSlab(k, diff, bins, even_odd, grid);
  };
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (std::thread& thread : pool) thread.join();
  }
  return grid;
}

}  // namespace jointsynth
