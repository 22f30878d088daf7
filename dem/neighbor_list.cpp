#include "dem/neighbor_list.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dem/counting_sort.hpp"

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
  // pairs out of contact hold zero stretch and need not be carried. Sorted in O(pairs + grains), as the
  // new keys are (after the grains were re-sorted in space the old keys are in no order, and std::sort
  // of ~2 contacts per grain was 3% of a step at 10⁶ grains).
  const int threads = build_threads(n);
  unsorted_contacts_.clear();
  for (std::size_t k = 0; k < pairs_.size(); ++k)
    if (pairs_.tangential_stretch[k] != 0.0)
      unsorted_contacts_.emplace_back(pairs_.key(k), pairs_.tangential_stretch[k]);
  old_contacts_.resize(unsorted_contacts_.size());
  stable_counting_sort(
      unsorted_contacts_.size(), n, threads, sort_counts_, first_start_,
      [&](std::size_t k) { return static_cast<std::size_t>(unsorted_contacts_[k].first >> 32); },
      [&](std::size_t k, std::uint32_t to) { old_contacts_[to] = unsorted_contacts_[k]; });
  sort_each_first_grain(old_contacts_, first_start_, n, threads,
                        [](const std::pair<std::uint64_t, double>& contact) { return contact.first; });
  // The search's keys, thread t's in thread_keys_[t] (found[t] of them); each buffer only grows, as
  // zero-filling a fresh one was a few per cent of a build.
  thread_keys_.resize(static_cast<std::size_t>(threads));
  std::vector<std::size_t> found(static_cast<std::size_t>(threads), 0);
  const auto image = box.with_inverses();
  const double margin = reach_ + skin_;

  const int cells_x = static_cast<int>(box.length_x / list_range_);
  const int cells_y = static_cast<int>(box.length_y / list_range_);
  if (search == PairSearch::brute_force || cells_x < min_cells_x || cells_y < min_cells_y) {
    last_search_ = PairSearch::brute_force;
    auto& keys = thread_keys_[0];
    keys.clear();
    for (std::uint32_t a = 0; a < n; ++a)
      for (std::uint32_t b = a + 1; b < n; ++b)
        if (within_list_range(image, p.x[b] - p.x[a], p.y[b] - p.y[a], p.radius[a], p.radius[b], margin))
          keys.push_back(pair_key(a, b));
    found[0] = keys.size();
  } else {
    last_search_ = PairSearch::cell_list;
    const double width_x = box.length_x / cells_x;
    const double width_y = box.length_y / cells_y;
    const auto cell_count = static_cast<std::size_t>(cells_x) * static_cast<std::size_t>(cells_y);
    // Counting sort of grains into cells, with copies of their coordinates in that order: the search's
    // inner loops then read memory in sequence instead of gathering through the member list.
    cell_of_.resize(n);
    for_each_on_threads(n, threads, [&](std::size_t i) {
      const int cx = std::min(static_cast<int>(p.x[i] / width_x), cells_x - 1);
      const int cy = std::min(static_cast<int>(p.y[i] / width_y), cells_y - 1);
      cell_of_[i] = static_cast<std::uint32_t>(cy * cells_x + cx);
    });
    cell_members_.resize(n);
    member_x_.resize(n);
    member_y_.resize(n);
    member_radius_.resize(n);
    stable_counting_sort(
        n, cell_count, threads, sort_counts_, cell_start_, [&](std::size_t i) { return cell_of_[i]; },
        [&](std::size_t i, std::uint32_t m) {
          cell_members_[m] = static_cast<std::uint32_t>(i);
          member_x_[m] = p.x[i];
          member_y_[m] = p.y[i];
          member_radius_[m] = p.radius[i];
        });
    auto cell_index = [&](int cx, int cy) {
      cx %= cells_x;
      if (cx < 0) cx += cells_x;
      return static_cast<std::size_t>(cy * cells_x + cx);
    };
    const std::uint32_t* members = cell_members_.data();
    const double* mx = member_x_.data();
    const double* my = member_y_.data();
    const double* mr = member_radius_.data();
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
    // Thread t searches the cell rows from row_split[t], rows split where the member count crosses
    // t·n/B, into keys of its own, which the sort below reads in thread order.
    std::vector<int> row_split(static_cast<std::size_t>(threads) + 1, cells_y);
    for (int t = 0, cy = 0; t < threads; ++t) {
      while (cy < cells_y && cell_start_[static_cast<std::size_t>(cy) * cells_x] < chunk_begin(n, threads, t))
        ++cy;
      row_split[static_cast<std::size_t>(t)] = t == 0 ? 0 : cy;
    }
    on_threads(threads, [&](int t) {
      // Never shrunk: growing zero-fills (on one thread that was a few per cent of a build).
      std::vector<std::uint64_t>& key_buffer = thread_keys_[static_cast<std::size_t>(t)];
      const int row_begin = row_split[static_cast<std::size_t>(t)],
                row_end = row_split[static_cast<std::size_t>(t) + 1];
      const std::size_t my_grains = cell_start_[static_cast<std::size_t>(row_end) * cells_x] -
                                    cell_start_[static_cast<std::size_t>(row_begin) * cells_x];
      if (key_buffer.size() < 4 * my_grains) key_buffer.resize(4 * my_grains);  // ~2.4 pairs per grain
      std::size_t count = 0;
      // Grain a against members [b_begin, b_end), without a branch: each candidate's key is written, and
      // the count moves on only if the pair is within range (within_list_range, as the brute force).
      auto test_members = [&](std::uint32_t a, std::uint32_t b_begin, std::uint32_t b_end) {
        if (count + (b_end - b_begin) > key_buffer.size())
          key_buffer.resize(2 * (key_buffer.size() + (b_end - b_begin)));
        std::uint64_t* keys = key_buffer.data();
        const double xa = mx[a], ya = my[a], ra = mr[a];
        const std::uint32_t grain_a = members[a];
        // A local count: the keys are 64-bit like it, so writing them through a pointer would make the
        // compiler store and reload a captured count at every candidate.
        std::size_t listed = count;
        for (std::uint32_t b = b_begin; b < b_end; ++b) {
          keys[listed] = pair_key(grain_a, members[b]);
          listed += within_list_range(image, mx[b] - xa, my[b] - ya, ra, mr[b], margin);
        }
        count = listed;
      };
      for (int cy = row_begin; cy < row_end; ++cy) {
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
      found[static_cast<std::size_t>(t)] = count;
    });
  }
  // The keys in (first, second) order, in O(pairs + grains): a stable counting sort of the threads' keys
  // by first grain, then an insertion sort of each grain's few keys (~2.4 on average, a dozen at most)
  // by the second. The same order as std::sort, which took ~1.5% of a step's time at 10⁴ grains.
  std::size_t total = 0;
  for (const std::size_t count : found) total += count;
  if (total > std::numeric_limits<std::uint32_t>::max())  // the sorts count in 32 bits
    throw std::length_error("pair list of " + std::to_string(total) + " pairs: more than 2^32 - 1");
  keys_.resize(total);
  std::vector<const std::uint64_t*> chunk_keys(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t)
    chunk_keys[static_cast<std::size_t>(t)] = thread_keys_[static_cast<std::size_t>(t)].data();
  const std::uint64_t* const* chunk = chunk_keys.data();
  std::uint64_t* sorted = keys_.data();
  stable_counting_sort_chunks(
      threads, [&](int t) { return found[static_cast<std::size_t>(t)]; }, n, sort_counts_, first_start_,
      [&](int t, std::size_t i) { return static_cast<std::size_t>(chunk[t][i] >> 32); },
      [&](int t, std::size_t i, std::uint32_t to) { sorted[to] = chunk[t][i]; });
  sort_each_first_grain(keys_, first_start_, n, threads, [](std::uint64_t key) { return key; });

  // Carry history: both key lists are sorted, so one merge pass (a chunk of the keys per thread, each
  // starting where its first key falls in the old contacts) matches surviving pairs.
  // Into the spare list's buffers (resized, not zeroed: every entry is written below).
  PairList& fresh = spare_pairs_;
  fresh.first.resize(keys_.size());
  fresh.second.resize(keys_.size());
  fresh.tangential_stretch.resize(keys_.size());
  on_threads(threads, [&](int t) {
    const std::size_t begin = chunk_begin(keys_.size(), threads, t),
                      end = chunk_begin(keys_.size(), threads, t + 1);
    std::size_t old = 0;
    if (begin < end)
      old =
          static_cast<std::size_t>(std::lower_bound(old_contacts_.begin(), old_contacts_.end(), keys_[begin],
                                                    [](const std::pair<std::uint64_t, double>& contact,
                                                       std::uint64_t key) { return contact.first < key; }) -
                                   old_contacts_.begin());
    for (std::size_t k = begin; k < end; ++k) {
      fresh.first[k] = static_cast<std::uint32_t>(keys_[k] >> 32);
      fresh.second[k] = static_cast<std::uint32_t>(keys_[k] & 0xffffffffu);
      while (old < old_contacts_.size() && old_contacts_[old].first < keys_[k]) ++old;
      fresh.tangential_stretch[k] = old < old_contacts_.size() && old_contacts_[old].first == keys_[k]
                                        ? old_contacts_[old].second
                                        : 0.0;
    }
  });
  fresh.segment_start.clear();  // (until group_by_blocks: no stale groups of the spare's last list)
  fresh.block_start.clear();
  fresh.crossing_share.clear();
  std::swap(pairs_, fresh);
  group_by_blocks(n);
  built_skin_ = skin_;
  ++builds_;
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
  segment_of_.resize(count);
  const int threads = build_threads(grains);
  for_each_on_threads(count, threads, [&](std::size_t k) {
    const std::size_t a = block_of(pairs_.first[k]), b = block_of(pairs_.second[k]);
    const bool own = a == b && !far_in_storage(pairs_.first[k], pairs_.second[k], grains);
    segment_of_[k] = static_cast<std::uint32_t>(own ? a : blocks);
  });
  PairList& grouped = spare_pairs_;
  grouped.first.resize(count);
  grouped.second.resize(count);
  grouped.tangential_stretch.resize(count);
  stable_counting_sort(
      count, blocks + 1, threads, sort_counts_, segment_start_, [&](std::size_t k) { return segment_of_[k]; },
      [&](std::size_t k, std::uint32_t to) {
        grouped.first[to] = pairs_.first[k];
        grouped.second[to] = pairs_.second[k];
        grouped.tangential_stretch[to] = pairs_.tangential_stretch[k];
      });
  grouped.segment_start.assign(segment_start_.begin(), segment_start_.end());
  grouped.block_start = std::move(starts);
  std::swap(pairs_, grouped);
  share_crossing_pairs(pairs_, grains);
}

