// SignedDistanceField::FromMesh: the build's steps (signed_distance_field.h, "Build"), each a member
// of SignedDistanceFieldBuilder on the state they share. Every parallel loop writes only its own
// item's slots and reads what earlier steps finished, so the field is the same whatever the thread
// count.

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "voxel/base/demand.h"
#include "voxel/distance/closed_mesh.h"
#include "voxel/distance/signed_distance_field.h"
#include "voxel/distance/triangle_bvh.h"
#include "voxel/support/format.h"
#include "voxel/support/parallel.h"
#include "voxel/support/size_limits.h"

namespace jointsynth {

namespace {

// A build that would hold more node values than this (4 GiB of floats) is refused as too fine.
constexpr double kMaxValues = 1073741824.0;

int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

Error OptionError(const std::string& field, const std::string& message) { return Error{"", 0, field, message}; }

std::optional<Error> CheckOptions(const SignedDistanceFieldOptions& o) {
  if (!(std::isfinite(o.spacing_mm) && o.spacing_mm > 0)) {
    return OptionError("spacing_mm", "expected a positive number of mm, got " + FormatShort(o.spacing_mm));
  }
  if (!(std::isfinite(o.band_inside_mm) && o.band_inside_mm >= 0)) {
    return OptionError("band_inside_mm", "expected a number of mm >= 0, got " + FormatShort(o.band_inside_mm));
  }
  if (!(std::isfinite(o.band_outside_mm) && o.band_outside_mm >= 0)) {
    return OptionError("band_outside_mm", "expected a number of mm >= 0, got " + FormatShort(o.band_outside_mm));
  }
  return std::nullopt;
}

}  // namespace

class SignedDistanceFieldBuilder {
 public:
  static Expected<SignedDistanceField> Build(const TriangleMesh& mesh_F, const SignedDistanceFieldOptions& options,
                                             int threads) {
    JOINTSYNTH_DEMAND(threads >= 1);
    if (std::optional<Error> e = CheckOptions(options)) return *e;
    const Expected<ClosedMeshSummary> closed = CheckClosedMesh(mesh_F);
    if (!closed.ok()) return closed.error();
    SignedDistanceFieldBuilder b(mesh_F, options, threads);
    if (std::optional<Error> e = b.SetUpLattice()) return *e;
    b.bvh_ = TriangleBvh(mesh_F);
    if (std::optional<Error> e = b.ChooseBricks()) return *e;
    b.ComputeOwnCoarse();
    ParallelFor(b.nk_, threads, [&b](int, int64_t k) { b.ClassifyCells(k); });
    b.GatherNeeds();
    b.ComputeNodes();
    b.Assemble();
    b.BoundCells();
    return std::move(b.field_);
  }

 private:
  static constexpr int kB = SignedDistanceField::kBrickCells;
  static constexpr int kN = SignedDistanceField::kBrickNodes;
  static constexpr int64_t kBrickValues = static_cast<int64_t>(kN) * kN * kN;
  static constexpr int64_t kOwnValues = static_cast<int64_t>(kB) * kB * kB;
  static constexpr int kC = kB / 2 + 1;  // coarse nodes per axis of a brick (local 0, 2, .., 8)
  static constexpr int kOwnC = kB / 2;   // those the brick owns (local 0, 2, 4, 6)
  struct Coarse {
    double s = 0;
    int32_t triangle = -1;  // −1: nothing within coarse_cap_
  };

  SignedDistanceFieldBuilder(const TriangleMesh& mesh, const SignedDistanceFieldOptions& o, int threads)
      : mesh_(mesh), threads_(threads), h_(o.spacing_mm), bi_(o.band_inside_mm), bo_(o.band_outside_mm) {
    field_.options_ = o;
    field_.inverse_spacing_ = 1.0 / h_;
  }

