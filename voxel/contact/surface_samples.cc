#include "voxel/contact/surface_samples.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <numeric>

#include "voxel/base/demand.h"

namespace jointsynth {

namespace {

// Finds, for points of a body's grid frame, the brick whose box is nearest (distance 0 inside it).
// Bricks are looked up in the 3×3×3 brick neighbourhood of the point's own brick cell (a cell is 8
// voxels wide, so a point within a few voxels of a box is always found), nearest first, ties to the
// lower brick index.
class BrickLocator {
 public:
  explicit BrickLocator(const VoxelBody& body) : body_(body) {
    const Eigen::Vector3i dims = body.grid().dims();
    cells_ = (dims.array() + BrickIndex::kBrickEdge - 1) / BrickIndex::kBrickEdge;
    brick_at_.assign(static_cast<size_t>(cells_.prod()), -1);
    const std::vector<Brick>& bricks = body.bricks().bricks();
    for (size_t b = 0; b < bricks.size(); ++b) brick_at_[CellIndex(bricks[b].brick_ijk)] = static_cast<int32_t>(b);
  }

  // The nearest brick (−1 when none lies in the neighbourhood) and the distance to its box, mm.
  std::pair<int32_t, double> Nearest(const Eigen::Vector3d& p_G_mm) const {
    const double h = body_.voxel_mm();
    const Eigen::Vector3i cell = (p_G_mm / (h * BrickIndex::kBrickEdge)).array().floor().cast<int>();
    int32_t best = -1;
    double best_mm = std::numeric_limits<double>::infinity();
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const Eigen::Vector3i c = cell + Eigen::Vector3i(di, dj, dk);
          if ((c.array() < 0).any() || (c.array() >= cells_.array()).any()) continue;
          const int32_t b = brick_at_[CellIndex(c)];
          if (b < 0) continue;
          const double d = BoxDistance_mm(body_.bricks().bricks()[b], p_G_mm, h);
          if (d < best_mm || (d == best_mm && b < best)) {
            best = b;
            best_mm = d;
          }
        }
    return {best, best_mm};
  }

 private:
  size_t CellIndex(const Eigen::Vector3i& c) const {
    return static_cast<size_t>(c.x() + static_cast<int64_t>(cells_.x()) * (c.y() + static_cast<int64_t>(cells_.y()) * c.z()));
  }
  static double BoxDistance_mm(const Brick& brick, const Eigen::Vector3d& p, double h) {
    const Eigen::Vector3d lo = (brick.lo.cast<double>().array() - 0.5) * h;
    const Eigen::Vector3d hi = (brick.hi.cast<double>().array() + 0.5) * h;
    const Eigen::Vector3d outside = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
    return outside.norm();
  }

  const VoxelBody& body_;
  Eigen::Vector3i cells_;
  std::vector<int32_t> brick_at_;
};

}  // namespace

TriangleMesh RefineForSampling(const TriangleMesh& mesh, double max_edge_mm) {
  JOINTSYNTH_DEMAND(max_edge_mm > 0);
  const double max_sq = max_edge_mm * max_edge_mm;
  TriangleMesh out;
  out.vertices = mesh.vertices;
  std::map<std::pair<int32_t, int32_t>, int32_t> midpoint;  // edge (lower, higher vertex) → its midpoint
  std::vector<std::array<int32_t, 3>> todo;
  for (const auto& t0 : mesh.triangles) {
    todo.assign(1, t0);
    while (!todo.empty()) {
      const std::array<int32_t, 3> t = todo.back();
      todo.pop_back();
      int longest = 0;
      double longest_sq = -1;
      for (int c = 0; c < 3; ++c) {
        const double l = (out.vertices[t[(c + 1) % 3]] - out.vertices[t[c]]).squaredNorm();
        if (l > longest_sq) {
          longest_sq = l;
          longest = c;
        }
      }
      if (!(longest_sq > max_sq)) {
        out.triangles.push_back(t);
        continue;
      }
      // Edge (a, b) is split at m; the triangle (a, b, c) becomes (a, m, c) and (m, b, c), same winding.
      const int32_t a = t[longest], b = t[(longest + 1) % 3], c = t[(longest + 2) % 3];
      const std::pair<int32_t, int32_t> key(std::min(a, b), std::max(a, b));
      auto [it, inserted] = midpoint.try_emplace(key, static_cast<int32_t>(out.vertices.size()));
      if (inserted) out.vertices.push_back(0.5 * (out.vertices[a] + out.vertices[b]));
      const int32_t m = it->second;
      // The second child is pushed first, so that the first is split first (a depth-first, fixed order).
      todo.push_back({m, b, c});
      todo.push_back({a, m, c});
    }
  }
  return out;
}

