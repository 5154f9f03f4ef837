#include "voxel/contact/contact_area.h"
#include "voxel/support/format.h"

#include <algorithm>
#include <cmath>

#include "voxel/base/demand.h"
#include "voxel/contact/kernel.h"
#include "voxel/geometry/marching_cubes.h"

namespace jointsynth {

std::optional<std::string> CheckContactAreaOptions(const ContactAreaOptions& options) {
  if (!(options.iso > 0 && options.iso <= 1))
    return "iso: expected 0 < iso <= 1 on the 0/1 occupancy field, got " + FormatDouble(options.iso);
  if (!(options.field_vox > 0 && std::isfinite(options.field_vox)))
    return "field_vox: expected a positive number of voxels, got " + FormatDouble(options.field_vox);
  if (options.perimeter != 6 && options.perimeter != 18 && options.perimeter != 26)
    return "perimeter: expected 6, 18 or 26, got " + std::to_string(options.perimeter);
  return std::nullopt;
}

ContactSurface ContactSurface::Build(const VoxelBody& measured, const ContactAreaOptions& options) {
  JOINTSYNTH_DEMAND(!CheckContactAreaOptions(options).has_value());
  ContactSurface s;
  s.options_ = options;
  s.dims_ = measured.grid().dims();
  s.padded_dims_ = measured.padded_dims();
  s.voxel_mm_ = measured.voxel_mm();
  const std::vector<uint8_t>& occ = measured.padded();
  s.class_.assign(occ.size(), kEmpty);

  // Neighbour offsets: 6 share a face (|d|₁ = 1), 18 also an edge (≤ 2), 26 also a corner (≤ 3).
  const int64_t sy = s.padded_dims_.x(), sz = sy * s.padded_dims_.y();
  std::vector<int64_t> offsets;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int l1 = std::abs(dx) + std::abs(dy) + std::abs(dz);
        if (l1 == 0) continue;
        if ((options.perimeter == 6 && l1 > 1) || (options.perimeter == 18 && l1 > 2)) continue;
        offsets.push_back(dx + dy * sy + dz * sz);
      }
  s.occupied_lo_ = s.dims_;
  s.occupied_hi_ = Eigen::Vector3i::Constant(-1);
  for (const Brick& b : measured.bricks().bricks()) {
    s.occupied_lo_ = s.occupied_lo_.cwiseMin(b.lo);
    s.occupied_hi_ = s.occupied_hi_.cwiseMax(b.hi);
  }
  for (const Eigen::Vector3i& v : measured.bricks().voxels()) {
    const int64_t p = measured.PaddedIndex(v.x(), v.y(), v.z());
    bool boundary = false;
    for (int64_t o : offsets) boundary = boundary || occ[p + o] == 0;  // padding makes p + o valid
    s.class_[p] = boundary ? kPerimeter : kInterior;
    s.perimeter_voxels_ += boundary;
  }
  for (int c = 0; c < 256; ++c) {
    s.case_area_mm2_[c] = BinaryCellArea_vox2(c, options.iso) * s.voxel_mm_ * s.voxel_mm_;
    s.case_has_triangles_[c] = MarchingCubesTableCase(c).triangle_count > 0;
  }
  return s;
}

bool ContactSurface::IsPerimeter(const Eigen::Vector3i& ijk) const {
  if ((ijk.array() < 0).any() || (ijk.array() >= dims_.array()).any()) return false;
  const int64_t p = (ijk.x() + 1) + static_cast<int64_t>(padded_dims_.x()) *
                                        ((ijk.y() + 1) + static_cast<int64_t>(padded_dims_.y()) * (ijk.z() + 1));
  return class_[p] == kPerimeter;
}

