#pragma once
// Verlet pair list built from a cell list that is correct across the sheared Lees–Edwards boundary
// (the top row of cells sees the bottom row shifted by Δx, so it needs a 4-cell-wide stencil).
// Contact history (the Cundall–Strack stretch) lives in the list, one value per pair, and is carried
// across rebuilds by matching grain-id pairs.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/box.hpp"
#include "dem/particles.hpp"

namespace granmix::dem {

struct PairList {
  std::vector<std::uint32_t> first;        // storage index of the grain with the smaller id
  std::vector<std::uint32_t> second;       // storage index of the grain with the larger id
  std::vector<double> tangential_stretch;  // ξ [d] for pairs in contact, 0 otherwise
  std::size_t size() const { return first.size(); }
};

enum class PairSearch { cell_list, brute_force };

class NeighborList {
 public:
  explicit NeighborList(double skin) : skin_(skin) {}

  // Rebuilds the list: every pair whose minimum-image centre distance is below R_i + R_j + skin,
  // once, sorted by (id_i, id_j). History of pairs present before is kept; new pairs start at 0.
  // The cell list is used when the cell holds at least 4×3 cells of the largest cutoff; smaller cells
  // fall back to the O(N²) search (both give the same list; `search` forces one, for tests).
  void build(const Particles& particles, const LeesEdwardsBox& box);
  void build(const Particles& particles, const LeesEdwardsBox& box, PairSearch search);

  const PairList& pairs() const { return pairs_; }
  PairList& pairs() { return pairs_; }
  double skin() const { return skin_; }
  // Largest centre distance kept in the list, 2 R_max + skin [d].
  double list_range() const { return list_range_; }
  std::int64_t builds() const { return builds_; }
  PairSearch last_search() const { return last_search_; }

  // For checkpoints: restore a list exactly as saved.
  void restore(PairList pairs, double list_range, std::int64_t builds) {
    pairs_ = std::move(pairs);
    list_range_ = list_range;
    builds_ = builds;
  }

 private:
  double skin_;
  double list_range_ = 0.0;
  std::int64_t builds_ = 0;
  PairSearch last_search_ = PairSearch::cell_list;
  PairList pairs_;
  std::vector<std::uint64_t> keys_, old_keys_;
  std::vector<std::uint32_t> cell_start_, cell_members_;
};

}  // namespace granmix::dem
