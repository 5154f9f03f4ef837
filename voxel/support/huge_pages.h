#pragma once
// HugePageAllocator: a std::allocator for the large arrays of the contact model (smoothed fields,
// sub-samples, per-cell flags). An allocation of 2 MiB or more is aligned to 2 MiB and marked
// madvise(MADV_HUGEPAGE), so that a kernel whose transparent-huge-page mode is `madvise` (Debian's
// default) backs it with 2 MiB pages: one page fault instead of 512, and far fewer TLB misses in the
// overlap's inner loop. Measured on scenes/bench/jma_norm01_roll16.toml before this allocator, with
// glibc asked for huge pages everywhere (GLIBC_TUNABLES=glibc.malloc.hugetlb=1): 5.05 → 4.78 s on 2
// threads, 8.90 → 8.43 s on 1; with this allocator, 5.08 → 4.88 s and 9.00 → 8.77 s (paired medians
// of 5). The advice is a hint: where huge pages are off nothing changes. The
// arithmetic never depends on where memory lies.

#include <cstddef>
#include <memory>
#include <new>
#include <vector>

#include <sys/mman.h>

namespace jointsynth {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr size_t kHugePage = size_t{2} << 20;

  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}

  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return std::allocator<T>().allocate(n);
    const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = ::operator new(rounded, std::align_val_t{kHugePage});
#ifdef MADV_HUGEPAGE
    madvise(p, rounded, MADV_HUGEPAGE);  // a hint; its failure changes nothing but the speed
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < kHugePage) {
      std::allocator<T>().deallocate(p, n);
      return;
    }
    ::operator delete(p, std::align_val_t{kHugePage});
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const { return true; }
};

/// A vector whose large buffers sit on huge pages where the kernel allows.
template <class T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace jointsynth