// One evaluation: scatter O into M's lattice (filling the scratch), then the per-cell rule.
class ContactAreaEvaluation {
 public:
  ContactAreaEvaluation(const VoxelBody& measured, const ContactSurface& surface, ContactAreaScratch& scratch)
      : measured_(measured), surface_(surface), scratch_(scratch) {
    JOINTSYNTH_DEMAND(surface.dims() == measured.grid().dims());
    JOINTSYNTH_DEMAND(surface.padded_class().size() == measured.padded().size());
    const size_t words = (surface.padded_class().size() + 63) / 64;
    if (scratch_.bits_.size() != words) scratch_.bits_.assign(words, 0);
    scratch_.intersection_.clear();
    scratch_.contact_.clear();
    sy_ = surface.padded_dims().x();
    sz_ = sy_ * surface.padded_dims().y();
    for (int c = 0; c < 8; ++c) corner_offset_[c] = (c & 1) + ((c >> 1) & 1) * sy_ + ((c >> 2) & 1) * sz_;
  }
  // Restores the all-zero bits invariant, so the scratch is ready for the next call.
  ~ContactAreaEvaluation() {
    for (int64_t p : scratch_.intersection_) scratch_.bits_[p >> 6] = 0;
  }
  ContactAreaEvaluation(const ContactAreaEvaluation&) = delete;
  ContactAreaEvaluation& operator=(const ContactAreaEvaluation&) = delete;

  // Marks every occupied M voxel within field_vox of a transformed O centre; returns the number of
  // O voxels transformed.
  int64_t Scatter(const VoxelBody& other, const Eigen::Isometry3d& X_MO, std::span<const uint8_t> mask) {
    const double h = measured_.voxel_mm();
    JOINTSYNTH_DEMAND(std::abs(other.voxel_mm() - h) <= 1e-12 * h);
    const auto& bricks = other.bricks().bricks();
    JOINTSYNTH_DEMAND(mask.empty() || mask.size() == bricks.size());
    const Eigen::Matrix3d R = X_MO.linear();
    const Eigen::Vector3d t = X_MO.translation() / h;  // both lattices have edge h
    const double r = surface_.options().field_vox + ParabolicKernel::kReachTolerance;
    const double r2 = r * r;
    const Eigen::Vector3d lo = surface_.occupied_lo().cast<double>();
    const Eigen::Vector3d hi = surface_.occupied_hi().cast<double>();
    const uint8_t* cls = surface_.padded_class().data();
    uint64_t* bits = scratch_.bits_.data();
    int64_t visited = 0;
    for (size_t b = 0; b < bricks.size(); ++b) {
      if (!mask.empty() && !mask[b]) continue;
      const Brick& brick = bricks[b];
      // A brick whose bounding sphere, grown by the reach, misses M's occupied box reaches nothing:
      // skipping it changes no result.
      const Eigen::Vector3d centre = R * (0.5 * (brick.lo + brick.hi).cast<double>()) + t;
      const double radius = 0.5 * (brick.hi - brick.lo).cast<double>().norm() + r + 1e-6;
      if (((centre.array() + radius) < lo.array()).any() || ((centre.array() - radius) > hi.array()).any())
        continue;
      visited += brick.count;
      const Eigen::Vector3i* v = other.bricks().voxels().data() + brick.first;
      for (int32_t q = 0; q < brick.count; ++q) {
        const Eigen::Vector3d c = R * v[q].cast<double>() + t;
        if (c.x() + r < lo.x() || c.x() - r > hi.x() || c.y() + r < lo.y() || c.y() - r > hi.y() ||
            c.z() + r < lo.z() || c.z() - r > hi.z())
          continue;  // reaches nothing; also keeps the int conversions below in range
        const int x0 = static_cast<int>(std::max(lo.x(), std::ceil(c.x() - r)));
        const int x1 = static_cast<int>(std::min(hi.x(), std::floor(c.x() + r)));
        const int y0 = static_cast<int>(std::max(lo.y(), std::ceil(c.y() - r)));
        const int y1 = static_cast<int>(std::min(hi.y(), std::floor(c.y() + r)));
        const int z0 = static_cast<int>(std::max(lo.z(), std::ceil(c.z() - r)));
        const int z1 = static_cast<int>(std::min(hi.z(), std::floor(c.z() + r)));
        for (int z = z0; z <= z1; ++z) {
          const double dz2 = (z - c.z()) * (z - c.z());
          for (int y = y0; y <= y1; ++y) {
            const double dyz2 = dz2 + (y - c.y()) * (y - c.y());
            if (dyz2 > r2) continue;
            const int64_t row = 1 + (y + 1) * sy_ + (z + 1) * sz_;
            for (int x = x0; x <= x1; ++x) {
              if (dyz2 + (x - c.x()) * (x - c.x()) > r2) continue;
              const int64_t p = row + x;
              const uint8_t k = cls[p];
              if (k == ContactSurface::kEmpty) continue;
              const uint64_t bit = uint64_t{1} << (p & 63);
              if (bits[p >> 6] & bit) continue;
              bits[p >> 6] |= bit;
              scratch_.intersection_.push_back(p);
              if (k == ContactSurface::kPerimeter) scratch_.contact_.push_back(p);
            }
          }
        }
      }
    }
    return visited;
  }

