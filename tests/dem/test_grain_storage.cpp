// Where per-grain arrays live (dem/grain_storage.hpp): on cache lines, large ones at staggered offsets,
// and the storage holds what is written into it through growth and release.
#include <gtest/gtest.h>

#include <cstdint>
#include <set>
#include <vector>

#include "dem/particles.hpp"

using namespace granmix::dem;

namespace {

constexpr std::uintptr_t cache_line = 64;
constexpr std::uintptr_t page = 4096;

std::uintptr_t address(const GrainArray& v) {
  return reinterpret_cast<std::uintptr_t>(v.data());
}

}  // namespace

// Block boundaries are multiples of 8 grains (thread_balance.hpp): only line-aligned arrays keep two
// threads' grains out of one cache line, whatever the array's size.
TEST(GrainStorage, EveryArrayStartsOnACacheLine) {
  for (const std::size_t n : {1u, 7u, 1000u, 8191u, 8192u, 100'000u, 600'000u}) {
    GrainArray v(n, 1.0);
    EXPECT_EQ(address(v) % cache_line, 0u) << n << " doubles";
  }
}

// The point of the stagger: the arrays the half-step pass streams together must not all map element i
// to one L1 set (address bits 6-11, within a 4 KB page). 15 large arrays alive at once, as a cell holds
// them, must therefore start at 15 different offsets within a page.
TEST(GrainStorage, LargeArraysStartAtDifferentOffsetsWithinAPage) {
  const std::size_t n = staggered_array_bytes / sizeof(double) + 1;
  std::vector<GrainArray> arrays;
  for (int a = 0; a < 15; ++a) arrays.emplace_back(n, 0.0);
  std::set<std::uintptr_t> offsets;
  for (const auto& v : arrays) offsets.insert(address(v) % page);
  EXPECT_EQ(offsets.size(), arrays.size());
}

// Storage of the huge-page kind (several MB) keeps its values through writes, growth (reallocation and
// copy) and release, like any vector's.
TEST(GrainStorage, HugeArraysHoldTheirValuesThroughGrowth) {
  const std::size_t n = huge_page_array_bytes / sizeof(double) + 3;
  GrainArray v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<double>(i) * 0.5;
  v.resize(2 * n, -1.0);
  EXPECT_EQ(address(v) % cache_line, 0u);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < n; ++i) wrong += v[i] != static_cast<double>(i) * 0.5;
  for (std::size_t i = n; i < 2 * n; ++i) wrong += v[i] != -1.0;
  EXPECT_EQ(wrong, 0u);
  GrainArray moved = std::move(v);
  EXPECT_EQ(moved[n - 1], static_cast<double>(n - 1) * 0.5);
}
