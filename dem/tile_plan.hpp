#pragma once
// The order of the tiled step (ShearCell, issue 14): each thread sweeps its grain block in tiles of a
// few thousand grains, drifting the grains just ahead of the pairs that need them, evaluating the
// tile's pairs and kicking its grains while they are still in cache, instead of one pass over all grains,
// then one over all pairs, then another pass (each streaming the state from memory at 10⁵–10⁶ grains).
// The pairs of a block's own segment are sorted by their first grain (PairList), so a tile's pairs are
// one range of it, and their second grains lie at most a few cell rows further on (the far pairs, across
// the sheared boundary, are in the crossing segment). A grain's forces are complete once the pairs of
// its own tile are done, except for grains in crossing pairs, whose kick waits for those.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/neighbor_list.hpp"

namespace granmix::dem {

struct GrainTile {
  std::size_t grain_begin = 0, grain_end = 0;  // the tile's grains: the first grains of its pairs
  std::size_t pair_begin = 0, pair_end = 0;    // its pairs, in the block's own segment
  // The drift must have passed every grain below this slot before the tile's pairs are evaluated: past
  // each pair's second grain, at least to grain_end, never back (ascending over the block's tiles).
  std::size_t drift_until = 0;
};

struct SlotRun {
  std::size_t begin = 0, end = 0;  // consecutive grain slots [begin, end)
};

struct TilePlan {
  std::vector<std::vector<GrainTile>> tiles;  // per grain block, covering it in order
  // Per block: its grains in crossing pairs, as ascending runs of consecutive slots (with the grains in
  // cell order, mostly the first and last cell rows and the block's edges: a few runs).
  std::vector<std::vector<SlotRun>> deferred;
  // The most grain slots from a tile's first grain to where the drift has reached for its pairs: the
  // span of grains whose forces are being summed at once (ShearCell's force rings).
  std::size_t window = 0;
};

// The plan for the list `pairs`, with tiles of `tile_grains` grains.
TilePlan plan_tiles(const PairList& pairs, std::size_t tile_grains);

}  // namespace granmix::dem
