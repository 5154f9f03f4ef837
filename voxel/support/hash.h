#pragma once
// Deterministic, platform-independent pseudo-random numbers from integers (splitmix64's finaliser):
// the same input gives the same bits on every machine and thread count.

#include <cstdint>
#include <string_view>

namespace jointsynth {

/// splitmix64's output function of x (a bijection on 64-bit integers with good avalanche).
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

/// 64-bit FNV-1a of a byte string (e.g. a resolved scene's text, to name it in error reports).
inline uint64_t Fnv1a64(std::string_view bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return h;
}

/// A number in [0, 1) from 53 bits of SplitMix64(x).
inline double UnitFromHash(uint64_t x) { return static_cast<double>(SplitMix64(x) >> 11) * 0x1.0p-53; }

/// Hash of a lattice index (HashIndex's first part, shared by a voxel's tags).
inline uint64_t HashLattice(int32_t i, int32_t j, int32_t k) {
  uint64_t h = SplitMix64(static_cast<uint32_t>(i));
  h = SplitMix64(h ^ static_cast<uint32_t>(j));
  return SplitMix64(h ^ static_cast<uint32_t>(k));
}

/// HashIndex(i, j, k, tag) from HashLattice(i, j, k).
inline uint64_t HashTag(uint64_t lattice_hash, uint32_t tag) { return SplitMix64(lattice_hash ^ tag); }

/// Hash of a lattice index and a small tag (e.g. a sub-sample number), for per-voxel jitter.
inline uint64_t HashIndex(int32_t i, int32_t j, int32_t k, uint32_t tag) { return HashTag(HashLattice(i, j, k), tag); }

}  // namespace jointsynth
