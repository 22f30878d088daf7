#include "dem/neighbor_list.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

namespace granmix::dem {

namespace {

// Smallest numbers of cells for which the half stencil visits each neighbouring cell pair once:
// 4 across (the shifted top row reaches 4 cells) and 3 high.
constexpr int min_cells_x = 4;
constexpr int min_cells_y = 3;

// Whether grains a and b, b − a = (dx, dy) before the minimum image, are close enough to be listed:
// centre distance below R_a + R_b + margin. The one test of both searches, so they list the same pairs.
inline bool within_list_range(const LeesEdwardsBox::WithInverses& image, double dx, double dy,
                              double radius_a, double radius_b, double margin) {
  const auto s = image.min_image(dx, dy);
  const double range = radius_a + radius_b + margin;
  return s.dx * s.dx + s.dy * s.dy < range * range;
}

}  // namespace

void NeighborList::build(const Particles& particles, const LeesEdwardsBox& box) {
  build(particles, box, PairSearch::cell_list);
}

void NeighborList::build(const Particles& p, const LeesEdwardsBox& box, PairSearch search) {
  const std::size_t n = p.size();
  const double max_radius = n ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
  list_range_ = 2.0 * max_radius + reach_ + skin_;
  if (box.length_x < 2.0 * list_range_ || box.length_y < 2.0 * list_range_)
    throw std::invalid_argument("cell of " + std::to_string(box.length_x) + " x " +
                                std::to_string(box.length_y) + " d is too small for the pair range " +
                                std::to_string(list_range_) +
                                " d (a grain would meet two images of another); use more grains");

  // The pairs of the current list that carry history (also right after a checkpoint restore), by key;
  // pairs out of contact hold zero stretch and need not be carried.
  // (Sorted in O(pairs + grains), as the new keys are: after the grains were re-sorted in space the old
  // keys are in no order, and std::sort of ~2 contacts per grain was 3% of a step at 10⁶ grains.)
  old_contacts_.clear();
  for (std::size_t k = 0; k < pairs_.size(); ++k)
    if (pairs_.tangential_stretch[k] != 0.0)
      old_contacts_.emplace_back(pairs_.key(k), pairs_.tangential_stretch[k]);
  sort_by_pair_key(old_contacts_, old_contacts_scratch_, first_start_, n,
                   [](const std::pair<std::uint64_t, double>& contact) { return contact.first; });
  keys_.clear();
  const auto image = box.with_inverses();
  const double margin = reach_ + skin_;

  const int cells_x = static_cast<int>(box.length_x / list_range_);
  const int cells_y = static_cast<int>(box.length_y / list_range_);
  if (search == PairSearch::brute_force || cells_x < min_cells_x || cells_y < min_cells_y) {
    last_search_ = PairSearch::brute_force;
    for (std::uint32_t a = 0; a < n; ++a)
      for (std::uint32_t b = a + 1; b < n; ++b)
        if (within_list_range(image, p.x[b] - p.x[a], p.y[b] - p.y[a], p.radius[a], p.radius[b], margin))
          keys_.push_back(pair_key(a, b));
  } else {
    last_search_ = PairSearch::cell_list;
    const double width_x = box.length_x / cells_x;
    const double width_y = box.length_y / cells_y;
    const auto cell_count = static_cast<std::size_t>(cells_x) * static_cast<std::size_t>(cells_y);
    // Counting sort of grains into cells, with copies of their coordinates in that order: the search's
    // inner loops then read memory in sequence instead of gathering through the member list.
    cell_of_.resize(n);
    cell_start_.assign(cell_count + 1, 0);
    for (std::uint32_t i = 0; i < n; ++i) {
      const int cx = std::min(static_cast<int>(p.x[i] / width_x), cells_x - 1);
      const int cy = std::min(static_cast<int>(p.y[i] / width_y), cells_y - 1);
      cell_of_[i] = static_cast<std::uint32_t>(cy * cells_x + cx);
      ++cell_start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < cell_count; ++c) cell_start_[c + 1] += cell_start_[c];
    cell_members_.resize(n);
    member_x_.resize(n);
    member_y_.resize(n);
    member_radius_.resize(n);
    {
      std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
      for (std::uint32_t i = 0; i < n; ++i) {
        const std::uint32_t m = fill[cell_of_[i]]++;
        cell_members_[m] = i;
        member_x_[m] = p.x[i];
        member_y_[m] = p.y[i];
        member_radius_[m] = p.radius[i];
      }
    }
    auto cell_index = [&](int cx, int cy) {
      cx %= cells_x;
      if (cx < 0) cx += cells_x;
      return static_cast<std::size_t>(cy * cells_x + cx);
    };
    keys_.resize(std::max(keys_.capacity(), 4 * n));  // room for the expected ~2.4 pairs per grain
    std::size_t count = 0;
    const std::uint32_t* members = cell_members_.data();
    const double* mx = member_x_.data();
    const double* my = member_y_.data();
    const double* mr = member_radius_.data();
    // Grain a against members [b_begin, b_end), without a branch: each candidate's key is written, and
    // the count moves on only if the pair is within range (within_list_range, as the brute force).
    auto test_members = [&](std::uint32_t a, std::uint32_t b_begin, std::uint32_t b_end) {
      if (count + (b_end - b_begin) > keys_.size()) keys_.resize(2 * (keys_.size() + (b_end - b_begin)));
      std::uint64_t* keys = keys_.data();
      const double xa = mx[a], ya = my[a], ra = mr[a];
      const std::uint32_t grain_a = members[a];
      // A local count: the keys are 64-bit like it, so writing them through a pointer would make the
      // compiler store and reload a captured count at every candidate.
      std::size_t found = count;
      for (std::uint32_t b = b_begin; b < b_end; ++b) {
        keys[found] = pair_key(grain_a, members[b]);
        found += within_list_range(image, mx[b] - xa, my[b] - ya, ra, mr[b], margin);
      }
      count = found;
    };
    // Members of cells (cx + first, cy) .. (cx + last, cy), one range when they do not wrap in x (cells
    // of a row are consecutive in member order): a grain then runs one loop of ~5 candidates instead of
    // three of ~2, whose exits the branch predictor cannot foresee.
    struct MemberRange {
      std::uint32_t begin, end;
    };
    auto row_members = [&](int cx, int cy, int first, int last, MemberRange* out) {
      if (cx + first >= 0 && cx + last < cells_x) {
        out[0] = {cell_start_[cell_index(cx + first, cy)], cell_start_[cell_index(cx + last, cy) + 1]};
        return 1;
      }
      int ranges = 0;
      for (int k = first; k <= last; ++k) {
        const std::size_t d = cell_index(cx + k, cy);
        out[ranges++] = {cell_start_[d], cell_start_[d + 1]};
      }
      return ranges;
    };
    // Top-row cells see the bottom row through the boundary, displaced by +Δx: bottom cells from
    // floor(cx − 1 − Δx/w) on, four of them, cover every image within range.
    const double offset_in_cells = box.shear_offset / width_x;
    for (int cy = 0; cy < cells_y; ++cy) {
      for (int cx = 0; cx < cells_x; ++cx) {
        const std::size_t c = cell_index(cx, cy);
        // The cell's later members and the cell to its right; then the three cells above (or, from the
        // top row, the four bottom-row cells its image faces).
        MemberRange beside[2]{}, above[4]{};
        const int beside_ranges = row_members(cx, cy, 0, 1, beside);
        const int above_ranges =
            cy + 1 < cells_y
                ? row_members(cx, cy + 1, -1, 1, above)
                : row_members(static_cast<int>(std::floor(cx - 1 - offset_in_cells)), 0, 0, 3, above);
        for (auto a = cell_start_[c]; a < cell_start_[c + 1]; ++a) {
          test_members(a, a + 1, beside[0].end);
          for (int r = 1; r < beside_ranges; ++r) test_members(a, beside[r].begin, beside[r].end);
          for (int r = 0; r < above_ranges; ++r) test_members(a, above[r].begin, above[r].end);
        }
      }
    }
    keys_.resize(count);
  }
  sort_keys_by_pair(n);

  // Carry history: both key lists are sorted, so one merge pass matches surviving pairs.
  PairList fresh;
  fresh.first.resize(keys_.size());
  fresh.second.resize(keys_.size());
  fresh.tangential_stretch.assign(keys_.size(), 0.0);
  std::size_t old = 0;
  for (std::size_t k = 0; k < keys_.size(); ++k) {
    fresh.first[k] = static_cast<std::uint32_t>(keys_[k] >> 32);
    fresh.second[k] = static_cast<std::uint32_t>(keys_[k] & 0xffffffffu);
    while (old < old_contacts_.size() && old_contacts_[old].first < keys_[k]) ++old;
    if (old < old_contacts_.size() && old_contacts_[old].first == keys_[k])
      fresh.tangential_stretch[k] = old_contacts_[old].second;
  }
  pairs_ = std::move(fresh);
  group_by_blocks(n);
  ++builds_;
}

void NeighborList::sort_keys_by_pair(std::size_t grains) {
  sort_by_pair_key(keys_, sorted_keys_, first_start_, grains, [](std::uint64_t key) { return key; });
}

void NeighborList::group_by_blocks(std::size_t grains) {
  const auto blocks = static_cast<std::size_t>(blocks_);
  const bool fits = block_starts_.size() == blocks + 1 && block_starts_.front() == 0 &&
                    block_starts_.back() == grains &&
                    std::is_sorted(block_starts_.begin(), block_starts_.end());
  std::vector<std::size_t> starts = fits ? block_starts_ : equal_block_starts(grains, blocks_);
  auto block_of = [&](std::uint32_t slot) {
    return static_cast<std::size_t>(
        std::upper_bound(starts.begin() + 1, starts.end() - 1, std::size_t{slot}) - (starts.begin() + 1));
  };
  // Stable counting sort of the pairs by segment: block b when both grains are in it (and not far apart
  // in storage), else crossing.
  const std::size_t count = pairs_.size();
  std::vector<std::uint32_t> segment(count);
  std::vector<std::size_t> start(blocks + 2, 0);
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t a = block_of(pairs_.first[k]), b = block_of(pairs_.second[k]);
    const bool own = a == b && !far_in_storage(pairs_.first[k], pairs_.second[k], grains);
    segment[k] = static_cast<std::uint32_t>(own ? a : blocks);
    ++start[segment[k] + 1];
  }
  for (std::size_t g = 0; g + 1 < start.size(); ++g) start[g + 1] += start[g];
  PairList grouped;
  grouped.first.resize(count);
  grouped.second.resize(count);
  grouped.tangential_stretch.resize(count);
  grouped.segment_start = start;
  grouped.block_start = std::move(starts);
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t to = start[segment[k]]++;
    grouped.first[to] = pairs_.first[k];
    grouped.second[to] = pairs_.second[k];
    grouped.tangential_stretch[to] = pairs_.tangential_stretch[k];
  }
  pairs_ = std::move(grouped);
}

void NeighborList::restore(PairList pairs, double list_range, std::int64_t builds, std::size_t grains) {
  pairs_ = std::move(pairs);
  list_range_ = list_range;
  builds_ = builds;
  group_by_blocks(grains);
}

void NeighborList::renumber(const std::vector<std::uint32_t>& new_slot_of_old) {
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::uint32_t a = new_slot_of_old[pairs_.first[k]], b = new_slot_of_old[pairs_.second[k]];
    pairs_.first[k] = std::min(a, b);
    pairs_.second[k] = std::max(a, b);
  }
}

}  // namespace granmix::dem
