#include "dem/pair_forces.hpp"

#include <bit>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace granmix::dem::detail {

// 16 flags at a time where the machine has AVX-512: the lanes' indices compressed in a register and
// stored whole (the memory form of vpcompressd is microcoded and slow on AMD's Zen 4 and 5); the stores
// past the count are overwritten by the next group or lie beyond it, within the n entries of `indices`.
// The scalar loop's count depends on the last one (one pair per cycle at best): it took 7% of the law's
// time at 10⁴ grains (docs/dem-validation.md, 2026-12-25). Both give the same indices, in order.
std::size_t compact_flagged(const std::uint32_t* flags, std::size_t n, std::uint32_t first_index,
                            std::uint32_t* indices) {
  std::size_t count = 0, k = 0;
#if defined(__AVX512F__)
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (; k + 16 <= n; k += 16) {
    const __m512i group = _mm512_loadu_si512(flags + k);
    const __mmask16 flagged = _mm512_test_epi32_mask(group, group);
    const __m512i index = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(first_index + k)), lane);
    _mm512_storeu_si512(indices + count, _mm512_maskz_compress_epi32(flagged, index));
    count += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(flagged)));
  }
#endif
  for (; k < n; ++k) {
    indices[count] = first_index + static_cast<std::uint32_t>(k);
    count += flags[k];
  }
  return count;
}

}  // namespace granmix::dem::detail
