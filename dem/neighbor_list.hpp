#pragma once
// Verlet pair list built from a cell list that is correct across the sheared Lees–Edwards boundary
// (the top row of cells sees the bottom row shifted by Δx, so it needs a 4-cell-wide stencil).
// Contact history (the Cundall–Strack stretch) lives in the list, one value per pair, and is carried
// across rebuilds by matching pairs of storage slots (renumber() follows grains that moved slot).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/box.hpp"
#include "dem/particles.hpp"

namespace granmix::dem {

// The pairs, grouped for threads: with B grain blocks (slots [block_start[b], block_start[b+1]), the
// blocks the integrator's threads own), segment b < B holds the pairs with both grains in block b, and
// segment B the pairs that cross blocks or whose slots lie more than half the grain count apart (with
// the grains in cell order, those that meet across the sheared y boundary): thread b then writes the
// forces of segment b straight into its own grains, and only the short crossing segment is shared; and
// a sweep that evaluates a block's own pairs tile by tile behind its drift (ShearCell's tiled step) need
// run only a few cell rows ahead of the pairs. Within a segment the pairs are sorted by
// (first, second), so the pair loop walks memory in order; merged, the segments give the list in that
// order whatever the blocks (merge_sorted_streams; ShearCell::for_each_contact).
// Whether a pair goes to the crossing segment although both grains are in one block (PairList).
inline bool far_in_storage(std::uint32_t first, std::uint32_t second, std::size_t grains) {
  return 2 * static_cast<std::size_t>(second - first) > grains;
}

// Pair key: slots are < 2^32 (validated grain counts are far below), smaller slot in the high half,
// so sorted keys walk the first grain in storage order.
inline std::uint64_t pair_key(std::uint32_t slot_a, std::uint32_t slot_b) {
  const auto lo = static_cast<std::uint64_t>(std::min(slot_a, slot_b));
  const auto hi = static_cast<std::uint64_t>(std::max(slot_a, slot_b));
  return (lo << 32) | hi;
}

// One per-pair array, on the grains' storage (grain_storage.hpp: aligned, staggered, on huge pages when
// large): at 10⁶ grains the list's three arrays (~50 MB) stream every step like the grains' own. What it
// gave there was 0.5%, within the noise (docs/dem-validation.md, 2026-12-24).
template <class T>
using PairArray = std::vector<T, GrainStorageAllocator<T>>;

struct PairList {
  PairArray<std::uint32_t> first;        // storage slot of one grain
  PairArray<std::uint32_t> second;       // storage slot of the other, larger than first
  PairArray<double> tangential_stretch;  // ξ [d] for pairs in contact, 0 otherwise
  std::vector<std::size_t>
      segment_start;                     // B + 2 entries: segment s is [segment_start[s], segment_start[s+1])
  std::vector<std::size_t> block_start;  // B + 1 grain slots: block b is [block_start[b], block_start[b+1])
  // 2B entries: thread t evaluates the crossing pairs [crossing_share[2t], crossing_share[2t+1]), a
  // range of the crossing segment (share_crossing_pairs says which).
  std::vector<std::size_t> crossing_share;
  std::size_t size() const { return first.size(); }
  int blocks() const { return static_cast<int>(segment_start.size()) - 2; }
  std::size_t segment_begin(int segment) const { return segment_start[static_cast<std::size_t>(segment)]; }
  std::size_t segment_end(int segment) const { return segment_start[static_cast<std::size_t>(segment) + 1]; }
  std::size_t block_begin(int block) const { return block_start[static_cast<std::size_t>(block)]; }
  std::size_t block_end(int block) const { return block_start[static_cast<std::size_t>(block) + 1]; }
  std::size_t crossing_share_begin(int t) const { return crossing_share[2 * static_cast<std::size_t>(t)]; }
  std::size_t crossing_share_end(int t) const { return crossing_share[2 * static_cast<std::size_t>(t) + 1]; }
  // The pair's place in (first, second) order, the list's order before it was grouped.
  std::uint64_t key(std::size_t k) const { return pair_key(first[k], second[k]); }
};

// Which thread evaluates which crossing pairs: the thread of the block that precedes, in storage order, the
// edge a pair crosses. Across the edge between blocks a and a + 1 that is block a's thread, whose own sweeps
// over the grain arrays end at that edge, and the host's prefetchers carry them on into block a + 1's first
// lines anyway; across the periodic edge (the pairs far apart in storage: block 0's bottom rows with the top
// block's top rows) it is the top block's thread. The other grain of each pair then comes from one core to
// another once a step, as before, but no core also takes lines of another block that it never uses: on the
// 10⁴-grain cell on 2 threads the periodic edge's pairs were block 0's thread's and the middle edge's block
// 1's, and three block edges paid for lines moved between the cores where two need to; shared by edge, the
// step is ~2% faster where a line takes ~200 ns from core to core, the same where it takes 50–80 ns
// (docs/dem-validation.md, 2026-12-25, 14:50–16:20 UTC). Each thread gets one edge's pairs, about an equal
// share. The crossing segment is sorted by first grain, the far pairs (whose first grain is in the bottom
// rows) first; when it does not split that way (blocks thinner than the list's range), the threads share it
// evenly by count instead. Which thread evaluates a pair never changes a result (the sums are exact). Sets
// pairs.crossing_share from its grouping (group_by_blocks calls it after every build and restore).
void share_crossing_pairs(PairList& pairs, std::size_t grains);

// The B + 1 block starts of `blocks` equal grain blocks over n grains.
inline std::vector<std::size_t> equal_block_starts(std::size_t n, int blocks) {
  const auto count = static_cast<std::size_t>(blocks);
  std::vector<std::size_t> starts(count + 1);
  for (std::size_t b = 0; b <= count; ++b) starts[b] = n * b / count;
  return starts;
}

// Visits the items of `streams` sequences, each sorted by key(s, c) (c = 0 .. size(s) − 1, distinct keys
// throughout), as one sequence in key order: visit(s, c). A merge over a few streams, for the sampled
// sums over pairs whose result must not depend on how the pairs were split among threads.
template <class Size, class Key, class Visit>
void merge_sorted_streams(int streams, const Size& size, const Key& key, const Visit& visit) {
  std::vector<std::size_t> next(static_cast<std::size_t>(streams), 0);
  for (;;) {
    int best = -1;
    std::uint64_t best_key = 0;
    for (int s = 0; s < streams; ++s) {
      const std::size_t c = next[static_cast<std::size_t>(s)];
      if (c >= size(s)) continue;
      const std::uint64_t k = key(s, c);
      if (best < 0 || k < best_key) best = s, best_key = k;
    }
    if (best < 0) return;
    visit(best, next[static_cast<std::size_t>(best)]++);
  }
}

enum class PairSearch { cell_list, brute_force };

// A list build is shared among the blocks' threads from this many grains per thread (build_threads):
// the 10⁴-grain cell's build takes ~1.3 ms, ~13 parallel regions ~40 µs on 2 threads.
inline constexpr std::size_t default_min_grains_per_build_thread = 2048;

class NeighborList {
 public:
  // `blocks`: grain blocks the pairs are grouped by (the number of threads; PairList), and the threads
  // a build runs on (from outside any parallel region; the list is the same for any count). `reach`:
  // how far beyond contact the law still acts [d] (interaction_reach; the list covers it on top of the
  // skin).
  explicit NeighborList(double skin, int blocks = 1, double reach = 0.0)
      : skin_(skin), reach_(reach), blocks_(blocks) {}

