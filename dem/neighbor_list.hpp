#pragma once
// Verlet pair list built from a cell list that is correct across the sheared Lees–Edwards boundary
// (the top row of cells sees the bottom row shifted by Δx, so it needs a 4-cell-wide stencil).
// Contact history (the Cundall–Strack stretch) lives in the list, one value per pair, and is carried
// across rebuilds by matching pairs of storage slots (renumber() follows grains that moved slot).
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/box.hpp"
#include "dem/particles.hpp"

namespace granmix::dem {

// The pairs, grouped for threads: with B grain blocks (slots [n b/B, n (b+1)/B), the blocks the
// integrator's threads own), segment b < B holds the pairs with both grains in block b, and segment B
// the pairs that cross blocks. Thread b then writes the forces of segment b straight into its own
// grains, and only the short crossing segment is left for one thread afterwards. Within a segment the
// pairs are sorted by (first, second), so the pair loop walks memory in order.
struct PairList {
  std::vector<std::uint32_t> first;        // storage slot of one grain
  std::vector<std::uint32_t> second;       // storage slot of the other, larger than first
  std::vector<double> tangential_stretch;  // ξ [d] for pairs in contact, 0 otherwise
  std::vector<std::size_t>
      segment_start;  // B + 2 entries: segment s is [segment_start[s], segment_start[s+1])
  std::size_t size() const { return first.size(); }
  int blocks() const { return static_cast<int>(segment_start.size()) - 2; }
  std::size_t segment_begin(int segment) const { return segment_start[static_cast<std::size_t>(segment)]; }
  std::size_t segment_end(int segment) const { return segment_start[static_cast<std::size_t>(segment) + 1]; }
};

// First slot of grain block b of `blocks` over n grains (the integrator's threads use the same blocks).
inline std::size_t grain_block_start(std::size_t n, int blocks, int b) {
  return n * static_cast<std::size_t>(b) / static_cast<std::size_t>(blocks);
}

enum class PairSearch { cell_list, brute_force };

class NeighborList {
 public:
  // `blocks`: grain blocks the pairs are grouped by (the number of threads; PairList). `reach`: how far
  // beyond contact the law still acts [d] (interaction_reach; the list covers it on top of the skin).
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
  // Largest centre distance kept in the list, 2 R_max + reach + skin [d].
  double list_range() const { return list_range_; }
  std::int64_t builds() const { return builds_; }
  PairSearch last_search() const { return last_search_; }

  // The grains were moved to new slots (grain in old slot s is now in new_slot_of_old[s]): rewrites
  // the pairs, so the next build() still finds their history. The tangential stretch does not depend
  // on which grain of a pair comes first (n, t and v_j − v_i all change sign together).
  void renumber(const std::vector<std::uint32_t>& new_slot_of_old);

  // For checkpoints: restore a list exactly as saved (its block groups are recomputed; a list saved
  // with the same number of blocks comes back in the same order).
  void restore(PairList pairs, double list_range, std::int64_t builds, std::size_t grains);

 private:
  void group_by_blocks(std::size_t grains);

  double skin_;
  double reach_ = 0.0;
  int blocks_ = 1;
  double list_range_ = 0.0;
  std::int64_t builds_ = 0;
  PairSearch last_search_ = PairSearch::cell_list;
  PairList pairs_;
  std::vector<std::uint64_t> keys_;
  std::vector<std::pair<std::uint64_t, double>> old_contacts_;
  std::vector<std::uint32_t> cell_start_, cell_members_;
};

}  // namespace granmix::dem
