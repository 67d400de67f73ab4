// The AVX2 kernels of ReferenceIndex::perturbedBatch (match/panel_kernels.hpp).
#include "match/panel_kernels.hpp"

#ifdef ADVPR_X86_KERNELS
#include <immintrin.h>

#include <algorithm>
#include <cstddef>

namespace advpr::panel_kernels {

__attribute__((target("avx2"))) void accumulateAvx2(float* acc, const float* dots, const float* panel,
                                                    const int* locs, const float* deltas, int count) {
  for (int r = 0; r < kWidth; r += 96 > kWidth - r ? kWidth - r : 96) {
    // 96 floats (12 of the 16 ymm registers), then the remaining 64.
    const int vecs = std::min(12, (kWidth - r) / 8);
    __m256 a[12];
#pragma GCC unroll 12
    for (int i = 0; i < 12; ++i)
      if (i < vecs) a[i] = _mm256_loadu_ps(dots + r + 8 * i);
    for (int t = 0; t < count; ++t) {
      const float* row = panel + static_cast<std::ptrdiff_t>(locs[t]) * kWidth + r;
      const __m256 d = _mm256_set1_ps(deltas[t]);
#pragma GCC unroll 12
      for (int i = 0; i < 12; ++i)
        if (i < vecs) a[i] = _mm256_add_ps(a[i], _mm256_mul_ps(d, _mm256_loadu_ps(row + 8 * i)));
    }
#pragma GCC unroll 12
    for (int i = 0; i < 12; ++i)
      if (i < vecs) _mm256_storeu_ps(acc + r + 8 * i, a[i]);
  }
}
__attribute__((target("avx2"))) void keysAvx2(float* keys, const float* acc, int n, const PanelKeys& p, float bound,
                                              std::uint64_t* below) {
  const __m256 two = _mm256_set1_ps(2.f), one = _mm256_set1_ps(1.f), zero = _mm256_setzero_ps();
  const __m256 sqnorm = _mm256_set1_ps(p.sqnorm), qnorm = _mm256_set1_ps(p.qnorm), limit = _mm256_set1_ps(bound);
  for (int w = 0; w < kWidth / 64; ++w) below[w] = 0;
  for (int i = 0; i < kWidth / 8; ++i) {
    const __m256 a = _mm256_loadu_ps(acc + 8 * i);
    __m256 key;
    if (p.euclidean) {
      key = _mm256_add_ps(_mm256_sub_ps(sqnorm, _mm256_mul_ps(two, a)), _mm256_loadu_ps(p.ref_sqnorm + 8 * i));
    } else {
      const __m256 denom = _mm256_mul_ps(qnorm, _mm256_loadu_ps(p.ref_norm + 8 * i));
      const __m256 positive = _mm256_cmp_ps(denom, zero, _CMP_GT_OQ);
      key = _mm256_sub_ps(one, _mm256_blendv_ps(zero, _mm256_div_ps(a, denom), positive));  // kCosineRule
    }
    _mm256_storeu_ps(keys + 8 * i, key);
    const unsigned hits =
        static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(key, limit, _CMP_LT_OQ))) & validLanes(8 * i, n, 8);
    below[i / 8] |= std::uint64_t{hits} << (8 * (i % 8));
  }
}
}  // namespace advpr::panel_kernels
#endif
