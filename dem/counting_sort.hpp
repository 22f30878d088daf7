#pragma once
// Work shared among the cell's threads: on_threads, which runs a team (the step's regions too), and the
// list rebuild's sorts, a stable counting sort whose result does not depend on how many threads ran it. On 2
// threads the rebuild ran on one thread while the other waited (6.6–7.6% of a 10⁴-grain cell's wall time,
// docs/dem-validation.md); these let both work on it. Include only where OpenMP is wanted. Each call opens
// its own parallel region and needs the team it asks for: call from outside any region (a region nested in
// another gets one thread, and then the chunks of the others would never be sorted; on_threads stops the
// program rather than let that happen).
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <thread>
#include <utility>
#include <vector>

namespace granmix::dem {

// Waits until `flag` holds `generation` (acquire: what its writer did before its release store is then
// visible): a point-to-point wait between two threads of a team, where a barrier would also make the
// writer wait. Spins, pausing, as a barrier would; then yields, so that a team with more threads than
// the machine has cores (the unit suite runs two tests at once) lets the writer run.
inline void wait_for_generation(const std::atomic<std::uint64_t>& flag, std::uint64_t generation) {
  constexpr int spins_before_yield = 256;  // a few µs of pauses: a step's usual imbalance
  for (int spin = 0; flag.load(std::memory_order_acquire) != generation; ++spin) {
    if (spin < spins_before_yield) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    } else {
      std::this_thread::yield();
    }
  }
}

// body(t) for t = 0 .. threads − 1 on a team of `threads` (one parallel region), or body(0) on the calling
// thread for one outside any region: inside a region, even of one thread, the compiler reaches every
// shared variable through a pointer, which made the one-thread build ~10% slower. (Inside an enclosing
// region one thread still gets a region of its own, so that the barriers in `body` bind to it.) An
// exception thrown by body is rethrown after the region (the first one, by thread) when body has no
// barrier after the throw; one that passed a barrier would leave the other threads waiting there, so
// bodies with barriers must not throw.
template <class Body>
void on_threads(int threads, const Body& body) {
  if (threads <= 1 && !omp_in_parallel()) {
    body(0);
    return;
  }
  std::vector<std::exception_ptr> failed(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
    if (omp_get_num_threads() != threads) {
      // Internal error: OMP_DYNAMIC, OMP_THREAD_LIMIT or a nested call gave a smaller team.
#pragma omp single
      std::fprintf(stderr, "granmix: internal error: an OpenMP team of %d threads where %d were asked\n",
                   omp_get_num_threads(), threads);
      std::abort();
    }
    const int t = omp_get_thread_num();
    try {
      body(t);
    } catch (...) {
      failed[static_cast<std::size_t>(t)] = std::current_exception();
    }
  }
  for (const auto& failure : failed)
    if (failure) std::rethrow_exception(failure);
}

// The first and one past the last item of chunk `t` of `threads` contiguous chunks of `count` items.
inline std::size_t chunk_begin(std::size_t count, int threads, int t) {
  return count * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
}

// f(k) for k = 0 .. count − 1, thread t (on_threads) taking chunk t of the items.
template <class F>
void for_each_on_threads(std::size_t count, int threads, const F& f) {
  on_threads(threads, [&](int t) {
    const std::size_t end = chunk_begin(count, threads, t + 1);
    for (std::size_t k = chunk_begin(count, threads, t); k < end; ++k) f(k);
  });
}

