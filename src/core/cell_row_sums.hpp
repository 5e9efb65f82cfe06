#pragma once
// The correlative searches' inner kernel (private to src/core): eight neighbouring candidates of
// one row scored at once with 8-bit -> 16-bit vector additions.

#include <algorithm>
#include <cstddef>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace nlocsm::detail {

// Candidates summed at once along a row: eight 16-bit sums fill one 128-bit register.
constexpr int kLanes = 8;
// 255 * 257 < 65536: the 16-bit sums are moved to 32 bits before they can overflow.
constexpr std::size_t kFlushEvery = 257;

// Sums the kLanes cells at row + offsets[k] over k < count; sums[q] += the sum of column q.
inline void sum_rows(const std::uint8_t* row, const std::ptrdiff_t* offsets, std::size_t count,
                     std::uint32_t* sums) {
  for (std::size_t k0 = 0; k0 < count; k0 += kFlushEvery) {
    const std::size_t k1 = std::min(count, k0 + kFlushEvery);
    alignas(16) std::uint16_t part[kLanes];
#if defined(__SSE2__)
    const __m128i zero = _mm_setzero_si128();
    __m128i acc = zero;
    for (std::size_t k = k0; k < k1; ++k) {
      const __m128i cells = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(row + offsets[k]));
      acc = _mm_add_epi16(acc, _mm_unpacklo_epi8(cells, zero));
    }
    _mm_store_si128(reinterpret_cast<__m128i*>(part), acc);
#else
    std::fill(part, part + kLanes, std::uint16_t{0});
    for (std::size_t k = k0; k < k1; ++k) {
      for (int q = 0; q < kLanes; ++q)
        part[q] = static_cast<std::uint16_t>(part[q] + row[offsets[k] + q]);
    }
#endif
    for (int q = 0; q < kLanes; ++q) sums[q] += part[q];
  }
}

}  // namespace nlocsm::detail