  // Rebuilds the list: every pair whose minimum-image centre distance is below R_i + R_j + reach + skin,
  // once, grouped by grain block and sorted by (slot_i, slot_j) within each group (PairList). History
  // of pairs present before is kept; new pairs start at 0.
  // The cell list is used when the cell holds at least 4×3 cells of the largest cutoff; smaller cells
  // fall back to the O(N²) search (both give the same list; `search` forces one, for tests).
  void build(const Particles& particles, const LeesEdwardsBox& box);
  void build(const Particles& particles, const LeesEdwardsBox& box, PairSearch search);

  const PairList& pairs() const { return pairs_; }
  PairList& pairs() { return pairs_; }
  double skin() const { return skin_; }
  // The skin of the next build (the current list keeps the range it was built with).
  void set_skin(double skin) { skin_ = skin; }
  // Whether the current list was built (or restored) with the current skin: a list built for another
  // skin must be rebuilt before it is checked against this one.
  bool built_for_skin() const { return built_skin_ == skin_; }
  // Largest centre distance kept in the list, 2 R_max + reach + skin [d].
  double list_range() const { return list_range_; }
  std::int64_t builds() const { return builds_; }
  PairSearch last_search() const { return last_search_; }

  // The grains were moved to new slots (grain in old slot s is now in new_slot_of_old[s]): rewrites
  // the pairs, so the next build() still finds their history. The tangential stretch does not depend
  // on which grain of a pair comes first (n, t and v_j − v_i all change sign together).
  void renumber(const std::vector<std::uint32_t>& new_slot_of_old);

