#include "bridge/collision/bullet_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include <btBulletCollisionCommon.h>
#include <BulletCollision/BroadphaseCollision/btDbvt.h>
#include <LinearMath/btScalar.h>

#include "voxel/base/demand.h"

namespace jointsynth {
namespace {

static_assert(sizeof(btScalar) == sizeof(double),
              "bridge/ must be compiled against bullet-float64 (BT_USE_DOUBLE_PRECISION)");

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d FromBt(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

btTransform ToBt(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  const btMatrix3x3 basis(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                          R(2, 2));
  return btTransform(basis, ToBt(X.translation()));
}

// The brick index (BrickIndex order) travels as the leaf's user pointer.
void* IndexToData(int32_t i) { return reinterpret_cast<void*>(static_cast<intptr_t>(i)); }
int32_t DataToIndex(const void* p) {
  return static_cast<int32_t>(reinterpret_cast<intptr_t>(p));
}

// One body: its Bullet shapes and collision object. Declaration order is destruction order in
// reverse: the object goes before the compound, the compound before its children.
struct BulletBody {
  std::vector<BrickBox> boxes;                     // grid frame, mm
  std::vector<std::unique_ptr<btBoxShape>> children;
  std::unique_ptr<btCompoundShape> compound;
  std::unique_ptr<btCollisionObject> object;
};

void BuildBody(const VoxelBody& body, const Eigen::Isometry3d& X_WG, bool child_tree, BulletBody* out) {
  out->boxes = MakeBrickBoxes(body);
  // The fixed compound keeps its children in a dynamic AABB tree, so that a convex sweep against it
  // casts only against the children its swept box meets; the moving compound needs none (the
  // brick-level queries use their own btDbvt trees).
  out->compound = std::make_unique<btCompoundShape>(child_tree, static_cast<int>(out->boxes.size()));
  out->compound->setMargin(0);
  out->children.reserve(out->boxes.size());
  for (const BrickBox& box : out->boxes) {
    auto child = std::make_unique<btBoxShape>(ToBt(box.half_extent_mm));
    // btBoxShape stores half extents minus its margin and adds the margin back in getAabb, so
    // setMargin(0) leaves the box exactly half_extent_mm with no rounding of its corners.
    child->setMargin(0);
    btTransform local;
    local.setIdentity();
    local.setOrigin(ToBt(box.centre_G_mm));
    out->compound->addChildShape(local, child.get());
    out->children.push_back(std::move(child));
  }
  out->compound->recalculateLocalAabb();
  out->object = std::make_unique<btCollisionObject>();
  out->object->setCollisionShape(out->compound.get());
  out->object->setWorldTransform(ToBt(X_WG));
}

// Does any fixed brick box meet a volume? (btDbvt::collideTV stops being useful after the first.)
struct AnyHit : btDbvt::ICollide {
  bool hit = false;
  void Process(const btDbvtNode*) override { hit = true; }
};

// Accepts only the fixed body's object.
struct FixedOnlySweep : btCollisionWorld::ClosestConvexResultCallback {
  FixedOnlySweep(const btVector3& from, const btVector3& to, const btCollisionObject* fixed_object)
      : ClosestConvexResultCallback(from, to), fixed(fixed_object) {}
  bool needsCollision(btBroadphaseProxy* proxy) const override { return proxy->m_clientObject == fixed; }
  const btCollisionObject* fixed;
};

struct PairCollector : btDbvt::ICollide {
  std::vector<BrickPair>* pairs = nullptr;
  void Process(const btDbvtNode* fixed_leaf, const btDbvtNode* moving_leaf) override {
    pairs->push_back({DataToIndex(fixed_leaf->data), DataToIndex(moving_leaf->data)});
  }
};

}  // namespace

struct BulletScene::Impl {
  // Declared in construction order; destroyed in reverse, so the world (which unregisters the
  // objects' broadphase proxies in its destructor) goes first, while bodies and broadphase live.
  std::unique_ptr<btDefaultCollisionConfiguration> configuration;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  BulletBody bodies[2];
  std::unique_ptr<btCollisionWorld> world;
  // Brick-level trees of world AABBs (exact boxes, no fattening: we insert the volumes ourselves).
  std::unique_ptr<btDbvt> fixed_tree;
  std::unique_ptr<btDbvt> moving_tree;
  std::vector<btDbvtNode*> moving_leaves;
  double moving_margin_mm = -1;  // margin the moving leaves were last built with
  bool moving_tree_stale = true;
  Eigen::Isometry3d X_WF = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  double voxel_mm = 1;
  int last_swept = 0;