  Eigen::Vector3i BrickIjk(int64_t i) const {
    const Eigen::Vector3i& bd = field_.brick_dims_;
    return Eigen::Vector3i(static_cast<int>(i % bd.x()), static_cast<int>((i / bd.x()) % bd.y()),
                           static_cast<int>(i / (static_cast<int64_t>(bd.x()) * bd.y())));
  }
  int64_t BrickIndex(const Eigen::Vector3i& b) const {
    const Eigen::Vector3i& bd = field_.brick_dims_;
    return b.x() + static_cast<int64_t>(bd.x()) * (b.y() + static_cast<int64_t>(bd.y()) * b.z());
  }
  // The slot of brick b, or −1 where it is not kept or outside the table.
  int32_t SlotOf(const Eigen::Vector3i& b) const {
    if ((b.array() < 0).any() || (b.array() >= field_.brick_dims_.array()).any()) return -1;
    const int32_t slot = field_.brick_slot_[BrickIndex(b)];
    return slot >= 0 ? slot : -1;
  }
  // A node by its lattice-local index (relative to brick 0's cell 0).
  Eigen::Vector3d NodePosition(const Eigen::Vector3i& g) const {
    return Eigen::Vector3d((field_.origin_cell_ + g).cast<double>() * h_);
  }
  // A key for a lattice-local node index g, each coordinate in [−1, B·brick_dims + 1].
  int64_t NodeKey(const Eigen::Vector3i& g) const {
    return (g.x() + 1) + key_x_ * ((g.y() + 1) + key_y_ * static_cast<int64_t>(g.z() + 1));
  }
  Eigen::Vector3i NodeOfKey(int64_t key) const {
    return Eigen::Vector3i(static_cast<int>(key % key_x_) - 1, static_cast<int>((key / key_x_) % key_y_) - 1,
                           static_cast<int>(key / (key_x_ * key_y_)) - 1);
  }
  // The kept brick that owns node g (its local 0..7), and g's index there; −1 when not kept.
  int32_t OwnerOf(const Eigen::Vector3i& g, Eigen::Vector3i* local) const {
    const Eigen::Vector3i b(FloorDiv(g.x(), kB), FloorDiv(g.y(), kB), FloorDiv(g.z(), kB));
    *local = g - b * kB;
    return SlotOf(b);
  }

  // The lattice: the cells that meet the mesh's box grown by the outer band (no band point lies
  // outside them), in bricks.
  std::optional<Error> SetUpLattice() {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const auto& tri : mesh_.triangles) {
      for (int k = 0; k < 3; ++k) {
        lo = lo.cwiseMin(mesh_.vertices[tri[k]]);
        hi = hi.cwiseMax(mesh_.vertices[tri[k]]);
      }
    }
    const Eigen::Vector3d cell_lo = ((lo.array() - bo_) / h_).floor().matrix();
    const Eigen::Vector3d cells = ((hi.array() + bo_) / h_).floor().matrix() - cell_lo + Eigen::Vector3d::Ones();
    const std::string problem = GridSizeProblem(cells.x(), cells.y(), cells.z());
    if (!problem.empty()) {
      return OptionError("spacing_mm", FormatShort(h_) + " mm is too fine for this mesh: its lattice would be " + problem);
    }
    if (!(cell_lo.cwiseAbs().maxCoeff() < 1e9)) {
      return OptionError("mesh", "lies too far from the origin for a lattice of spacing " + FormatShort(h_) + " mm");
    }
    field_.origin_cell_ = cell_lo.cast<int>();
    field_.brick_dims_ = (cells.cast<int>().array() + (kB - 1)) / kB;
    bricks_ = static_cast<int64_t>(field_.brick_dims_.x()) * field_.brick_dims_.y() * field_.brick_dims_.z();
    key_x_ = static_cast<int64_t>(field_.brick_dims_.x()) * kB + 3;
    key_y_ = static_cast<int64_t>(field_.brick_dims_.y()) * kB + 3;
    return std::nullopt;
  }

