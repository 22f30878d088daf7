#include "dem/neighbor_list.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

namespace granmix::dem {

namespace {

// Pair key: ids are < 2^32 (validated grain counts are far below), smaller id in the high half.
std::uint64_t pair_key(std::int64_t id_a, std::int64_t id_b) {
  const auto lo = static_cast<std::uint64_t>(std::min(id_a, id_b));
  const auto hi = static_cast<std::uint64_t>(std::max(id_a, id_b));
  return (lo << 32) | hi;
}

// Smallest numbers of cells for which the half stencil visits each neighbouring cell pair once:
// 4 across (the shifted top row reaches 4 cells) and 3 high.
constexpr int min_cells_x = 4;
constexpr int min_cells_y = 3;

}  // namespace

void NeighborList::build(const Particles& particles, const LeesEdwardsBox& box) {
  build(particles, box, PairSearch::cell_list);
}

void NeighborList::build(const Particles& p, const LeesEdwardsBox& box, PairSearch search) {
  const std::size_t n = p.size();
  assert(std::all_of(p.id.begin(), p.id.end(), [&](std::int64_t id) { return p.id[static_cast<std::size_t>(id)] == id; }));
  const double max_radius = n ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
  list_range_ = 2.0 * max_radius + skin_;
  if (box.length_x < 2.0 * list_range_ || box.length_y < 2.0 * list_range_)
    throw std::invalid_argument("cell of " + std::to_string(box.length_x) + " x " + std::to_string(box.length_y) +
                                " d is too small for the pair range " + std::to_string(list_range_) +
                                " d (a grain would meet two images of another); use more grains");

  // Keys of the current list (also right after a checkpoint restore), to carry its history over.
  old_keys_.resize(pairs_.size());
  for (std::size_t k = 0; k < pairs_.size(); ++k)
    old_keys_[k] = pair_key(p.id[pairs_.first[k]], p.id[pairs_.second[k]]);
  keys_.clear();
  auto consider = [&](std::uint32_t a, std::uint32_t b) {
    const auto s = box.min_image(p.x[b] - p.x[a], p.y[b] - p.y[a]);
    const double range = p.radius[a] + p.radius[b] + skin_;
    if (s.dx * s.dx + s.dy * s.dy < range * range) keys_.push_back(pair_key(p.id[a], p.id[b]));
  };

  const int cells_x = static_cast<int>(box.length_x / list_range_);
  const int cells_y = static_cast<int>(box.length_y / list_range_);
  if (search == PairSearch::brute_force || cells_x < min_cells_x || cells_y < min_cells_y) {
    last_search_ = PairSearch::brute_force;
    for (std::uint32_t a = 0; a < n; ++a)
      for (std::uint32_t b = a + 1; b < n; ++b) consider(a, b);
  } else {
    last_search_ = PairSearch::cell_list;
    const double width_x = box.length_x / cells_x;
    const double width_y = box.length_y / cells_y;
    const auto cell_count = static_cast<std::size_t>(cells_x) * static_cast<std::size_t>(cells_y);
    // Counting sort of grains into cells.
    std::vector<std::uint32_t> cell_of(n);
    cell_start_.assign(cell_count + 1, 0);
    for (std::uint32_t i = 0; i < n; ++i) {
      const int cx = std::min(static_cast<int>(p.x[i] / width_x), cells_x - 1);
      const int cy = std::min(static_cast<int>(p.y[i] / width_y), cells_y - 1);
      cell_of[i] = static_cast<std::uint32_t>(cy * cells_x + cx);
      ++cell_start_[cell_of[i] + 1];
    }
    for (std::size_t c = 0; c < cell_count; ++c) cell_start_[c + 1] += cell_start_[c];
    cell_members_.resize(n);
    {
      std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
      for (std::uint32_t i = 0; i < n; ++i) cell_members_[fill[cell_of[i]]++] = i;
    }
    auto cell_index = [&](int cx, int cy) {
      cx %= cells_x;
      if (cx < 0) cx += cells_x;
      return static_cast<std::size_t>(cy * cells_x + cx);
    };
    auto pair_cells = [&](std::size_t c, std::size_t d) {
      for (auto ia = cell_start_[c]; ia < cell_start_[c + 1]; ++ia)
        for (auto ib = cell_start_[d]; ib < cell_start_[d + 1]; ++ib) consider(cell_members_[ia], cell_members_[ib]);
    };
    // Top-row cells see the bottom row through the boundary, displaced by +Δx: bottom cells from
    // floor(cx − 1 − Δx/w) on, four of them, cover every image within range.
    const double offset_in_cells = box.shear_offset / width_x;
    for (int cy = 0; cy < cells_y; ++cy) {
      for (int cx = 0; cx < cells_x; ++cx) {
        const std::size_t c = cell_index(cx, cy);
        for (auto ia = cell_start_[c]; ia < cell_start_[c + 1]; ++ia)
          for (auto ib = ia + 1; ib < cell_start_[c + 1]; ++ib) consider(cell_members_[ia], cell_members_[ib]);
        pair_cells(c, cell_index(cx + 1, cy));
        if (cy + 1 < cells_y) {
          for (int dx = -1; dx <= 1; ++dx) pair_cells(c, cell_index(cx + dx, cy + 1));
        } else {
          const int first_cell = static_cast<int>(std::floor(cx - 1 - offset_in_cells));
          for (int k = 0; k < 4; ++k) pair_cells(c, cell_index(first_cell + k, 0));
        }
      }
    }
  }
  std::sort(keys_.begin(), keys_.end());

  // Carry history: both key lists are sorted, so one merge pass matches surviving pairs.
  PairList fresh;
  fresh.first.resize(keys_.size());
  fresh.second.resize(keys_.size());
  fresh.tangential_stretch.assign(keys_.size(), 0.0);
  std::size_t old = 0;
  for (std::size_t k = 0; k < keys_.size(); ++k) {
    // Storage index equals id (grains are never reordered), so the key decodes to indices.
    fresh.first[k] = static_cast<std::uint32_t>(keys_[k] >> 32);
    fresh.second[k] = static_cast<std::uint32_t>(keys_[k] & 0xffffffffu);
    while (old < old_keys_.size() && old_keys_[old] < keys_[k]) ++old;
    if (old < old_keys_.size() && old_keys_[old] == keys_[k]) fresh.tangential_stretch[k] = pairs_.tangential_stretch[old];
  }
  pairs_ = std::move(fresh);
  ++builds_;
}

}  // namespace granmix::dem