  ~Impl() {
    if (world) {
      for (BulletBody& b : bodies)
        if (b.object) world->removeCollisionObject(b.object.get());
    }
  }

  BulletBody& body(SceneBody which) { return bodies[static_cast<int>(which)]; }
  const BulletBody& body(SceneBody which) const { return bodies[static_cast<int>(which)]; }

  void RefreshMovingTree(double margin_mm) {
    if (!moving_tree_stale && margin_mm == moving_margin_mm) return;
    const std::vector<BrickBox>& boxes = body(SceneBody::kMoving).boxes;
    for (size_t i = 0; i < boxes.size(); ++i) {
      const Aabb a = TransformedAabb(boxes[i], X_WM).Inflated(margin_mm);
      btDbvtVolume volume = btDbvtVolume::FromMM(ToBt(a.min_mm), ToBt(a.max_mm));
      moving_tree->update(moving_leaves[i], volume);
    }
    moving_margin_mm = margin_mm;
    moving_tree_stale = false;
  }
};

BulletScene::BulletScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BulletScene::BulletScene(BulletScene&&) noexcept = default;
BulletScene& BulletScene::operator=(BulletScene&&) noexcept = default;
BulletScene::~BulletScene() = default;

Expected<BulletScene> BulletScene::Create(const VoxelBody& fixed, const VoxelBody& moving) {
  // A mismatch between BT_USE_DOUBLE_PRECISION and the installed libraries links cleanly and then
  // corrupts memory; it is a build bug, so it stops loudly.
  JOINTSYNTH_DEMAND(btIsDoublePrecision());
  for (const VoxelBody* b : {&fixed, &moving}) {
    if (b->voxel_count() == 0)
      return Error{"", 0, b == &fixed ? "fixed body" : "moving body",
                   "body '" + b->name() + "' has no occupied voxel; the broad phase needs at least one"};
  }
  if (std::abs(fixed.voxel_mm() - moving.voxel_mm()) > 1e-12 * fixed.voxel_mm())
    return Error{"", 0, "voxel_mm",
                 "the bodies' voxel sizes differ (" + std::to_string(fixed.voxel_mm()) + " and " +
                     std::to_string(moving.voxel_mm()) + " mm); both bodies need the same h"};

  auto impl = std::make_unique<Impl>();
  impl->voxel_mm = fixed.voxel_mm();
  impl->X_WF = fixed.grid().X_WG();
  impl->X_WM = moving.grid().X_WG();
  impl->configuration = std::make_unique<btDefaultCollisionConfiguration>();
  impl->dispatcher = std::make_unique<btCollisionDispatcher>(impl->configuration.get());
  impl->broadphase = std::make_unique<btDbvtBroadphase>();
  BuildBody(fixed, impl->X_WF, /*child_tree=*/true, &impl->body(SceneBody::kFixed));
  BuildBody(moving, impl->X_WM, /*child_tree=*/false, &impl->body(SceneBody::kMoving));
  impl->body(SceneBody::kFixed).object->setCollisionFlags(btCollisionObject::CF_STATIC_OBJECT);
  impl->world = std::make_unique<btCollisionWorld>(impl->dispatcher.get(), impl->broadphase.get(),
                                                   impl->configuration.get());
  // Our queries set AABBs themselves; keep Bullet from recomputing (and padding) them on its own.
  impl->world->setForceUpdateAllAabbs(false);
  for (BulletBody& b : impl->bodies) impl->world->addCollisionObject(b.object.get());

  impl->fixed_tree = std::make_unique<btDbvt>();
  const std::vector<BrickBox>& fixed_boxes = impl->body(SceneBody::kFixed).boxes;
  for (size_t i = 0; i < fixed_boxes.size(); ++i) {
    const Aabb a = TransformedAabb(fixed_boxes[i], impl->X_WF);
    impl->fixed_tree->insert(btDbvtVolume::FromMM(ToBt(a.min_mm), ToBt(a.max_mm)),
                             IndexToData(static_cast<int32_t>(i)));
  }
  impl->fixed_tree->optimizeTopDown();
  impl->moving_tree = std::make_unique<btDbvt>();
  const std::vector<BrickBox>& moving_boxes = impl->body(SceneBody::kMoving).boxes;
  for (size_t i = 0; i < moving_boxes.size(); ++i) {
    const Aabb a = TransformedAabb(moving_boxes[i], impl->X_WM);
    impl->moving_leaves.push_back(impl->moving_tree->insert(
        btDbvtVolume::FromMM(ToBt(a.min_mm), ToBt(a.max_mm)), IndexToData(static_cast<int32_t>(i))));
  }
  return BulletScene(std::move(impl));
}

void BulletScene::SetMovingPose(const Eigen::Isometry3d& X_WM) {
  impl_->X_WM = X_WM;
  impl_->body(SceneBody::kMoving).object->setWorldTransform(ToBt(X_WM));
  impl_->moving_tree_stale = true;
}

const Eigen::Isometry3d& BulletScene::moving_pose() const { return impl_->X_WM; }

Aabb BulletScene::WorldAabb(SceneBody which) const {
  const BulletBody& b = impl_->body(which);
  btVector3 lo, hi;
  b.compound->getAabb(b.object->getWorldTransform(), lo, hi);
  return {FromBt(lo), FromBt(hi)};
}

bool BulletScene::BodiesNear(double margin_mm) {
  JOINTSYNTH_DEMAND(margin_mm >= 0);
  const Aabb boxes[2] = {WorldAabb(SceneBody::kFixed),
                         WorldAabb(SceneBody::kMoving).Inflated(margin_mm)};
  btBroadphaseProxy* proxies[2];
  for (int i = 0; i < 2; ++i) {
    proxies[i] = impl_->bodies[i].object->getBroadphaseHandle();
    impl_->broadphase->setAabb(proxies[i], ToBt(boxes[i].min_mm), ToBt(boxes[i].max_mm),
                               impl_->dispatcher.get());
  }
  impl_->broadphase->calculateOverlappingPairs(impl_->dispatcher.get());
  const bool paired =
      impl_->broadphase->getOverlappingPairCache()->findPair(proxies[0], proxies[1]) != nullptr;
  // The Dbvt broadphase reports pairs of *fattened* leaves (gDbvtMargin) and drops stale pairs
  // lazily, so a reported pair is confirmed on the exact boxes Bullet holds for the proxies.
  const bool exact = TestAabbAgainstAabb2(proxies[0]->m_aabbMin, proxies[0]->m_aabbMax,
                                          proxies[1]->m_aabbMin, proxies[1]->m_aabbMax);
  return paired && exact;
}

std::vector<BrickPair> BulletScene::NearBrickPairs(double margin_mm) {
  JOINTSYNTH_DEMAND(margin_mm >= 0);
  impl_->RefreshMovingTree(margin_mm);
  std::vector<BrickPair> pairs;
  PairCollector collector;
  collector.pairs = &pairs;
  impl_->fixed_tree->collideTT(impl_->fixed_tree->m_root, impl_->moving_tree->m_root, collector);
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

bool BulletScene::AnyNearBrickPair(double margin_mm) {
  JOINTSYNTH_DEMAND(margin_mm >= 0);
  impl_->RefreshMovingTree(margin_mm);
  const btDbvtNode* fixed_root = impl_->fixed_tree->m_root;
  const btDbvtNode* moving_root = impl_->moving_tree->m_root;
  if (!fixed_root || !moving_root) return false;
  // btDbvt::collideTT's descent (both children of an internal node against the other side), with
  // a stack of node pairs, returning at the first overlapping leaf pair.
  std::vector<std::pair<const btDbvtNode*, const btDbvtNode*>> stack{{fixed_root, moving_root}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (!Intersect(a->volume, b->volume)) continue;
    if (a->isleaf() && b->isleaf()) return true;
    if (a->isinternal() && b->isinternal()) {
      for (const btDbvtNode* ca : a->childs)
        for (const btDbvtNode* cb : b->childs) stack.push_back({ca, cb});
    } else if (a->isinternal()) {
      for (const btDbvtNode* ca : a->childs) stack.push_back({ca, b});
    } else {
      for (const btDbvtNode* cb : b->childs) stack.push_back({a, cb});
    }
  }
  return false;
}

double BulletScene::AabbGapAlong_mm(const Eigen::Vector3d& direction_W) const {
  const double n = direction_W.norm();
  JOINTSYNTH_DEMAND(n > 0 && std::isfinite(n));
  const Eigen::Vector3d d = direction_W / n;
  // Projection of a box onto d̂: centre·d̂ ± half_extent·|d̂|.
  auto interval = [&](const Aabb& a, double* lo, double* hi) {
    const double c = (0.5 * (a.min_mm + a.max_mm)).dot(d);
    const double r = (0.5 * (a.max_mm - a.min_mm)).dot(d.cwiseAbs());
    *lo = c - r;
    *hi = c + r;
  };
  double f_lo, f_hi, m_lo, m_hi;
  interval(WorldAabb(SceneBody::kFixed), &f_lo, &f_hi);
  interval(WorldAabb(SceneBody::kMoving), &m_lo, &m_hi);
  return m_lo - f_hi;
}

double BulletScene::FirstBrickContactAlong_mm(const Eigen::Vector3d& direction_W, double margin_mm,
                                              double max_travel_mm) {
  const double n = direction_W.norm();
  JOINTSYNTH_DEMAND(n > 0 && std::isfinite(n) && margin_mm >= 0 && max_travel_mm >= 0);
  const Eigen::Vector3d d = direction_W / n;
  const Eigen::Vector3d travel = d * max_travel_mm;
  const BulletBody& moving = impl_->body(SceneBody::kMoving);
  const btCollisionObject* fixed_object = impl_->body(SceneBody::kFixed).object.get();
  double best = max_travel_mm;
  impl_->last_swept = 0;
  // Already touching (the brick trees' AABBs, grown by the margin, meet): travel 0. This also keeps
  // the sweep from starting inside a fixed box, which a convex cast need not report.
  if (AnyNearBrickPair(margin_mm)) return 0.0;
  for (const BrickBox& box : moving.boxes) {
    const Aabb start = TransformedAabb(box, impl_->X_WM).Inflated(margin_mm);
    Aabb swept = start;
    swept.min_mm = start.min_mm.cwiseMin(start.min_mm + travel);
    swept.max_mm = start.max_mm.cwiseMax(start.max_mm + travel);
    AnyHit any;
    impl_->fixed_tree->collideTV(impl_->fixed_tree->m_root,
                                 btDbvtVolume::FromMM(ToBt(swept.min_mm), ToBt(swept.max_mm)), any);
    if (!any.hit) continue;
    ++impl_->last_swept;
    btBoxShape grown(ToBt(box.half_extent_mm + Eigen::Vector3d::Constant(margin_mm)));
    grown.setMargin(0);  // as in BuildBody: exactly the grown half extents
    Eigen::Isometry3d X_WB = impl_->X_WM;
    X_WB.translation() = impl_->X_WM * box.centre_G_mm;
    const btTransform from = ToBt(X_WB);
    btTransform to = from;
    to.setOrigin(from.getOrigin() + ToBt(d * best));  // no need to look past the best so far
    FixedOnlySweep callback(from.getOrigin(), to.getOrigin(), fixed_object);
    impl_->world->convexSweepTest(&grown, from, to, callback);
    if (callback.hasHit()) best = std::min(best, callback.m_closestHitFraction * best);
    if (best <= 0) break;
  }
  return std::max(0.0, best);
}

int BulletScene::last_swept_bricks() const { return impl_->last_swept; }

int BulletScene::brick_count(SceneBody which) const {
  return static_cast<int>(impl_->body(which).boxes.size());
}

double BulletScene::voxel_mm() const { return impl_->voxel_mm; }

}  // namespace jointsynth