  bool InContact(int64_t p) const {
    return surface_.padded_class()[p] == ContactSurface::kPerimeter &&
           (scratch_.bits_[p >> 6] >> (p & 63) & 1) != 0;
  }

  // Calls on_cell(cell lower-corner padded index, case) once per counted cell with triangles. Each
  // counted cell is found from its lowest inside corner, which is in K by the rule itself.
  template <class F>
  void ForEachCountedCell(F&& on_cell) const {
    const uint8_t* cls = surface_.padded_class().data();
    for (int64_t p : scratch_.contact_) {
      for (int c = 0; c < 8; ++c) {
        const int64_t base = p - corner_offset_[c];  // ≥ 0: p's voxel is at index ≥ 0, the padding at −1
        int case_index = 0;
        for (int q = 0; q < 8; ++q) case_index |= (cls[base + corner_offset_[q]] != 0) << q;
        if (case_index & ((1 << c) - 1)) continue;  // not the lowest inside corner
        if (!surface_.CaseHasTriangles(case_index)) continue;
        bool counted = true;
        for (int q = c + 1; q < 8 && counted; ++q)
          if ((case_index >> q) & 1) counted = InContact(base + corner_offset_[q]);
        if (counted) on_cell(base, case_index);
      }
    }
  }

  const std::vector<int64_t>& intersection() const { return scratch_.intersection_; }
  const std::vector<int64_t>& contact() const { return scratch_.contact_; }
  // Grid linear index of padded index p of a voxel inside the grid.
  int64_t GridIndex(int64_t p) const {
    const Eigen::Vector3i ijk = PaddedIjk(p);
    return measured_.grid().LinearIndex(ijk);
  }
  Eigen::Vector3i PaddedIjk(int64_t p) const {
    const int64_t k = p / sz_, rem = p % sz_;
    return Eigen::Vector3i(static_cast<int>(rem % sy_) - 1, static_cast<int>(rem / sy_) - 1,
                           static_cast<int>(k) - 1);
  }

 private:
  const VoxelBody& measured_;
  const ContactSurface& surface_;
  ContactAreaScratch& scratch_;
  int64_t sy_ = 0, sz_ = 0;
  int64_t corner_offset_[8] = {};
};

