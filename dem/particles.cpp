#include "dem/particles.hpp"

#include "dem/counting_sort.hpp"

namespace granmix::dem {

void Particles::permute(const std::vector<std::uint32_t>& order, GrainArray& scratch, int threads) {
  const std::size_t n = size();
  scratch.resize(n);
  std::vector<std::int64_t> moved_ids(n);
  // One team for all the arrays (on_threads: no parallel region at all for one thread); thread t copies
  // slots chunk t of each array, and the filled copy is swapped in once every chunk of it is written.
  on_threads(threads, [&](int t) {
    const std::size_t begin = chunk_begin(n, threads, t), end = chunk_begin(n, threads, t + 1);
    for_each_array([&](GrainArray& v) {
      for (std::size_t k = begin; k < end; ++k) scratch[k] = v[order[k]];
#pragma omp barrier
      if (t == 0) v.swap(scratch);
#pragma omp barrier
    });
    for (std::size_t k = begin; k < end; ++k) moved_ids[k] = id[order[k]];
  });
  id.swap(moved_ids);
}

}  // namespace granmix::dem
