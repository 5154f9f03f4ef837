#pragma once
// BrickPair: a candidate pair of bricks reported by a broad phase (FCL's in bridge/collision/broad_phase.h,
// Bullet's in bridge/collision/bullet_scene.h). Indices are positions in each body's BrickIndex::bricks().

#include <compare>
#include <cstdint>

namespace jointsynth {

struct BrickPair {
  int32_t fixed_brick = 0;   // index into the fixed body's BrickIndex::bricks()
  int32_t moving_brick = 0;  // index into the moving body's BrickIndex::bricks()

  // Lists of pairs are sorted by (fixed_brick, moving_brick) before use: broad phases reorder freely.
  friend auto operator<=>(const BrickPair&, const BrickPair&) = default;
};

}  // namespace jointsynth