ContactAreaResult ComputeContactArea(const VoxelBody& measured, const ContactSurface& surface,
                                     const VoxelBody& other, const Eigen::Isometry3d& X_MO,
                                     ContactAreaScratch& scratch, std::span<const uint8_t> other_brick_mask) {
  ContactAreaEvaluation eval(measured, surface, scratch);
  ContactAreaResult result;
  result.voxels_visited = eval.Scatter(other, X_MO, other_brick_mask);
  result.intersection_voxels = static_cast<int64_t>(eval.intersection().size());
  result.contact_voxels = static_cast<int64_t>(eval.contact().size());
  // Count per case, then sum over the cases in a fixed order: the area does not depend on the order
  // in which the contact voxels were found.
  std::array<int64_t, 256> per_case{};
  eval.ForEachCountedCell([&](int64_t, int case_index) { ++per_case[case_index]; });
  for (int c = 0; c < 256; ++c) {
    result.cells_counted += per_case[c];
    result.area_mm2 += static_cast<double>(per_case[c]) * surface.CaseArea_mm2(c);
  }
  return result;
}

std::vector<int64_t> ComputeIntersectionSet(const VoxelBody& measured, const ContactSurface& surface,
                                            const VoxelBody& other, const Eigen::Isometry3d& X_MO,
                                            ContactAreaScratch& scratch,
                                            std::span<const uint8_t> other_brick_mask) {
  ContactAreaEvaluation eval(measured, surface, scratch);
  eval.Scatter(other, X_MO, other_brick_mask);
  std::vector<int64_t> out;
  out.reserve(eval.intersection().size());
  for (int64_t p : eval.intersection()) out.push_back(eval.GridIndex(p));
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int64_t> ComputeContactCells(const VoxelBody& measured, const ContactSurface& surface,
                                         const VoxelBody& other, const Eigen::Isometry3d& X_MO,
                                         ContactAreaScratch& scratch,
                                         std::span<const uint8_t> other_brick_mask) {
  ContactAreaEvaluation eval(measured, surface, scratch);
  eval.Scatter(other, X_MO, other_brick_mask);
  std::vector<int64_t> cells;
  const Eigen::Vector3i& dims = measured.grid().dims();
  eval.ForEachCountedCell([&](int64_t base, int) {
    cells.push_back(CellLinearIndex(dims, eval.PaddedIjk(base)));
  });
  std::sort(cells.begin(), cells.end());
  return cells;
}

ContactPatchMeshes BuildContactPatchMeshes(const VoxelBody& measured, const ContactSurface& surface,
                                           const VoxelBody& other, const Eigen::Isometry3d& X_MO,
                                           std::span<const uint8_t> other_brick_mask) {
  ContactAreaScratch scratch;
  const std::vector<int64_t> counted =
      ComputeContactCells(measured, surface, other, X_MO, scratch, other_brick_mask);
  MarchingCubesOptions mc_options;
  mc_options.iso = surface.options().iso;
  MarchingCubesResult mc = RunMarchingCubes(measured.grid(), mc_options);

  ContactPatchMeshes out;
  out.surface = std::move(mc.mesh);
  out.surface.vertex_scalar.assign(out.surface.vertices.size(), 0.0f);
  std::vector<int32_t> patch_vertex(out.surface.vertices.size(), -1);
  const Eigen::Vector3i& dims = measured.grid().dims();
  size_t next = 0;  // both lists are in CellLinearIndex order
  for (const MarchingCubesCell& cell : mc.cells) {
    const int64_t id = CellLinearIndex(dims, cell.cell_ijk);
    while (next < counted.size() && counted[next] < id) ++next;
    if (next == counted.size() || counted[next] != id) continue;
    out.area_mm2 += cell.area_mm2;
    for (int32_t t = cell.first_triangle; t < cell.first_triangle + cell.triangle_count; ++t) {
      std::array<int32_t, 3> tri = out.surface.triangles[t];
      for (int32_t& v : tri) {
        out.surface.vertex_scalar[v] = 1.0f;
        if (patch_vertex[v] < 0) {
          patch_vertex[v] = static_cast<int32_t>(out.patch.vertices.size());
          out.patch.vertices.push_back(out.surface.vertices[v]);
        }
        v = patch_vertex[v];
      }
      out.patch.triangles.push_back(tri);
    }
  }
  return out;
}

}  // namespace jointsynth