  // 1. The exact signed distance at every brick's centre, searched within `cap`. s is 1-Lipschitz,
  // so a brick whose centre is farther than the band plus the brick's half-diagonal r from the
  // surface holds no band point. A centre with nothing within cap (≥ a brick's edge L) has the sign
  // of each face neighbour: had they opposite signs, the segment between them (length L) would cross
  // the surface, putting the centre within L of it.
  std::optional<Error> ChooseBricks() {
    const double brick_mm = kB * h_;
    const double r = 0.5 * std::sqrt(3.0) * brick_mm;
    slack_ = 1e-9 * (r + bi_ + bo_);  // round-off in a distance
    const double cap = std::max(std::max(bi_, bo_) + r, brick_mm) + 2 * slack_;
    centre_s_.assign(bricks_, 0.0);
    centre_triangle_.assign(bricks_, -1);
    ParallelFor(bricks_, threads_, [&](int, int64_t i) {
      const Eigen::Vector3d c = NodePosition(BrickIjk(i) * kB) + Eigen::Vector3d::Constant(0.5 * brick_mm);
      const Closest closest = bvh_.ClosestPoint(c, cap);
      if (closest.found()) {
        centre_s_[i] = closest.signed_distance_mm;
        centre_triangle_[i] = closest.triangle;
      }
    });
    const std::vector<int8_t> sign = FloodBrickSigns();
    field_.brick_slot_.assign(bricks_, SignedDistanceField::kOutside);
    for (int64_t i = 0; i < bricks_; ++i) {
      const bool near = centre_triangle_[i] >= 0 && centre_s_[i] >= -bi_ - r - slack_ && centre_s_[i] <= bo_ + r + slack_;
      if (near) {
        field_.brick_slot_[i] = static_cast<int32_t>(kept_.size());
        kept_.push_back(i);
      } else {
        JOINTSYNTH_DEMAND(sign[i] != 0);
        field_.brick_slot_[i] = sign[i] < 0 ? SignedDistanceField::kInside : SignedDistanceField::kOutside;
      }
    }
    nk_ = static_cast<int64_t>(kept_.size());
    if (static_cast<double>(nk_) * kBrickValues > kMaxValues) {
      return OptionError("spacing_mm", FormatShort(h_) + " mm is too fine for this mesh: the field would keep " +
                                           std::to_string(nk_) + " bricks of " + std::to_string(kBrickValues) +
                                           " nodes, more than the cap of 2^30 node values");
    }
    return std::nullopt;
  }

  // The sign of every brick: flooded into the unknown ones from the known ones and from outside the
  // table (a border brick's outer neighbour lies outside the mesh's box). Sequential, in index order.
  std::vector<int8_t> FloodBrickSigns() const {
    const Eigen::Vector3i& bd = field_.brick_dims_;
    std::vector<int8_t> sign(bricks_, 0);  // +1 outside, −1 inside, 0 not yet known
    std::deque<int64_t> queue;
    for (int64_t i = 0; i < bricks_; ++i) {
      if (centre_triangle_[i] >= 0) {
        sign[i] = centre_s_[i] < 0 ? -1 : 1;
        queue.push_back(i);
      }
    }
    for (int64_t i = 0; i < bricks_; ++i) {
      const Eigen::Vector3i b = BrickIjk(i);
      if (sign[i] == 0 && ((b.array() == 0).any() || (b.array() == bd.array() - 1).any())) {
        sign[i] = 1;
        queue.push_back(i);
      }
    }
    while (!queue.empty()) {
      const int64_t i = queue.front();
      queue.pop_front();
      const Eigen::Vector3i b = BrickIjk(i);
      for (int axis = 0; axis < 3; ++axis) {
        for (int step : {-1, 1}) {
          Eigen::Vector3i n = b;
          n[axis] += step;
          if (n[axis] < 0 || n[axis] >= bd[axis]) continue;
          const int64_t j = BrickIndex(n);
          if (sign[j] == 0) {
            sign[j] = sign[i];
            queue.push_back(j);
          }
        }
      }
    }
    return sign;
  }

