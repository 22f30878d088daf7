// The cell list must find exactly the brute-force pairs, across the sheared boundary, for any offset.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "dem/neighbor_list.hpp"
#include "dem/packing.hpp"
#include "test_support.hpp"

using namespace granmix::dem;

namespace {

std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs_of(const NeighborList& list) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t k = 0; k < list.pairs().size(); ++k) out.emplace_back(list.pairs().first[k], list.pairs().second[k]);
  return out;
}

}  // namespace

TEST(NeighborList, CellListEqualsBruteForceForManyShearOffsets) {
  ShearCellParameters params;
  params.grains_x = 24;
  params.grains_y = 20;
  params.initial_packing_fraction = 0.5;
  auto packing = random_loose_packing(params);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> offset(0.0, packing.box.length_x);
  std::vector<double> offsets{0.0, 0.5 * packing.box.length_x, packing.box.length_x - 1e-9};
  for (int k = 0; k < 40; ++k) offsets.push_back(offset(rng));
  for (double shift : offsets) {
    packing.box.shear_offset = shift;
    NeighborList cells(params.skin), brute(params.skin);
    cells.build(packing.particles, packing.box, PairSearch::cell_list);
    brute.build(packing.particles, packing.box, PairSearch::brute_force);
    ASSERT_EQ(cells.last_search(), PairSearch::cell_list);
    const auto found = pairs_of(cells);
    EXPECT_EQ(found, pairs_of(brute)) << "offset " << shift;
    // No pair twice (the list is sorted, so duplicates would be adjacent) and none with itself.
    const std::set<std::pair<std::uint32_t, std::uint32_t>> unique(found.begin(), found.end());
    EXPECT_EQ(unique.size(), found.size());
    for (auto [a, b] : found) EXPECT_LT(a, b);
  }
}

// Pairs that straddle the top/bottom boundary exist and are found for offsets off the cell grid.
TEST(NeighborList, FindsPairsAcrossTheShiftedBoundary) {
  using granmix::dem::testing::make_box;
  using granmix::dem::testing::make_particles;
  const double length = 12.0;
  for (double shift : {0.0, 1.3, 5.77, 11.9}) {
    // Grain 0 near the top at x0; grain 1 near the bottom, placed where the shifted image of grain 1
    // (at x1 + Δx, y1 + L_y) touches grain 0.
    const double x0 = 6.0;
    double x1 = x0 - shift + 0.3;
    x1 -= std::floor(x1 / length) * length;
    auto particles = make_particles({{x0, length - 0.4, 0, 0, 0, 0.5}, {x1, 0.4, 0, 0, 0, 0.5}});
    NeighborList list(0.2);
    list.build(particles, make_box(length, length, 0.0, shift), PairSearch::cell_list);
    ASSERT_EQ(list.last_search(), PairSearch::cell_list);
    ASSERT_EQ(list.pairs().size(), 1u) << "offset " << shift;
  }
}

TEST(NeighborList, HistorySurvivesRebuild) {
  ShearCellParameters params;
  params.grains_x = 10;
  params.grains_y = 10;
  auto packing = random_loose_packing(params);
  NeighborList list(params.skin);
  list.build(packing.particles, packing.box);
  ASSERT_GT(list.pairs().size(), 0u);
  for (std::size_t k = 0; k < list.pairs().size(); ++k) list.pairs().tangential_stretch[k] = 1.0 + static_cast<double>(k);
  const auto before = list.pairs();
  list.build(packing.particles, packing.box);
  EXPECT_EQ(list.pairs().first, before.first);
  EXPECT_EQ(list.pairs().tangential_stretch, before.tangential_stretch);
}

TEST(NeighborList, RefusesCellSmallerThanTwoPairRanges) {
  using granmix::dem::testing::make_box;
  using granmix::dem::testing::make_particles;
  NeighborList list(0.2);
  auto particles = make_particles({{0.5, 0.5, 0, 0, 0, 0.6}});
  EXPECT_THROW(list.build(particles, make_box(2.0, 2.0)), std::invalid_argument);
}
