#include "dem/grain_storage.hpp"

#include <sys/mman.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace granmix::dem {

namespace {

constexpr std::size_t page = 4096;
constexpr std::size_t huge_page = std::size_t{2} << 20;
// Successive large arrays start this many bytes further into their storage: one cache line more than a
// 4 KB page, so they differ in their L1 set (bits 6-11 of the address) and, over 15 arrays (60 KB),
// in their L2 set on a huge page (bits 6-15 for a 512 KB, 8-way L2).
constexpr std::size_t stagger_step = page + cache_line_bytes;
constexpr std::size_t stagger_slots = 15;

// What release_grain_storage needs, in the cache line before the array.
struct Header {
  void* storage;  // what the allocation returned
};
static_assert(sizeof(Header) <= cache_line_bytes);

std::size_t round_up(std::size_t bytes, std::size_t to) {
  return (bytes + to - 1) / to * to;
}

}  // namespace

void* allocate_grain_storage(std::size_t bytes) {
  // Small arrays: one header line, then the array, on a cache line. Large ones: a staggered offset,
  // page-aligned at least, so the offset alone decides where in a page the array starts (a heap block
  // below glibc's mmap threshold may otherwise start anywhere in a page, and two staggered arrays could
  // then meet at one offset); huge-page-aligned from huge_page_array_bytes.
  std::size_t offset = cache_line_bytes, alignment = cache_line_bytes;
  const bool huge = bytes >= huge_page_array_bytes;
  if (bytes >= staggered_array_bytes) {
    // The cycle is shared by all threads; which slot an array gets changes only its speed.
    static std::atomic<std::size_t> next_slot{0};
    offset += (next_slot.fetch_add(1, std::memory_order_relaxed) % stagger_slots) * stagger_step;
    alignment = huge ? huge_page : page;
  }
  const std::size_t total = round_up(bytes + offset, alignment);
  void* storage = std::aligned_alloc(alignment, total);
  if (!storage) throw std::bad_alloc();
  // A hint only: without THP (or with it off) the array stays on ordinary pages, which is also correct.
  if (huge) madvise(storage, total, MADV_HUGEPAGE);
  auto* array = static_cast<char*>(storage) + offset;
  reinterpret_cast<Header*>(array - cache_line_bytes)->storage = storage;
  return array;
}

void release_grain_storage(void* array) noexcept {
  if (!array) return;
  std::free(reinterpret_cast<Header*>(static_cast<char*>(array) - cache_line_bytes)->storage);
}

}  // namespace granmix::dem
