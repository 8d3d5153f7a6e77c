#pragma once
// Row copy with non-temporal ("streaming") stores for kernels whose output is far larger than
// the caches: the stores bypass the cache and skip the read-for-ownership of the target lines,
// which otherwise adds half again to the memory traffic of a write stream. The unaligned head
// and the tail of a row use ordinary stores. Call streaming_store_fence() once per thread after
// the last streaming store (non-temporal stores are weakly ordered).

#include <cstddef>
#include <cstdint>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace cortexflow {

template <bool nontemporal>
inline void store_row(double* __restrict target, const double* __restrict source, int length) {
  int k = 0;
  if constexpr (nontemporal) {
#if defined(__AVX512F__)
    constexpr int width = 8;
#elif defined(__AVX__)
    constexpr int width = 4;
#elif defined(__SSE2__)
    constexpr int width = 2;
#else
    constexpr int width = 0;
#endif
    if constexpr (width > 0) {
      constexpr std::uintptr_t alignment = width * sizeof(double);
      while (k < length && (reinterpret_cast<std::uintptr_t>(target + k) % alignment) != 0) {
        target[k] = source[k];
        ++k;
      }
      for (; k + width <= length; k += width) {
#if defined(__AVX512F__)
        _mm512_stream_pd(target + k, _mm512_loadu_pd(source + k));
#elif defined(__AVX__)
        _mm256_stream_pd(target + k, _mm256_loadu_pd(source + k));
#elif defined(__SSE2__)
        _mm_stream_pd(target + k, _mm_loadu_pd(source + k));
#endif
      }
    }
  }
#pragma omp simd
  for (int m = k; m < length; ++m) {
    target[m] = source[m];
  }
}

inline void streaming_store_fence() {
#if defined(__SSE2__)
  _mm_sfence();
#endif
}

} // namespace cortexflow
