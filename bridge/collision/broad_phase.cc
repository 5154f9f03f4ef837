#include "bridge/collision/broad_phase.h"
#include "voxel/support/format.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision_object.h>

#include "bridge/collision/brick_boxes.h"
#include "voxel/base/demand.h"

namespace jointsynth {
namespace {

// An FCL object for one brick: an fcl::Box of the brick's extents at its pose. Its world AABB is set
// by us to the tight box |R|·e (+ pad) about the centre: CollisionObject::computeAABB would use the
// geometry's bounding sphere for any rotated pose, which is up to √3 looser and culls less.
class BrickObject : public fcl::CollisionObjectd {
 public:
  BrickObject(const std::shared_ptr<fcl::CollisionGeometryd>& box, const fcl::Transform3d& X)
      : fcl::CollisionObjectd(box, X) {}
  void SetAabb(const Aabb& box) {
    aabb.min_ = box.min_mm;
    aabb.max_ = box.max_mm;
  }
};

// User data: brick index · 2 + side (0 fixed, 1 moving), so a callback never confuses the two.
void* Tag(int32_t index, int side) {
  return reinterpret_cast<void*>(static_cast<intptr_t>(index) * 2 + side);
}
int32_t TagIndex(const fcl::CollisionObjectd* o) {
  return static_cast<int32_t>(reinterpret_cast<intptr_t>(o->getUserData()) / 2);
}
int TagSide(const fcl::CollisionObjectd* o) {
  return static_cast<int>(reinterpret_cast<intptr_t>(o->getUserData()) % 2);
}

std::string CheckInputs(const VoxelBody& fixed, const VoxelBody& moving, const CullOptions& o) {
  if (fixed.voxel_count() == 0) return "fixed body '" + fixed.name() + "' has no occupied voxel";
  if (moving.voxel_count() == 0) return "moving body '" + moving.name() + "' has no occupied voxel";
  if (std::abs(fixed.voxel_mm() - moving.voxel_mm()) > 1e-12 * fixed.voxel_mm())
    return "the bodies' voxel sizes differ (" + std::to_string(fixed.voxel_mm()) + " and " +
           std::to_string(moving.voxel_mm()) + " mm)";
  if (!(o.reach_vox >= 0) || !std::isfinite(o.reach_vox))
    return "reach_vox must be finite and ≥ 0, got " + FormatDouble(o.reach_vox);
  if (!(o.reuse_along_mm >= 0) || !std::isfinite(o.reuse_along_mm))
    return "reuse_along_mm must be finite and ≥ 0, got " + FormatDouble(o.reuse_along_mm);
  if (o.reuse_along_mm > 0 && !(std::abs(o.reuse_along_F.norm() - 1) <= 1e-9))
    return "reuse_along_F must be a unit vector when reuse_along_mm > 0";
  return "";
}

}  // namespace

struct BroadPhase::Impl {
  const VoxelBody* fixed = nullptr;
  const VoxelBody* moving = nullptr;
  CullOptions options;
  double pad_mm = 0;
  Eigen::Isometry3d X_FW = Eigen::Isometry3d::Identity();
  std::vector<BrickBox> fixed_boxes, moving_boxes;  // each in its own grid frame
  Aabb fixed_bounds_F;    // union of the fixed boxes, F frame
  BrickBox moving_bounds_M;  // union of the moving boxes as a box, M frame
  std::vector<std::shared_ptr<fcl::Boxd>> geometries;
  std::vector<std::unique_ptr<BrickObject>> fixed_objects, moving_objects;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> fixed_manager, moving_manager;
  CullResult result;
  // The pose of the last FCL pass when results are reused (CullOptions::reuse_within_mm).
  bool have_reusable = false;
  Eigen::Isometry3d X_FM_culled = Eigen::Isometry3d::Identity();

  bool Reuses() const { return options.reuse_within_mm > 0 && !options.collect_pairs; }

