#include "dem/tile_plan.hpp"

#include <algorithm>

namespace granmix::dem {

TilePlan plan_tiles(const PairList& pairs, std::size_t tile_grains) {
  const int blocks = pairs.blocks();
  TilePlan plan;
  plan.tiles.resize(static_cast<std::size_t>(blocks));
  plan.deferred.resize(static_cast<std::size_t>(blocks));
  const std::size_t step = std::max<std::size_t>(tile_grains, 1);
  for (int b = 0; b < blocks; ++b) {
    auto& tiles = plan.tiles[static_cast<std::size_t>(b)];
    const std::size_t block_begin = pairs.block_begin(b), block_end = pairs.block_end(b);
    std::size_t pair = pairs.segment_begin(b), drift_until = block_begin;
    for (std::size_t begin = block_begin; begin < block_end; begin += step) {
      GrainTile tile;
      tile.grain_begin = begin;
      tile.grain_end = std::min(begin + step, block_end);
      tile.pair_begin = pair;
      while (pair < pairs.segment_end(b) && pairs.first[pair] < tile.grain_end) {
        drift_until = std::max<std::size_t>(drift_until, std::size_t{pairs.second[pair]} + 1);
        ++pair;
      }
      tile.pair_end = pair;
      drift_until = std::max(drift_until, tile.grain_end);
      tile.drift_until = drift_until;
      plan.window = std::max(plan.window, drift_until - tile.grain_begin);
      tiles.push_back(tile);
    }
  }
  // Grains in crossing pairs, each under the block that owns it.
  std::vector<std::uint32_t> crossing;
  for (std::size_t k = pairs.segment_begin(blocks); k < pairs.segment_end(blocks); ++k) {
    crossing.push_back(pairs.first[k]);
    crossing.push_back(pairs.second[k]);
  }
  std::sort(crossing.begin(), crossing.end());
  crossing.erase(std::unique(crossing.begin(), crossing.end()), crossing.end());
  int b = 0;
  for (const std::uint32_t slot : crossing) {
    while (slot >= pairs.block_end(b)) ++b;
    auto& runs = plan.deferred[static_cast<std::size_t>(b)];
    if (!runs.empty() && runs.back().end == slot)
      ++runs.back().end;
    else
      runs.push_back({slot, std::size_t{slot} + 1});
  }
  return plan;
}

}  // namespace granmix::dem