  // For checkpoints: restore a list exactly as saved (its block groups are recomputed over equal
  // blocks).
  void restore(PairList pairs, double list_range, std::int64_t builds, std::size_t grains);

  // The threads a build over `grains` grains runs on: the blocks, once they have at least
  // min_grains_per_build_thread grains per block on average (below that a thread's share costs less than the
  // parallel regions' forks and barriers, which, when the machine runs more threads than it has cores, can
  // take a scheduler time slice each), else 1.
  int build_threads(std::size_t grains) const {
    return blocks_ > 1 && grains >= min_grains_per_build_thread_ * static_cast<std::size_t>(blocks_) ? blocks_
                                                                                                     : 1;
  }
  // For tests: share the builds of small lists too (0: always).
  void set_min_grains_per_build_thread(std::size_t grains) { min_grains_per_build_thread_ = grains; }

  // The grain blocks the next build (or restore) groups the pairs by: B + 1 ascending slots from 0 to
  // the grain count (ShearCell moves them to balance its threads). Ignored, for equal blocks, when they
  // do not fit the grains at that build.
  void set_block_starts(std::vector<std::size_t> starts) { block_starts_ = std::move(starts); }

 private:
  void group_by_blocks(std::size_t grains);

  std::vector<std::size_t> block_starts_;

  double skin_;
  double built_skin_ = skin_;  // the skin of the current list's build (or restore)
  double reach_ = 0.0;
  int blocks_ = 1;
  std::size_t min_grains_per_build_thread_ = default_min_grains_per_build_thread;
  double list_range_ = 0.0;
  std::int64_t builds_ = 0;
  PairSearch last_search_ = PairSearch::cell_list;
  PairList pairs_;
  PairList spare_pairs_;             // buffers the next build and grouping write into (then swapped in)
  std::vector<std::uint64_t> keys_;  // the new list's keys, sorted
  std::vector<std::vector<std::uint64_t>> thread_keys_;  // the cell search's keys, thread by thread
  std::vector<std::uint32_t> first_start_;  // the sorts' scratch: where each first grain's pairs begin
  std::vector<std::uint32_t> sort_counts_;  // stable_counting_sort's per-thread counters
  std::vector<std::uint32_t> segment_of_,
      segment_start_;  // group_by_blocks: each pair's segment, their starts
  std::vector<std::pair<std::uint64_t, double>> unsorted_contacts_, old_contacts_;
  std::vector<std::uint32_t> cell_start_, cell_members_, cell_of_;
  std::vector<double> member_x_, member_y_, member_radius_;  // the cell members' coordinates, in member order
};

}  // namespace granmix::dem
