// The cell list must find exactly the brute-force pairs, across the sheared boundary, for any offset.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "dem/neighbor_list.hpp"
#include "dem/packing.hpp"
#include "dem/pair_forces.hpp"
#include "dem/thread_balance.hpp"
#include "dem/tile_plan.hpp"
#include "test_support.hpp"

using namespace granmix::dem;

namespace {

std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs_of(const NeighborList& list) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t k = 0; k < list.pairs().size(); ++k)
    out.emplace_back(list.pairs().first[k], list.pairs().second[k]);
  return out;
}

// A loose 24x20 packing, with cells enough for the cell search, and the block splits the grouping tests
// use: equal blocks, and blocks as uneven as the thread balancing may make them (set_block_starts).
Packing loose_24x20() {
  ShearCellParameters params;
  params.grains_x = 24;
  params.grains_y = 20;
  return random_loose_packing(params);
}
std::vector<std::vector<std::size_t>> test_block_starts(std::size_t n) {
  return {equal_block_starts(n, 2), equal_block_starts(n, 3), {0, 40, n}, {0, 8, n - 64, n}};
}
// The packing's list at the default skin, grouped by the blocks that start at `starts` (B + 1 slots).
NeighborList grouped_list(const Packing& packing, const std::vector<std::size_t>& starts) {
  NeighborList list(ShearCellParameters{}.skin, static_cast<int>(starts.size()) - 1);
  list.set_block_starts(starts);
  list.build(packing.particles, packing.box);
  return list;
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
  for (std::size_t k = 0; k < list.pairs().size(); ++k)
    list.pairs().tangential_stretch[k] = 1.0 + static_cast<double>(k);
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

// Grouped for B threads, the list holds the same pairs as ungrouped; segment b only pairs inside grain
// block b, the last segment only pairs across blocks, each segment sorted.
TEST(NeighborList, GroupsPairsByGrainBlock) {
  const ShearCellParameters params;
  auto packing = loose_24x20();
  packing.box.shear_offset = 0.37 * packing.box.length_x;
  const std::size_t n = packing.particles.size();
  NeighborList single(params.skin);
  single.build(packing.particles, packing.box);
  auto all = pairs_of(single);  // in key order (one block still puts the far pairs last)
  std::sort(all.begin(), all.end());
  for (const auto& starts : test_block_starts(n)) {
    const int blocks = static_cast<int>(starts.size()) - 1;
    const NeighborList grouped = grouped_list(packing, starts);
    const auto& pairs = grouped.pairs();
    ASSERT_EQ(pairs.blocks(), blocks);
    ASSERT_EQ(pairs.block_start, starts);
    auto found = pairs_of(grouped);
    std::sort(found.begin(), found.end());
    EXPECT_EQ(found, all) << blocks << " blocks";
    // Merged, the segments give the ungrouped list's (first, second) order.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> merged;
    merge_sorted_streams(
        blocks + 1, [&](int s) { return pairs.segment_end(s) - pairs.segment_begin(s); },
        [&](int s, std::size_t c) { return pairs.key(pairs.segment_begin(s) + c); },
        [&](int s, std::size_t c) {
          const std::size_t k = pairs.segment_begin(s) + c;
          merged.emplace_back(pairs.first[k], pairs.second[k]);
        });
    EXPECT_EQ(merged, all) << blocks << " blocks";
    auto block_of = [&](std::uint32_t slot) {
      int b = 0;
      while (b + 1 < blocks && slot >= starts[static_cast<std::size_t>(b + 1)]) ++b;
      return b;
    };
    std::size_t crossing = 0;
    for (int s = 0; s <= blocks; ++s) {
      for (std::size_t k = pairs.segment_begin(s); k < pairs.segment_end(s); ++k) {
        const int a = block_of(pairs.first[k]), b = block_of(pairs.second[k]);
        if (s < blocks) {
          EXPECT_EQ(a, s);
          EXPECT_EQ(b, s);
        } else {  // across blocks, or across the storage (the sheared boundary's pairs)
          EXPECT_TRUE(a != b || far_in_storage(pairs.first[k], pairs.second[k], n));
          ++crossing;
        }
        if (k > pairs.segment_begin(s)) {
          EXPECT_LT(std::pair(pairs.first[k - 1], pairs.second[k - 1]),
                    std::pair(pairs.first[k], pairs.second[k]));
        }
      }
    }
    EXPECT_GT(crossing, 0u);  // the blocks touch, and the sheared boundary joins the first and the last
  }
}

// The crossing segment is shared among the threads one block edge each (share_crossing_pairs): thread
// b < B − 1 evaluates the pairs across the edge above block b (first grain in block b, not far apart in
// storage), the top block's thread those across the periodic edge (far apart); where the segment does
// not split that way (a block thinner than the list's range), evenly by count. Either way the shares
// cover the segment once.
TEST(NeighborList, SharesCrossingPairsOneBlockEdgeAThread) {
  auto packing = loose_24x20();
  packing.box.shear_offset = 0.37 * packing.box.length_x;
  const std::size_t n = packing.particles.size();
  int split_by_edge = 0;
  for (const auto& starts : test_block_starts(n)) {
    const int blocks = static_cast<int>(starts.size()) - 1;
    const NeighborList list = grouped_list(packing, starts);
    const auto& pairs = list.pairs();
    const std::size_t begin = pairs.segment_begin(blocks), end = pairs.segment_end(blocks);
    ASSERT_EQ(pairs.crossing_share.size(), 2 * static_cast<std::size_t>(blocks));
    // Every crossing pair in exactly one share.
    std::vector<int> evaluated(end - begin, 0);
    for (int t = 0; t < blocks; ++t) {
      ASSERT_LE(begin, pairs.crossing_share_begin(t));
      ASSERT_LE(pairs.crossing_share_begin(t), pairs.crossing_share_end(t));
      ASSERT_LE(pairs.crossing_share_end(t), end);
      for (std::size_t k = pairs.crossing_share_begin(t); k < pairs.crossing_share_end(t); ++k)
        ++evaluated[k - begin];
    }
    EXPECT_EQ(std::count(evaluated.begin(), evaluated.end(), 1), static_cast<std::ptrdiff_t>(end - begin))
        << blocks << " blocks";
    // Whether every far pair precedes every near one and no near one starts in the top block.
    const auto far = [&](std::size_t k) { return far_in_storage(pairs.first[k], pairs.second[k], n); };
    std::size_t near_begin = begin;
    while (near_begin < end && far(near_begin)) ++near_begin;
    bool splits = true;
    for (std::size_t k = near_begin; k < end; ++k)
      splits = splits && !far(k) && pairs.first[k] < pairs.block_begin(blocks - 1);
    if (splits) {
      ++split_by_edge;
      EXPECT_EQ(pairs.crossing_share_begin(blocks - 1), begin);
      EXPECT_EQ(pairs.crossing_share_end(blocks - 1), near_begin);
      for (int t = 0; t + 1 < blocks; ++t)
        for (std::size_t k = pairs.crossing_share_begin(t); k < pairs.crossing_share_end(t); ++k) {
          EXPECT_FALSE(far(k));
          EXPECT_GE(pairs.first[k], pairs.block_begin(t));
          EXPECT_LT(pairs.first[k], pairs.block_end(t));
        }
    } else {
      for (int t = 0; t < blocks; ++t)
        EXPECT_EQ(pairs.crossing_share_begin(t),
                  begin + (end - begin) * static_cast<std::size_t>(t) / static_cast<std::size_t>(blocks));
    }
  }
  // The equal splits into 2 and 3 blocks of a 20-row cell are thick enough to split by edge.
  EXPECT_GE(split_by_edge, 2);
}

// A build shared among the blocks' threads (its sorts, cell search and history carry split among them)
// gives the list of the serial build, grouped alike, history included, for any thread count, shear
// offset and block split; and so does a permutation of the grains split among threads.
TEST(NeighborList, SharedBuildGivesTheSerialList) {
  const ShearCellParameters params;
  auto packing = loose_24x20();
  auto& p = packing.particles;
  const std::size_t n = p.size();
  for (double shift : {0.0, 0.37 * packing.box.length_x, packing.box.length_x - 1e-9}) {
    packing.box.shear_offset = shift;
    for (const auto& starts : test_block_starts(n)) {
      const int blocks = static_cast<int>(starts.size()) - 1;
      NeighborList serial(params.skin, blocks), shared(params.skin, blocks);
      ASSERT_EQ(serial.build_threads(n), 1);  // a small list: serial by default
      shared.set_min_grains_per_build_thread(0);
      ASSERT_EQ(shared.build_threads(n), blocks);
      for (auto* list : {&serial, &shared}) {
        list->set_block_starts(starts);
        list->build(p, packing.box);
        // A history on every other pair, to be carried through the next build.
        for (std::size_t k = 0; k < list->pairs().size(); k += 2)
          list->pairs().tangential_stretch[k] = 1.0 + static_cast<double>(list->pairs().key(k) % 977);
        list->build(p, packing.box);
      }
      EXPECT_EQ(shared.pairs().first, serial.pairs().first) << blocks << " blocks, offset " << shift;
      EXPECT_EQ(shared.pairs().second, serial.pairs().second) << blocks << " blocks, offset " << shift;
      EXPECT_EQ(shared.pairs().tangential_stretch, serial.pairs().tangential_stretch) << blocks;
      EXPECT_EQ(shared.pairs().segment_start, serial.pairs().segment_start) << blocks;
      EXPECT_EQ(shared.pairs().block_start, serial.pairs().block_start) << blocks;
      EXPECT_GT(
          std::count_if(shared.pairs().tangential_stretch.begin(), shared.pairs().tangential_stretch.end(),
                        [](double stretch) { return stretch != 0.0; }),
          0);
    }
  }
  // The grains in reverse order, permuted on 1 and on 3 threads.
  std::vector<std::uint32_t> order(n);
  for (std::uint32_t k = 0; k < n; ++k) order[k] = static_cast<std::uint32_t>(n - 1 - k);
  auto one = p, three = p;
  GrainArray scratch;
  one.permute(order, scratch, 1);
  three.permute(order, scratch, 3);
  EXPECT_EQ(three.x, one.x);
  EXPECT_EQ(three.x_nonaffine, one.x_nonaffine);
  EXPECT_EQ(three.id, one.id);
  EXPECT_EQ(one.x[0], p.x[n - 1]);
}

// Grains moved to other slots keep their contact history: renumber() follows them, so a rebuild on
// the permuted grains finds each pair's stretch again.
TEST(NeighborList, HistoryFollowsGrainsToNewSlots) {
  ShearCellParameters params;
  params.grains_x = 10;
  params.grains_y = 10;
  auto packing = random_loose_packing(params);
  auto& p = packing.particles;
  NeighborList list(params.skin);
  list.build(p, packing.box);
  ASSERT_GT(list.pairs().size(), 0u);
  std::map<std::pair<std::int64_t, std::int64_t>, double> stretch_by_ids;
  for (std::size_t k = 0; k < list.pairs().size(); ++k) {
    list.pairs().tangential_stretch[k] = 1.0 + static_cast<double>(k);
    stretch_by_ids[{p.id[list.pairs().first[k]], p.id[list.pairs().second[k]]}] =
        1.0 + static_cast<double>(k);
  }
  // Reverse the storage order.
  std::vector<std::uint32_t> order(p.size()), new_slot_of_old(p.size());
  for (std::uint32_t k = 0; k < p.size(); ++k) order[k] = static_cast<std::uint32_t>(p.size() - 1 - k);
  for (std::uint32_t k = 0; k < p.size(); ++k) new_slot_of_old[order[k]] = k;
  GrainArray scratch;
  p.permute(order, scratch);
  list.renumber(new_slot_of_old);
  list.build(p, packing.box);
  ASSERT_EQ(list.pairs().size(), stretch_by_ids.size());
  for (std::size_t k = 0; k < list.pairs().size(); ++k) {
    auto a = p.id[list.pairs().first[k]], b = p.id[list.pairs().second[k]];
    const auto it = stretch_by_ids.find({std::min(a, b), std::max(a, b)});
    ASSERT_NE(it, stretch_by_ids.end());
    EXPECT_EQ(list.pairs().tangential_stretch[k], it->second);
  }
}

// The thread balancing (thread_balance.hpp): equal blocks until something is measured; then each
// rebuild moves the blocks part of the way towards sizes proportional to each thread's speed, on
// cache-line boundaries, never below the smallest share.
TEST(ThreadBalance, BlocksFollowTheMeasuredSpeed) {
  const std::size_t n = 10000;
  EXPECT_EQ(balanced_block_starts({}, {0.0, 0.0}, n), equal_block_starts(n, 2));
  EXPECT_EQ(balanced_block_starts({0, 5000, n}, {1.0, 0.0}, n), equal_block_starts(n, 2));
  EXPECT_EQ(balanced_block_starts({0, 5000, 9000}, {1.0, 1.0}, n), equal_block_starts(n, 2))
      << "starts for another grain count";
  EXPECT_EQ(balanced_block_starts({0, 5000, n}, {1.0, 1.0}, n), equal_block_starts(n, 2))
      << "equal speeds keep equal blocks";
  // Thread 1 takes twice as long for the same grains: the balance would give it a third; half way
  // from a half, 5/12 of the grains.
  auto starts = balanced_block_starts({0, 5000, n}, {1.0, 2.0}, n);
  ASSERT_EQ(starts.size(), 3u);
  EXPECT_EQ(starts[1] % block_alignment, 0u);
  EXPECT_NEAR(static_cast<double>(n - starts[1]) / n, 5.0 / 12.0, static_cast<double>(block_alignment) / n);
  // Repeated with the same core speeds (time proportional to grains / speed), the blocks converge to it.
  for (int rebuild = 0; rebuild < 30; ++rebuild) {
    const double slow = 0.5;  // thread 1's speed relative to thread 0's
    starts = balanced_block_starts(
        starts, {static_cast<double>(starts[1]), static_cast<double>(n - starts[1]) / slow}, n);
  }
  EXPECT_NEAR(static_cast<double>(n - starts[1]) / n, 1.0 / 3.0,
              2.0 * block_alignment / static_cast<double>(n));
  // A thread that hardly ran keeps a quarter of an equal share (half way from a fifth would be a tenth).
  starts = balanced_block_starts({0, 8000, n}, {1.0, 1e6}, n);
  EXPECT_NEAR(static_cast<double>(n - starts[1]) / n, min_block_share / 2.0, 0.01);
  // Three threads: ascending, from 0 to n.
  starts = balanced_block_starts(equal_block_starts(n, 3), {1.0, 3.0, 2.0}, n);
  ASSERT_EQ(starts.size(), 4u);
  EXPECT_EQ(starts.front(), 0u);
  EXPECT_EQ(starts.back(), n);
  EXPECT_TRUE(std::is_sorted(starts.begin(), starts.end()));
  EXPECT_GT(starts[1] - starts[0], starts[3] - starts[2]);
  EXPECT_GT(starts[3] - starts[2], starts[2] - starts[1]);
}

// Block boundaries are multiples of block_alignment grains so that no cache line of a per-grain array
// holds two threads' grains; that holds only if every array starts on a line, after a resize and after
// the reorder's permutation (which swaps each array with the scratch array) alike.
TEST(ThreadBalance, GrainArraysStartOnACacheLine) {
  constexpr std::uintptr_t line = 64;
  static_assert(block_alignment * sizeof(double) == line, "a block boundary must fall on a cache line");
  Particles p;
  const auto all_aligned = [&](Particles& grains) {
    bool aligned = true;
    grains.for_each_array(
        [&](GrainArray& v) { aligned = aligned && reinterpret_cast<std::uintptr_t>(v.data()) % line == 0; });
    return aligned;
  };
  for (const std::size_t n : {1u, 7u, 1000u, 12345u}) {
    p.resize(n);
    EXPECT_TRUE(all_aligned(p)) << n << " grains, after resize";
    std::vector<std::uint32_t> order(n);
    for (std::uint32_t k = 0; k < n; ++k) order[k] = static_cast<std::uint32_t>(n - 1 - k);
    GrainArray scratch;
    p.permute(order, scratch);
    EXPECT_TRUE(all_aligned(p)) << n << " grains, after permute";
    EXPECT_EQ(p.id.front(), static_cast<std::int64_t>(n - 1));
  }
}

// The tiled step's plan (tile_plan.hpp): the tiles cover each block in order, a tile's pairs are the
// block's own pairs whose first grain is in it, its drift reaches past each of their second grains
// and never goes back, and the deferred runs hold exactly the grains of crossing pairs, under their
// block; the window (the span a force ring must hold) is the widest of the tiles' spans from their first
// grain to their drift. Checked on equal and uneven blocks and on tiles smaller and larger than a block.
TEST(TilePlan, TilesCoverTheBlocksAndDeferTheCrossingGrains) {
  ShearCellParameters params;
  params.grains_x = 24;
  params.grains_y = 20;
  const auto packing = random_loose_packing(params);
  const std::size_t n = packing.particles.size();
  for (const auto& starts :
       std::vector<std::vector<std::size_t>>{{0, n}, equal_block_starts(n, 3), {0, 8, n}}) {
    const int blocks = static_cast<int>(starts.size()) - 1;
    const NeighborList list = grouped_list(packing, starts);
    const auto& pairs = list.pairs();
    for (const std::size_t tile_grains : {std::size_t{7}, std::size_t{64}, n}) {
      const auto plan = plan_tiles(pairs, tile_grains);
      ASSERT_EQ(plan.tiles.size(), static_cast<std::size_t>(blocks));
      std::set<std::uint32_t> deferred;
      std::size_t widest = 0;
      for (int b = 0; b < blocks; ++b) {
        std::size_t grain = pairs.block_begin(b), pair = pairs.segment_begin(b), drift = grain;
        for (const auto& tile : plan.tiles[static_cast<std::size_t>(b)]) {
          EXPECT_EQ(tile.grain_begin, grain);
          EXPECT_LE(tile.grain_end - tile.grain_begin, tile_grains);
          EXPECT_EQ(tile.pair_begin, pair);
          for (std::size_t k = tile.pair_begin; k < tile.pair_end; ++k) {
            EXPECT_GE(pairs.first[k], tile.grain_begin);
            EXPECT_LT(pairs.first[k], tile.grain_end);
            EXPECT_LT(pairs.second[k], tile.drift_until);
          }
          EXPECT_GE(tile.drift_until, std::max(drift, tile.grain_end));
          widest = std::max(widest, tile.drift_until - tile.grain_begin);
          grain = tile.grain_end, pair = tile.pair_end, drift = tile.drift_until;
        }
        EXPECT_EQ(grain, pairs.block_end(b));
        EXPECT_EQ(pair, pairs.segment_end(b));
        const auto& runs = plan.deferred[static_cast<std::size_t>(b)];
        for (std::size_t r = 0; r < runs.size(); ++r) {
          const auto& run = runs[r];
          EXPECT_LT(run.begin, run.end);
          if (r > 0) {
            EXPECT_GT(run.begin, runs[r - 1].end);  // ascending, adjacent runs merged
          }
          EXPECT_GE(run.begin, pairs.block_begin(b));
          EXPECT_LE(run.end, pairs.block_end(b));
          for (std::size_t slot = run.begin; slot < run.end; ++slot)
            deferred.insert(static_cast<std::uint32_t>(slot));
        }
      }
      std::set<std::uint32_t> crossing;
      for (std::size_t k = pairs.segment_begin(blocks); k < pairs.segment_end(blocks); ++k) {
        crossing.insert(pairs.first[k]);
        crossing.insert(pairs.second[k]);
      }
      EXPECT_FALSE(crossing.empty());  // the sheared boundary's pairs, even on one block
      EXPECT_EQ(deferred, crossing) << blocks << " blocks, tiles of " << tile_grains;
      EXPECT_EQ(plan.window, widest) << blocks << " blocks, tiles of " << tile_grains;
    }
  }
}

// The touching pairs' compaction (pair_forces.cpp: 16 flags at a time on AVX-512, one at a time after):
// the indices of the set flags, in order, for every length around the group of 16 and every density
// of set flags, against a plain loop. Sentinels after the n entries must stay untouched.
TEST(PairLoop, CompactionListsTheFlaggedIndicesInOrder) {
  std::mt19937 random(20261225);
  constexpr std::uint32_t sentinel = 0xdeadbeef, first_index = 1000;
  for (double density : {0.0, 0.05, 0.5, 0.95, 1.0})
    for (std::size_t n : {0, 1, 15, 16, 17, 31, 32, 33, 100, 512}) {
      std::bernoulli_distribution set(density);
      std::vector<std::uint32_t> flags(n), expected;
      for (std::size_t k = 0; k < n; ++k) {
        flags[k] = set(random) ? 1 : 0;
        if (flags[k]) expected.push_back(first_index + static_cast<std::uint32_t>(k));
      }
      std::vector<std::uint32_t> indices(n + 4, sentinel);
      const std::size_t count = detail::compact_flagged(flags.data(), n, first_index, indices.data());
      ASSERT_EQ(count, expected.size()) << "n " << n << ", density " << density;
      EXPECT_TRUE(std::equal(expected.begin(), expected.end(), indices.begin())) << "n " << n;
      for (std::size_t k = n; k < n + 4; ++k) EXPECT_EQ(indices[k], sentinel) << "n " << n;
    }
}