  // The farthest any point of the moving bounding box moves from X_FM_culled to X_FM (F frame, mm),
  // less the part along the reuse segment ±reuse_along_mm·d (CullOptions::reuse_along_F): the
  // distance from each corner's displacement to that segment. The displacement is affine in the
  // point and the segment grown by a ball is convex, so a bound that holds at the 8 corners holds
  // for every point of the box.
  double LargestMove_mm(const Eigen::Isometry3d& X_FM) const {
    const Eigen::Vector3d& d = options.reuse_along_F;
    const double along = options.reuse_along_mm;
    double largest = 0;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d sign((corner & 1) ? 1.0 : -1.0, (corner & 2) ? 1.0 : -1.0, (corner & 4) ? 1.0 : -1.0);
      const Eigen::Vector3d p_M = moving_bounds_M.centre_G_mm + sign.cwiseProduct(moving_bounds_M.half_extent_mm);
      const Eigen::Vector3d move = X_FM * p_M - X_FM_culled * p_M;
      const double a = std::clamp(move.dot(d), -along, along);  // the nearest point of the segment
      largest = std::max(largest, (move - a * d).norm());
    }
    return largest;
  }

  // An F-frame box grown by the pad on every side and, along the reuse direction, by the segment
  // ±reuse_along_mm·d (per axis |d_i|·reuse_along_mm: the box of the Minkowski sum).
  Aabb Grown(const Aabb& box, double grown_pad_mm) const {
    const double along = Reuses() ? options.reuse_along_mm : 0.0;
    const Eigen::Array3d grow = grown_pad_mm + along * options.reuse_along_F.array().abs();
    return {(box.min_mm.array() - grow).matrix(), (box.max_mm.array() + grow).matrix()};
  }

  bool Bypasses() const {
    return !options.enabled ||
           static_cast<int64_t>(moving_boxes.size()) < static_cast<int64_t>(options.min_bricks_to_cull);
  }

  static bool Collect(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
    Impl* self = static_cast<Impl*>(data);
    if (TagSide(a) == 1) std::swap(a, b);
    JOINTSYNTH_DEMAND(TagSide(a) == 0 && TagSide(b) == 1);
    const int32_t f = TagIndex(a), m = TagIndex(b);
    self->result.fixed_brick_mask[f] = 1;
    self->result.moving_brick_mask[m] = 1;
    ++self->result.candidate_pairs;
    if (self->options.collect_pairs) self->result.pairs.push_back({f, m});
    return false;  // never stop early: every pair counts
  }

  void Build() {
    fixed_boxes = MakeBrickBoxes(*fixed);
    moving_boxes = MakeBrickBoxes(*moving);
    fixed_bounds_F = BoundingBox_G(fixed_boxes);
    const Aabb mb = BoundingBox_G(moving_boxes);
    moving_bounds_M = {0.5 * (mb.min_mm + mb.max_mm), 0.5 * (mb.max_mm - mb.min_mm)};
    pad_mm = options.reach_vox * fixed->voxel_mm();
    X_FW = fixed->grid().X_WG().inverse(Eigen::Isometry);
    if (Bypasses()) return;  // no FCL objects at all: construction stays trivial

    auto make = [&](const BrickBox& box, const fcl::Transform3d& X_FG, int32_t index, int side) {
      auto geometry = std::make_shared<fcl::Boxd>(2.0 * box.half_extent_mm);
      geometries.push_back(geometry);
      fcl::Transform3d X_FB = X_FG * Eigen::Translation3d(box.centre_G_mm);
      auto object = std::make_unique<BrickObject>(geometry, X_FB);
      object->SetAabb(TransformedAabb(box, X_FG));
      object->setUserData(Tag(index, side));
      return object;
    };
    std::vector<fcl::CollisionObjectd*> raw;
    for (size_t i = 0; i < fixed_boxes.size(); ++i) {
      fixed_objects.push_back(
          make(fixed_boxes[i], fcl::Transform3d::Identity(), static_cast<int32_t>(i), 0));
      raw.push_back(fixed_objects.back().get());
    }
    fixed_manager = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
    fixed_manager->registerObjects(raw);
    fixed_manager->setup();

    raw.clear();
    const fcl::Transform3d X_FM = X_FW * moving->grid().X_WG();
    for (size_t i = 0; i < moving_boxes.size(); ++i) {
      moving_objects.push_back(make(moving_boxes[i], X_FM, static_cast<int32_t>(i), 1));
      moving_objects.back()->SetAabb(TransformedAabb(moving_boxes[i], X_FM).Inflated(pad_mm));
      raw.push_back(moving_objects.back().get());
    }
    moving_manager = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
    // The moving bricks move rigidly together, so the tree built here stays as good at every pose:
    // refit only, without FCL's default 10 incremental rebalancing passes per update().
    moving_manager->tree_incremental_balance_pass = 0;
    moving_manager->registerObjects(raw);
    moving_manager->setup();
  }

