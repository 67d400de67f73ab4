// The AVX-512F kernels of ReferenceIndex::perturbedBatch (match/panel_kernels.hpp).
#include "match/panel_kernels.hpp"

#ifdef ADVPR_X86_KERNELS
#include <immintrin.h>

#include <algorithm>
#include <cstddef>

namespace advpr::panel_kernels {

__attribute__((target("avx512f"))) void accumulateAvx512(float* acc, const float* dots, const float* panel,
                                                         const int* locs, const float* deltas, int count) {
  __m512 a[16];  // 256 floats: 16 of the 32 zmm registers
#pragma GCC unroll 16
  for (int i = 0; i < 16; ++i) a[i] = _mm512_loadu_ps(dots + 16 * i);
  for (int t = 0; t < count; ++t) {
    const float* row = panel + static_cast<std::ptrdiff_t>(locs[t]) * kWidth;
    const __m512 d = _mm512_set1_ps(deltas[t]);
#pragma GCC unroll 16
    for (int i = 0; i < 16; ++i) a[i] = _mm512_add_ps(a[i], _mm512_mul_ps(d, _mm512_loadu_ps(row + 16 * i)));
  }
#pragma GCC unroll 16
  for (int i = 0; i < 16; ++i) _mm512_storeu_ps(acc + 16 * i, a[i]);
}

__attribute__((target("avx512f"))) void keysAvx512(float* keys, const float* acc, int n, const PanelKeys& p,
                                                   float bound, std::uint64_t* below) {
  const __m512 two = _mm512_set1_ps(2.f), one = _mm512_set1_ps(1.f), zero = _mm512_setzero_ps();
  const __m512 sqnorm = _mm512_set1_ps(p.sqnorm), qnorm = _mm512_set1_ps(p.qnorm), limit = _mm512_set1_ps(bound);
  for (int w = 0; w < kWidth / 64; ++w) below[w] = 0;
  for (int i = 0; i < kWidth / 16; ++i) {
    const __m512 a = _mm512_loadu_ps(acc + 16 * i);
    __m512 key;
    if (p.euclidean) {
      key = _mm512_add_ps(_mm512_sub_ps(sqnorm, _mm512_mul_ps(two, a)), _mm512_loadu_ps(p.ref_sqnorm + 16 * i));
    } else {
      const __m512 denom = _mm512_mul_ps(qnorm, _mm512_loadu_ps(p.ref_norm + 16 * i));
      const __mmask16 positive = _mm512_cmp_ps_mask(denom, zero, _CMP_GT_OQ);
      key = _mm512_sub_ps(one, _mm512_mask_blend_ps(positive, zero, _mm512_div_ps(a, denom)));  // kCosineRule
    }
    _mm512_storeu_ps(keys + 16 * i, key);
    const unsigned hits = _mm512_cmp_ps_mask(key, limit, _CMP_LT_OQ) & validLanes(16 * i, n, 16);
    below[i / 4] |= std::uint64_t{hits} << (16 * (i % 4));
  }
}

}  // namespace advpr::panel_kernels
#endif