// Stable counting sort of items in `threads` chunks (chunk t: items 0 .. chunk_items(t) − 1, in that
// order, chunk after chunk) by bucket_of(t, i) ∈ [0, buckets): place(t, i, to) is called once for each
// item with its position in the sorted order, and bucket_start (buckets + 1 entries) ends holding where
// each bucket begins. Thread t counts and places chunk t; within a bucket chunk t's items come before
// chunk t + 1's, so every position is the one of the serial sort of the chunks one after the other.
// `counts` is reused scratch (threads × ~buckets counters).
template <class ChunkItems, class BucketOf, class Place>
void stable_counting_sort_chunks(int threads, const ChunkItems& chunk_items, std::size_t buckets,
                                 std::vector<std::uint32_t>& counts, std::vector<std::uint32_t>& bucket_start,
                                 const BucketOf& bucket_of, const Place& place) {
  // Each thread's counters a cache line apart from the next thread's (64 B of padding): with a few
  // buckets (group_by_blocks sorts into B + 1) they would otherwise share a line that both threads
  // write at every item.
  constexpr std::size_t line = 64 / sizeof(std::uint32_t);
  const std::size_t stride = (buckets + line - 1) / line * line + line;
  counts.resize(static_cast<std::size_t>(threads) * stride);
  bucket_start.resize(buckets + 1);
  std::vector<std::uint32_t> range_items(static_cast<std::size_t>(threads) + 1, 0);
  on_threads(threads, [&](int t) {
    std::uint32_t* mine = counts.data() + static_cast<std::size_t>(t) * stride;
    std::fill(mine, mine + buckets, 0u);
    const std::size_t items = chunk_items(t);
    for (std::size_t i = 0; i < items; ++i) ++mine[bucket_of(t, i)];
    // The starts, bucket by bucket and chunk by chunk (each chunk's counter becomes where its first
    // item goes), as a two-level scan: thread t first counts the items of buckets range t, then, past
    // the ranges before it, walks that range.
    const std::size_t first_bucket = chunk_begin(buckets, threads, t);
    const std::size_t last_bucket = chunk_begin(buckets, threads, t + 1);
#pragma omp barrier
    std::uint32_t in_range = 0;
    for (int s = 0; s < threads; ++s) {
      const std::uint32_t* theirs = counts.data() + static_cast<std::size_t>(s) * stride;
      for (std::size_t c = first_bucket; c < last_bucket; ++c) in_range += theirs[c];
    }
    range_items[static_cast<std::size_t>(t) + 1] = in_range;
#pragma omp barrier
    std::uint32_t next = 0;
    for (int u = 0; u <= t; ++u) next += range_items[static_cast<std::size_t>(u)];
    for (std::size_t c = first_bucket; c < last_bucket; ++c) {
      bucket_start[c] = next;
      for (int s = 0; s < threads; ++s) {
        std::uint32_t& slot = counts[static_cast<std::size_t>(s) * stride + c];
        const std::uint32_t in_bucket = slot;
        slot = next;
        next += in_bucket;
      }
    }
    if (t == threads - 1) bucket_start[buckets] = next;
#pragma omp barrier
    for (std::size_t i = 0; i < items; ++i) place(t, i, mine[bucket_of(t, i)]++);
  });
}

// The same for items 0 .. count − 1 split into `threads` equal chunks: bucket_of(k), place(k, to).
template <class BucketOf, class Place>
void stable_counting_sort(std::size_t count, std::size_t buckets, int threads,
                          std::vector<std::uint32_t>& counts, std::vector<std::uint32_t>& bucket_start,
                          const BucketOf& bucket_of, const Place& place) {
  // (The chunks' first items computed once: a division per item made the sort 1.2–1.5× slower.)
  std::vector<std::size_t> begin(static_cast<std::size_t>(threads) + 1);
  for (int t = 0; t <= threads; ++t) begin[static_cast<std::size_t>(t)] = chunk_begin(count, threads, t);
  const std::size_t* first = begin.data();
  stable_counting_sort_chunks(
      threads, [&](int t) { return first[t + 1] - first[t]; }, buckets, counts, bucket_start,
      [&](int t, std::size_t i) { return bucket_of(first[t] + i); },
      [&](int t, std::size_t i, std::uint32_t to) { place(first[t] + i, to); });
}

// The items of each first grain g, [first_start[g], first_start[g + 1]) (a few), sorted by key_of by
// insertion, the grains split among `threads`.
template <class T, class KeyOf>
void sort_each_first_grain(std::vector<T>& items, const std::vector<std::uint32_t>& first_start,
                           std::size_t grains, int threads, const KeyOf& key_of) {
  for_each_on_threads(grains, threads, [&](std::size_t g) {
    const std::size_t begin = first_start[g], end = first_start[g + 1];
    for (std::size_t k = begin + 1; k < end; ++k)
      for (std::size_t j = k; j > begin && key_of(items[j - 1]) > key_of(items[j]); --j)
        std::swap(items[j - 1], items[j]);
  });
}

}  // namespace granmix::dem