  const CullResult& Update(const Eigen::Isometry3d& X_FM) {
    CullResult& r = result;
    // A non-finite pose is the caller's numerical trouble to report; culling must not turn it into
    // a clean zero, so it returns "every brick" and the narrow phase sees what it would unculled.
    if (Bypasses() || !X_FM.matrix().allFinite()) {
      have_reusable = false;
      r.pairs.clear();
      r.candidate_pairs = 0;
      r.moving_brick_mask.clear();
      r.fixed_brick_mask.clear();
      r.moving_voxels_kept = moving->voxel_count();
      r.near = true;
      r.bypassed = true;
      return r;
    }
    const double margin_mm = Reuses() ? options.reuse_within_mm : 0.0;
    if (Reuses()) {
      // 1e-9·h absorbs the rounding of the two transforms, as the exact cull's tolerance does.
      if (have_reusable && LargestMove_mm(X_FM) + 1e-9 * fixed->voxel_mm() <= margin_mm) return r;
      have_reusable = true;
      X_FM_culled = X_FM;
    }
    const double grown_pad_mm = pad_mm + margin_mm;
    r.pairs.clear();
    r.candidate_pairs = 0;
    r.bypassed = false;
    r.moving_brick_mask.assign(moving_boxes.size(), 0);
    r.fixed_brick_mask.assign(fixed_boxes.size(), 0);
    r.moving_voxels_kept = 0;

    // Whole-body test first (O(1)): every brick AABB lies inside the body AABB, so a miss here is a
    // miss for every pair and FCL has nothing to add. The moving trees are then left stale; they
    // are refitted in full at the next pose that needs them.
    if (!Grown(TransformedAabb(moving_bounds_M, X_FM), grown_pad_mm).Overlaps(fixed_bounds_F)) {
      r.near = false;
      return r;
    }
    const Eigen::Matrix3d& R = X_FM.linear();
    for (size_t i = 0; i < moving_boxes.size(); ++i) {
      BrickObject& o = *moving_objects[i];
      const BrickBox& box = moving_boxes[i];
      o.setTransform(R, X_FM * box.centre_G_mm);
      o.SetAabb(Grown(TransformedAabb(box, X_FM), grown_pad_mm));
    }
    moving_manager->update();  // refit (and rebalance when needed), not a rebuild
    fixed_manager->collide(moving_manager.get(), this, &Impl::Collect);
    if (options.collect_pairs) std::sort(r.pairs.begin(), r.pairs.end());
    const std::vector<Brick>& bricks = moving->bricks().bricks();
    for (size_t i = 0; i < bricks.size(); ++i)
      if (r.moving_brick_mask[i]) r.moving_voxels_kept += bricks[i].count;
    r.near = r.candidate_pairs > 0;
    return r;
  }
};

BroadPhase::BroadPhase(const VoxelBody& fixed, const VoxelBody& moving, const CullOptions& options)
    : impl_(std::make_unique<Impl>()) {
  JOINTSYNTH_DEMAND(CheckInputs(fixed, moving, options).empty());
  impl_->fixed = &fixed;
  impl_->moving = &moving;
  impl_->options = options;
  impl_->Build();
}

Expected<BroadPhase> BroadPhase::Create(const VoxelBody& fixed, const VoxelBody& moving,
                                        const CullOptions& options) {
  const std::string problem = CheckInputs(fixed, moving, options);
  if (!problem.empty()) return Error{"", 0, "broad phase", problem};
  return BroadPhase(fixed, moving, options);
}

BroadPhase::BroadPhase(BroadPhase&&) noexcept = default;
BroadPhase& BroadPhase::operator=(BroadPhase&&) noexcept = default;
BroadPhase::~BroadPhase() = default;

const CullResult& BroadPhase::Update(const Eigen::Isometry3d& X_WM) { return impl_->Update(impl_->X_FW * X_WM); }
const CullResult& BroadPhase::UpdateInFixedFrame(const Eigen::Isometry3d& X_FM) { return impl_->Update(X_FM); }
int BroadPhase::moving_brick_count() const { return static_cast<int>(impl_->moving_boxes.size()); }
int BroadPhase::fixed_brick_count() const { return static_cast<int>(impl_->fixed_boxes.size()); }
bool BroadPhase::bypasses() const { return impl_->Bypasses(); }

}  // namespace jointsynth
