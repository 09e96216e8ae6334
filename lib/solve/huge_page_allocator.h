// An allocator for the few large arrays of a big one-off solve (H, L, the
// factors): allocations from kMinBytes on are 2 MiB aligned and advised as
// transparent huge pages, so first touching them costs one page fault per
// 2 MiB instead of per 4 KiB and walking them one TLB entry per 2 MiB.
// Measured (`pgloc bench`, 152 km, 111 k nodes): the global solve's L
// (20 MiB, past malloc's mmap threshold, so fresh pages at every solve)
// took ~5000 minor faults, 0.011 us per node per iteration of symbolic
// work, which a small drive re-using warm heap memory never pays; with
// this, no faults. Where THP is off the advice is ignored and this is an
// aligned malloc.
#ifndef PGLOC_SOLVE_HUGE_PAGE_ALLOCATOR_H_
#define PGLOC_SOLVE_HUGE_PAGE_ALLOCATOR_H_

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace pgloc {

template <typename T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr size_t kHugePage = size_t{2} << 20;  // bytes
  // Smaller arrays stay on the ordinary heap: rounding them up to a huge
  // page would waste more than it saves.
  static constexpr size_t kMinBytes = size_t{4} << 20;  // bytes

  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) {}  // NOLINT: rebinding

  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    void* p = nullptr;
    if (bytes >= kMinBytes) {
      const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
      p = std::aligned_alloc(kHugePage, rounded);
      if (p != nullptr) madvise(p, rounded, MADV_HUGEPAGE);
    } else {
      p = std::malloc(bytes > 0 ? bytes : 1);
    }
    if (p == nullptr) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t) { std::free(p); }

  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
  template <typename U>
  bool operator!=(const HugePageAllocator<U>&) const {
    return false;
  }
};

// A vector whose large buffers live on huge pages.
template <typename T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace pgloc

#endif  // PGLOC_SOLVE_HUGE_PAGE_ALLOCATOR_H_