  // 2. Which cells of a kept brick can hold band points. The exact distances s_i at the brick's
  // coarse nodes e_i (even local coordinates 0, 2, .., 8) bound s over a cell C: for every p in C,
  // s_i − r_i ≤ s(p) ≤ s_i + r_i with r_i the distance from e_i to C's farthest corner. The eight
  // corners of the coarse cube around C give the bounds L = max (s_i − r_i), U = min (s_i + r_i),
  // nearly tight where s is close to linear (the corner along ∇s contributes). A cell with
  // L ≤ band_outside and U ≥ −band_inside is exact: all 64 nodes of its support (−1 .. 2 around
  // it) are computed; the others are flagged as beyond the band on their side. The coarse distances
  // are searched within coarse_cap_ (so that a node with nothing within it still proves its cells
  // beyond); such a node has the sign of each coarse neighbour (cap ≥ 2h, the argument of step 1),
  // and a brick with none found lies on one side, its centre's.
  //
  // First each brick's own coarse nodes (local 0, 2, 4, 6); those at local 8 are its neighbour's.
  void ComputeOwnCoarse() {
    coarse_cap_ = std::max(std::max(bi_, bo_) + 2 * std::sqrt(3.0) * h_, 2 * h_) + 2 * slack_;
    own_coarse_.resize(nk_);
    coarse_.resize(nk_);
    borrowed_coarse_.assign(nk_, 0);
    field_.cell_flags_.assign(nk_ * kOwnValues, SignedDistanceField::kCellExact);
    need_block_.resize(nk_);
    ParallelFor(nk_, threads_, [&](int, int64_t k) {
      const Eigen::Vector3i base = BrickIjk(kept_[k]) * kB;
      int32_t hint = centre_triangle_[kept_[k]];
      for (int z = 0; z < kOwnC; ++z) {
        for (int y = 0; y < kOwnC; ++y) {
          for (int x = 0; x < kOwnC; ++x) {
            const Closest c = bvh_.ClosestPointWithHint(NodePosition(base + 2 * Eigen::Vector3i(x, y, z)), hint, coarse_cap_);
            if (c.found()) {
              own_coarse_[k][x + kOwnC * (y + kOwnC * z)] = {c.signed_distance_mm, c.triangle};
              hint = c.triangle;
            }
          }
        }
      }
    });
  }

  // Kept brick k's 5³ coarse nodes: its own, its kept neighbours', and those of neighbours not kept
  // computed here.
  void GatherCoarse(int64_t k) {
    const Eigen::Vector3i b = BrickIjk(kept_[k]), base = b * kB;
    std::array<Coarse, kC * kC * kC>& co = coarse_[k];
    for (int z = 0; z < kC; ++z) {
      for (int y = 0; y < kC; ++y) {
        for (int x = 0; x < kC; ++x) {
          const Eigen::Vector3i step(x / kOwnC, y / kOwnC, z / kOwnC), local(x % kOwnC, y % kOwnC, z % kOwnC);
          const int32_t slot = SlotOf(b + step);
          Coarse& out = co[x + kC * (y + kC * z)];
          if (slot >= 0) {
            out = own_coarse_[slot][local.x() + kOwnC * (local.y() + kOwnC * local.z())];
          } else {
            ++borrowed_coarse_[k];
            const Closest c = bvh_.ClosestPointWithHint(NodePosition(base + 2 * Eigen::Vector3i(x, y, z)),
                                                        centre_triangle_[kept_[k]], coarse_cap_);
            if (c.found()) out = {c.signed_distance_mm, c.triangle};
          }
        }
      }
    }
  }

