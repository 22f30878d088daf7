#pragma once
// Where the per-grain arrays (and the pair list's, neighbor_list.hpp) live in memory (issue 14: no loss
// per grain at 10^5-10^6 grains).
// Every array starts on a cache line (64 B): threads own blocks of grain slots whose boundaries are
// multiples of 8 (thread_balance.hpp, block_alignment), so with aligned arrays no line of a per-grain
// array holds two threads' grains, and the cores never hand a line back and forth within a step
// (std::vector's own storage starts 16 B into a line, and then every array shares one line at each block
// boundary).
// Large arrays get two more things. Each starts at its own offset (a multiple of 64 B + 4 KB, cycling
// through 15 values): the half-step pass streams ~15 per-grain arrays and the pair loop gathers from 7,
// always at the same index, and large allocations otherwise all begin at the same offset within a page,
// so element i of every array falls into the same L1 set (and, on huge pages, the same L2 set), more
// arrays than the cache has ways. And arrays of several MB ask the kernel for transparent huge pages
// (madvise; Debian's default THP mode is `madvise`), so the passes over 10^6 grains need ~500 times
// fewer TLB entries. Neither changes a result, only where the bytes are. Measured in one process on
// two 10^6-grain cells alternating (docs/dem-validation.md, 2026-12-21): the offsets alone 0.957x the
// time per grain-step, with huge pages 0.904x.
#include <cstddef>

namespace granmix::dem {

// A cache line of this machine family (x86-64, also Arm's Neoverse) [bytes]: what the arrays are
// aligned to, and the step of the passes that prefetch a whole array run line by line.
inline constexpr std::size_t cache_line_bytes = 64;

// Arrays from this size on start at a staggered offset within a page [bytes] (below it, the header
// line and the page rounding would cost more than the array).
inline constexpr std::size_t staggered_array_bytes = std::size_t{64} << 10;
// Arrays from this size on are placed on transparent huge pages (two 2 MB pages: below that the
// rounding would waste more than it gains) [bytes].
inline constexpr std::size_t huge_page_array_bytes = std::size_t{4} << 20;

// Storage of `bytes` starting on a cache line (and staggered and on huge pages when large, as above);
// throws std::bad_alloc. Release it with release_grain_storage.
void* allocate_grain_storage(std::size_t bytes);
void release_grain_storage(void* storage) noexcept;

// std::vector's allocator for per-grain arrays: storage from allocate_grain_storage.
template <class T>
struct GrainStorageAllocator {
  using value_type = T;
  GrainStorageAllocator() = default;
  template <class U>
  GrainStorageAllocator(const GrainStorageAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(allocate_grain_storage(n * sizeof(T))); }
  void deallocate(T* p, std::size_t) noexcept { release_grain_storage(p); }
  template <class U>
  bool operator==(const GrainStorageAllocator<U>&) const {
    return true;
  }
};

}  // namespace granmix::dem