void share_crossing_pairs(PairList& pairs, std::size_t grains) {
  const int blocks = pairs.blocks();
  const auto count = static_cast<std::size_t>(blocks);
  const std::size_t begin = pairs.segment_begin(blocks), end = pairs.segment_end(blocks);
  const auto far = [&](std::size_t k) { return far_in_storage(pairs.first[k], pairs.second[k], grains); };
  std::size_t k = begin;
  while (k < end && far(k)) ++k;
  const std::size_t near_begin = k;
  // from[b]: the first near pair whose first grain is in block b or above (from[B] = end).
  std::vector<std::size_t> from(count + 1, end);
  from[0] = near_begin;
  bool by_edge = true;
  for (int b = 0; k < end && by_edge; ++k) {
    by_edge = !far(k);
    while (b + 1 < blocks && pairs.first[k] >= pairs.block_begin(b + 1))
      from[static_cast<std::size_t>(++b)] = k;
  }
  // Near pairs with their first grain in the top block would be a second range for its thread (there
  // are none when the blocks are thicker than the list's range: both grains would be in that block).
  by_edge = by_edge && from[count - 1] == end;
  pairs.crossing_share.resize(2 * count);
  const auto set = [&](int t, std::size_t from_pair, std::size_t to_pair) {
    pairs.crossing_share[2 * static_cast<std::size_t>(t)] = from_pair;
    pairs.crossing_share[2 * static_cast<std::size_t>(t) + 1] = to_pair;
  };
  if (by_edge) {
    set(blocks - 1, begin, near_begin);
    for (int b = 0; b + 1 < blocks; ++b)
      set(b, from[static_cast<std::size_t>(b)], from[static_cast<std::size_t>(b) + 1]);
  } else {
    const std::size_t n = end - begin;
    for (int t = 0; t < blocks; ++t)
      set(t, begin + n * static_cast<std::size_t>(t) / count,
          begin + n * static_cast<std::size_t>(t + 1) / count);
  }
}

void NeighborList::restore(PairList pairs, double list_range, std::int64_t builds, std::size_t grains) {
  pairs_ = std::move(pairs);
  list_range_ = list_range;
  built_skin_ = skin_;
  builds_ = builds;
  group_by_blocks(grains);
}

void NeighborList::renumber(const std::vector<std::uint32_t>& new_slot_of_old) {
  const int threads = build_threads(new_slot_of_old.size());
  for_each_on_threads(pairs_.size(), threads, [&](std::size_t k) {
    const std::uint32_t a = new_slot_of_old[pairs_.first[k]], b = new_slot_of_old[pairs_.second[k]];
    pairs_.first[k] = std::min(a, b);
    pairs_.second[k] = std::max(a, b);
  });
}

}  // namespace granmix::dem