Expected<SurfaceSamples> SurfaceSamples::Build(const TriangleMesh& coarse_G, const VoxelBody& body,
                                               double max_slack_mm, double max_edge_mm) {
  const TriangleMesh mesh_G = RefineForSampling(coarse_G, max_edge_mm);
  const size_t nv = mesh_G.vertices.size();
  std::vector<double> area(nv, 0.0);
  std::vector<Eigen::Vector3d> normal(nv, Eigen::Vector3d::Zero());
  for (const auto& t : mesh_G.triangles) {
    const Eigen::Vector3d& a = mesh_G.vertices[t[0]];
    const Eigen::Vector3d n2 = (mesh_G.vertices[t[1]] - a).cross(mesh_G.vertices[t[2]] - a);  // 2·area·n
    const double third = n2.norm() / 6.0;
    for (int c = 0; c < 3; ++c) {
      area[t[c]] += third;
      normal[t[c]] += 0.5 * n2;
    }
  }
  const BrickLocator locate(body);
  const size_t bricks = body.bricks().bricks().size();
  std::vector<int32_t> brick_of(nv, -1);
  std::vector<int32_t> count(bricks, 0);
  SurfaceSamples s;
  for (size_t v = 0; v < nv; ++v) {
    if (!(area[v] > 0) || !(normal[v].norm() > 0)) continue;
    const auto [b, slack_mm] = locate.Nearest(mesh_G.vertices[v]);
    if (b < 0 || slack_mm > max_slack_mm) {
      return Error{"", 0, "surface",
                   "a surface vertex lies " + (b < 0 ? std::string("more than a brick") : std::to_string(slack_mm) + " mm") +
                       " from the voxel body (at most " + std::to_string(max_slack_mm) +
                       " mm expected): the surface and the voxels do not describe the same body"};
    }
    brick_of[v] = b;
    ++count[b];
    s.slack_mm_ = std::max(s.slack_mm_, slack_mm);
  }
  s.brick_first_.assign(bricks + 1, 0);
  std::partial_sum(count.begin(), count.end(), s.brick_first_.begin() + 1);
  const int32_t total = s.brick_first_.back();
  if (total == 0) return Error{"", 0, "surface", "the surface has no triangle of positive area"};
  s.points_G_mm_.resize(total);
  s.normals_G_.resize(total);
  s.areas_mm2_.resize(total);
  std::vector<int32_t> next(s.brick_first_.begin(), s.brick_first_.end() - 1);
  for (size_t v = 0; v < nv; ++v) {
    if (brick_of[v] < 0) continue;
    const int32_t i = next[brick_of[v]]++;
    s.points_G_mm_[i] = mesh_G.vertices[v];
    s.normals_G_[i] = normal[v].normalized();
    s.areas_mm2_[i] = area[v];
  }
  for (double a : s.areas_mm2_) s.total_area_mm2_ += a;
  return s;
}

void SurfaceSamples::SetLayerThickness(std::vector<double> thickness_mm) {
  JOINTSYNTH_DEMAND(thickness_mm.empty() || static_cast<int64_t>(thickness_mm.size()) == size());
  for (double h : thickness_mm) JOINTSYNTH_DEMAND(h >= 0 && std::isfinite(h));
  layer_thickness_mm_ = std::move(thickness_mm);
}

double MeshSlackFromBricks_mm(const TriangleMesh& mesh_G, const VoxelBody& body) {
  const BrickLocator locate(body);
  double slack = 0;
  for (const Eigen::Vector3d& v : mesh_G.vertices) {
    const auto [b, d] = locate.Nearest(v);
    slack = std::max(slack, b < 0 ? std::numeric_limits<double>::infinity() : d);
  }
  return slack;
}

}  // namespace jointsynth