  // The side (+1 outside, −1 inside) of each of brick k's coarse nodes: found ones by their sign,
  // the others flooded from them (or the brick centre's side when none was found).
  std::array<int8_t, kC * kC * kC> CoarseSides(int64_t k) const {
    const std::array<Coarse, kC * kC * kC>& co = coarse_[k];
    std::array<int8_t, kC * kC * kC> side{};
    std::vector<int> queue;
    for (int i = 0; i < kC * kC * kC; ++i) {
      if (co[i].triangle >= 0) {
        side[i] = co[i].s < 0 ? -1 : 1;
        queue.push_back(i);
      }
    }
    if (queue.empty()) side.fill(centre_s_[kept_[k]] < 0 ? -1 : 1);
    for (size_t q = 0; q < queue.size(); ++q) {
      const int i = queue[q];
      const int x = i % kC, y = (i / kC) % kC, z = i / (kC * kC);
      const int nbr[6][3] = {{x - 1, y, z}, {x + 1, y, z}, {x, y - 1, z}, {x, y + 1, z}, {x, y, z - 1}, {x, y, z + 1}};
      for (const auto& n : nbr) {
        if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= kC || n[1] >= kC || n[2] >= kC) continue;
        const int j = n[0] + kC * (n[1] + kC * n[2]);
        if (side[j] == 0) {
          side[j] = side[i];
          queue.push_back(j);
        }
      }
    }
    return side;
  }

  // Brick k's cell flags and the block nodes its exact cells read.
  void ClassifyCells(int64_t k) {
    GatherCoarse(k);
    const std::array<Coarse, kC * kC * kC>& co = coarse_[k];
    const std::array<int8_t, kC * kC * kC> side = CoarseSides(k);
    std::vector<bool>& need = need_block_[k];
    need.assign(kBrickValues, false);
    uint8_t* flags = &field_.cell_flags_[k * kOwnValues];
    for (int z = 0; z < kB; ++z) {
      for (int y = 0; y < kB; ++y) {
        for (int x = 0; x < kB; ++x) {
          const Eigen::Vector3i cell(x, y, z), cube = 2 * (cell / 2);  // the coarse cube's lower corner
          double lower = -std::numeric_limits<double>::infinity(), upper = std::numeric_limits<double>::infinity();
          for (int c = 0; c < 8; ++c) {
            const Eigen::Vector3i corner = cube + 2 * Eigen::Vector3i(c & 1, (c >> 1) & 1, (c >> 2) & 1);
            const int ci = corner.x() / 2 + kC * (corner.y() / 2 + kC * (corner.z() / 2));
            // The cell's corner farthest from this coarse node, per axis: the cell spans [x, x + 1].
            const Eigen::Vector3i far = (corner - cell).cwiseAbs().cwiseMax((corner - cell - Eigen::Vector3i::Ones()).cwiseAbs());
            const double reach = h_ * far.cast<double>().norm();
            if (co[ci].triangle >= 0) {
              lower = std::max(lower, co[ci].s - reach);
              upper = std::min(upper, co[ci].s + reach);
            } else if (side[ci] > 0) {  // s ≥ coarse_cap_ there
              lower = std::max(lower, coarse_cap_ - reach);
            } else {  // s ≤ −coarse_cap_
              upper = std::min(upper, -coarse_cap_ + reach);
            }
          }
          if (!(lower <= bo_ + slack_ && upper >= -bi_ - slack_)) {
            flags[x + kB * (y + kB * z)] =
                lower > bo_ + slack_ ? SignedDistanceField::kCellOutside : SignedDistanceField::kCellInside;
            continue;
          }
          for (int dz = 0; dz < 4; ++dz) {
            for (int dy = 0; dy < 4; ++dy) {
              for (int dx = 0; dx < 4; ++dx) need[(x + dx) + kN * ((y + dy) + kN * (z + dz))] = true;
            }
          }
        }
      }
    }
  }

  // 3. Nodes are computed by the brick that owns them (local 0..7): a brick's own node l is in the
  // block of neighbour n = brick + δ (δ ∈ {−1, 0, 1}³) at l − 8δ when that lies in −1 .. 9 on every
  // axis, and is needed when any such block needs it. A node needed by a kept brick whose owner is
  // not kept is an "extra", listed once by its key.
  void GatherNeeds() {
    need_own_.resize(nk_);
    ParallelFor(nk_, threads_, [&](int, int64_t k) {
      const Eigen::Vector3i b = BrickIjk(kept_[k]);
      std::vector<bool>& need = need_own_[k];
      need.assign(kOwnValues, false);
      for (int d = 0; d < 27; ++d) {
        const Eigen::Vector3i delta(d % 3 - 1, (d / 3) % 3 - 1, d / 9 - 1);
        const int32_t slot = SlotOf(b + delta);
        if (slot < 0) continue;
        const std::vector<bool>& theirs = need_block_[slot];
        for (int i = 0; i < kOwnValues; ++i) {
          const Eigen::Vector3i l(i % kB, (i / kB) % kB, i / (kB * kB));
          const Eigen::Vector3i in_theirs = l - kB * delta + Eigen::Vector3i::Ones();
          if ((in_theirs.array() < 0).any() || (in_theirs.array() >= kN).any()) continue;
          if (theirs[in_theirs.x() + kN * (in_theirs.y() + kN * in_theirs.z())]) need[i] = true;
        }
      }
    });
    std::vector<std::vector<int64_t>> wanted(nk_);
    ParallelFor(nk_, threads_, [&](int, int64_t k) {
      const Eigen::Vector3i base = BrickIjk(kept_[k]) * kB;
      for (int i = 0; i < kBrickValues; ++i) {
        if (!need_block_[k][i]) continue;
        const Eigen::Vector3i g = base + Eigen::Vector3i(i % kN - 1, (i / kN) % kN - 1, i / (kN * kN) - 1);
        Eigen::Vector3i local;
        if (OwnerOf(g, &local) < 0) wanted[k].push_back(NodeKey(g));
      }
    });
    for (const auto& w : wanted) extra_keys_.insert(extra_keys_.end(), w.begin(), w.end());
    std::sort(extra_keys_.begin(), extra_keys_.end());
    extra_keys_.erase(std::unique(extra_keys_.begin(), extra_keys_.end()), extra_keys_.end());
  }

  // 4. The exact distance at each kept brick's needed own nodes, scanning x fastest, each query
  // started from the triangle closest to a node nearby (a bound that prunes the tree's descent; the
  // distance found is the same without it); a coarse node found in step 2 is reused. Then the
  // extras, in chunks of consecutive keys.
  void ComputeNodes() {
    own_.assign(nk_ * kOwnValues, std::numeric_limits<float>::quiet_NaN());
    own_computed_.assign(nk_, 0);
    ParallelFor(nk_, threads_, [&](int, int64_t k) { ComputeOwnNodes(k); });
    extra_.resize(extra_keys_.size());
    constexpr int64_t kChunk = 64;  // keys per work item; the hint chain restarts at each
    const int64_t chunks = (static_cast<int64_t>(extra_keys_.size()) + kChunk - 1) / kChunk;
    ParallelFor(chunks, threads_, [&](int, int64_t c) {
      const int64_t end = std::min<int64_t>((c + 1) * kChunk, static_cast<int64_t>(extra_keys_.size()));
      int32_t hint = -1;
      for (int64_t i = c * kChunk; i < end; ++i) {
        const Eigen::Vector3d p = NodePosition(NodeOfKey(extra_keys_[i]));
        const Closest closest = hint >= 0 ? bvh_.ClosestPointWithHint(p, hint) : bvh_.ClosestPoint(p);
        extra_[i] = static_cast<float>(closest.signed_distance_mm);
        hint = closest.triangle;
      }
    });
  }

  void ComputeOwnNodes(int64_t k) {
    const Eigen::Vector3i base = BrickIjk(kept_[k]) * kB;
    const std::vector<bool>& need = need_own_[k];
    float* out = &own_[k * kOwnValues];
    int32_t hint = centre_triangle_[kept_[k]];
    for (int z = 0; z < kB; ++z) {
      for (int y = 0; y < kB; ++y) {
        int last_x = -2;  // the row's last computed node
        for (int x = 0; x < kB; ++x) {
          const int i = x + kB * (y + kB * z);
          if (!need[i]) continue;
          const Coarse& nearest = coarse_[k][(x + 1) / 2 + kC * ((y + 1) / 2 + kC * ((z + 1) / 2))];
          if (x % 2 == 0 && y % 2 == 0 && z % 2 == 0 && nearest.triangle >= 0) {
            out[i] = static_cast<float>(nearest.s);
            hint = nearest.triangle;
            last_x = x;
            continue;
          }
          // The node before on the row, or else the nearest coarse node, is within h (√3·h) of it.
          if (last_x != x - 1 && nearest.triangle >= 0) hint = nearest.triangle;
          const Closest c = bvh_.ClosestPointWithHint(NodePosition(base + Eigen::Vector3i(x, y, z)), hint);
          out[i] = static_cast<float>(c.signed_distance_mm);
          hint = c.triangle;
          last_x = x;
          ++own_computed_[k];
        }
      }
    }
  }

  // 5. Each kept brick's (B + 3)³ block from the owners; nodes no exact cell reads stay NaN.
  void Assemble() {
    field_.values_.assign(nk_ * kBrickValues, std::numeric_limits<float>::quiet_NaN());
    ParallelFor(nk_, threads_, [&](int, int64_t k) {
      const Eigen::Vector3i base = BrickIjk(kept_[k]) * kB;
      float* out = &field_.values_[k * kBrickValues];
      for (int i = 0; i < kBrickValues; ++i) {
        if (!need_block_[k][i]) continue;
        const Eigen::Vector3i g = base + Eigen::Vector3i(i % kN - 1, (i / kN) % kN - 1, i / (kN * kN) - 1);
        Eigen::Vector3i local;
        const int32_t slot = OwnerOf(g, &local);
        if (slot >= 0) {
          out[i] = own_[slot * kOwnValues + local.x() + kB * (local.y() + kB * local.z())];
        } else {
          const auto it = std::lower_bound(extra_keys_.begin(), extra_keys_.end(), NodeKey(g));
          JOINTSYNTH_DEMAND(it != extra_keys_.end() && *it == NodeKey(g));
          out[i] = extra_[it - extra_keys_.begin()];
        }
        JOINTSYNTH_DEMAND(!std::isnan(out[i]));
      }
    });
    int64_t computed = static_cast<int64_t>(extra_keys_.size()) + nk_ * kOwnC * kOwnC * kOwnC;
    for (int64_t n : own_computed_) computed += n;
    for (int64_t n : borrowed_coarse_) computed += n;
    field_.stats_.bricks_in_table = bricks_;
    field_.stats_.bricks_kept = nk_;
    field_.stats_.nodes_computed = computed;
    field_.stats_.brick_queries = bricks_;
  }

  // 6. Each cell's lower bound (signed_distance_field.h): the smallest of the 4³ Bézier control points
  // of its tricubic, clamped as Distance_mm clamps, rounded down to float; the clamp value for a cell
  // beyond the band.
  void BoundCells() {
    field_.cell_lower_mm_.assign(nk_ * kOwnValues, 0.0f);
    ParallelFor(nk_, threads_, [&](int, int64_t k) {
      const float* block = &field_.values_[k * kBrickValues];
      const uint8_t* flags = &field_.cell_flags_[k * kOwnValues];
      float* out = &field_.cell_lower_mm_[k * kOwnValues];
      for (int i = 0; i < kOwnValues; ++i) {
        if (flags[i] != SignedDistanceField::kCellExact) {
          out[i] = static_cast<float>(flags[i] == SignedDistanceField::kCellInside ? -bi_ : bo_);
          continue;
        }
        const int x = i % kB, y = (i / kB) % kB, z = i / (kB * kB);
        const float* c = block + x + kN * (y + kN * z);  // node −1 of the cell along each axis
        out[i] = CellLowerBound(c);
      }
    });
  }
  float CellLowerBound(const float* c) const {
    // Along each axis the four nodes become the four Bézier control points (the header), x, then y,
    // then z; the minimum of the 64 is the bound.
    const auto bezier = [](double v_1, double v0, double v1, double v2, double* b) {
      b[0] = v0;
      b[1] = v0 + (v1 - v_1) / 6;
      b[2] = v1 - (v2 - v0) / 6;
      b[3] = v1;
    };
    double bx[4][4][4];  // [z node][y node][x control point]
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j) {
        const float* r = c + kN * (j + kN * k);
        bezier(r[0], r[1], r[2], r[3], bx[k][j]);
      }
    double bxy[4][4][4];  // [z node][y control point][x control point]
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 4; ++a) {
        double b[4];
        bezier(bx[k][0][a], bx[k][1][a], bx[k][2][a], bx[k][3][a], b);
        for (int j = 0; j < 4; ++j) bxy[k][j][a] = b[j];
      }
    double lower = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 4; ++j)
      for (int a = 0; a < 4; ++a) {
        double b[4];
        bezier(bxy[0][j][a], bxy[1][j][a], bxy[2][j][a], bxy[3][j][a], b);
        lower = std::min({lower, b[0], b[1], b[2], b[3]});
      }
    // Rounding: the interpolant and the control points are sums of a few dozen products of floats in
    // double, each within ~1e-15 mm of exact; 1e-9 mm covers both before rounding down to float.
    lower = std::clamp(lower - 1e-9, -bi_, bo_);
    float f = static_cast<float>(lower);
    if (static_cast<double>(f) > lower) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
    return f;
  }

  const TriangleMesh& mesh_;
  const int threads_;
  const double h_, bi_, bo_;
  double slack_ = 0, coarse_cap_ = 0;
  SignedDistanceField field_;
  TriangleBvh bvh_;
  int64_t bricks_ = 0, nk_ = 0, key_x_ = 0, key_y_ = 0;
  std::vector<double> centre_s_;             // per table brick: the centre's signed distance
  std::vector<int32_t> centre_triangle_;     // ... its closest triangle, −1 when beyond the cap
  std::vector<int64_t> kept_;                // table index of each kept brick, in table order
  std::vector<std::array<Coarse, kOwnC * kOwnC * kOwnC>> own_coarse_;  // per kept brick
  std::vector<std::array<Coarse, kC * kC * kC>> coarse_;               // per kept brick, all 5³
  std::vector<int64_t> borrowed_coarse_;     // coarse nodes computed for a brick that does not own them
  std::vector<std::vector<bool>> need_block_;  // per kept brick: block node read by an exact cell (kN³)
  std::vector<std::vector<bool>> need_own_;    // per kept brick: own node needed by some block (kB³)
  std::vector<int64_t> extra_keys_;          // needed nodes whose owner is not kept, sorted
  std::vector<float> own_, extra_;           // the exact values
  std::vector<int64_t> own_computed_;        // per kept brick: own nodes queried (not reused)
};

Expected<SignedDistanceField> SignedDistanceField::FromMesh(const TriangleMesh& mesh_F,
                                                            const SignedDistanceFieldOptions& options, int threads) {
  return SignedDistanceFieldBuilder::Build(mesh_F, options, threads);
}

}  // namespace jointsynth
