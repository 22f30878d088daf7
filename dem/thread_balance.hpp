#pragma once
// Grain blocks sized to the threads' measured speed (issue 14). A static split into equal blocks waits
// for the slowest core at every barrier; on a shared or hybrid machine one core may run the same work
// 30-50% slower than another (docs/dem-validation.md#speed), and then the faster thread idles that
// long every step. So at each list rebuild the blocks move towards sizes proportional to each thread's
// speed since the last rebuild (grains per second of its work between waits), as LAMMPS's `balance`
// weights domains by time. The step's sums are exact (to_force_quantum), so the blocks change only the
// speed, never the trajectory.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "dem/neighbor_list.hpp"

namespace granmix::dem {

// Block boundaries are multiples of this many grains (a 64-byte cache line of doubles), so two threads
// never write one line of a per-grain array.
inline constexpr std::size_t block_alignment = 8;
// Each rebuild moves the blocks this fraction of the way to the measured balance: the time of ~300
// steps is noisy, and a full move would make the blocks oscillate.
inline constexpr double balance_relaxation = 0.5;
// No block shrinks below this fraction of an equal share, so a core that was briefly taken away (the
// host's load) still gets work to be measured on.
inline constexpr double min_block_share = 0.25;

// The block starts (B + 1 slots from 0 to `grains`) for the next list, from the current starts and each
// block's thread time at work since they were set [s]. Equal blocks when nothing was measured yet
// (busy_seconds empty or zero) or the grain count changed.
inline std::vector<std::size_t> balanced_block_starts(const std::vector<std::size_t>& starts,
                                                      const std::vector<double>& busy_seconds,
                                                      std::size_t grains) {
  const std::size_t blocks = busy_seconds.size();
  const auto equal = equal_block_starts(grains, static_cast<int>(std::max<std::size_t>(blocks, 1)));
  const bool measured =
      blocks > 1 && starts.size() == blocks + 1 && starts.back() == grains &&
      std::all_of(busy_seconds.begin(), busy_seconds.end(), [](double s) { return s > 0.0; });
  if (!measured) return equal;
  std::vector<double> share(blocks);
  double speed_sum = 0.0;
  for (std::size_t b = 0; b < blocks; ++b)
    speed_sum += static_cast<double>(starts[b + 1] - starts[b]) / busy_seconds[b];
  for (std::size_t b = 0; b < blocks; ++b) {
    const double now = static_cast<double>(starts[b + 1] - starts[b]) / static_cast<double>(grains);
    const double balanced = static_cast<double>(starts[b + 1] - starts[b]) / busy_seconds[b] / speed_sum;
    share[b] =
        std::max(min_block_share / static_cast<double>(blocks), now + balance_relaxation * (balanced - now));
  }
  double total = 0.0;
  for (double s : share) total += s;
  std::vector<std::size_t> out(blocks + 1, 0);
  double cumulative = 0.0;
  for (std::size_t b = 1; b < blocks; ++b) {
    cumulative += share[b - 1] / total;
    const auto slot = static_cast<std::size_t>(cumulative * static_cast<double>(grains));
    out[b] = std::clamp(slot / block_alignment * block_alignment, out[b - 1], grains);
  }
  out[blocks] = grains;
  return out;
}

}  // namespace granmix::dem
