// ReferenceIndex::perturbedBatch: the paradigm's hot loop. Every attacked query of a
// trial is re-scored against one panel of kPanelWidth references before the
// next panel is read, so the panel (D x 256 floats, 512 KiB at 512-d: it
// stays in L2) comes from memory once per batch instead of once per query.
//
// Bit-identity with ReferenceIndex::perturbed: each reference's dot product is the
// clean one plus delta * value for the changed locations in the order given,
// every product and sum rounded on its own (this file is compiled with
// -ffp-contract=off and the kernels use separate multiply and add: no fused
// multiply-add even where the ISA has one), and the ranking keys are formed
// with the same operations in the same order. Vector width does not change
// element-wise IEEE results, so the AVX-512, AVX2 and portable kernels agree
// with each other and with the reference path (tested).
#include <advpr/error.hpp>

#include "match/reference_index.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#define ADVPR_X86_KERNELS 1
#include <immintrin.h>
#endif

namespace advpr {

namespace {

constexpr int kWidth = ReferenceIndex::kPanelWidth;

// acc[0, 256) = dots + sum over t of deltas[t] * panel[locs[t] * 256 + ...],
// location by location in the given order. The partial sums stay in
// registers across locations; each location reads 1 KiB of the panel.
using AccumulateKernel = void (*)(float* acc, const float* dots, const float* panel, const int* locs,
                                  const float* deltas, int count);

// Four floats as one value (GCC/Clang vector extension): an SSE2 register on
// x86-64, a NEON one on ARM.
typedef float V4 __attribute__((vector_size(16)));
inline V4 load4(const float* p) {
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

void accumulatePortable(float* acc, const float* dots, const float* panel, const int* locs, const float* deltas,
                        int count) {
  // 32 floats (8 of the 16 SSE2 registers) per pass over the locations.
  for (int r = 0; r < kWidth; r += 32) {
    V4 a[8];
    for (int i = 0; i < 8; ++i) a[i] = load4(dots + r + 4 * i);
    for (int t = 0; t < count; ++t) {
      const float* row = panel + static_cast<std::ptrdiff_t>(locs[t]) * kWidth + r;
      const V4 d = {deltas[t], deltas[t], deltas[t], deltas[t]};
      for (int i = 0; i < 8; ++i) a[i] = a[i] + d * load4(row + 4 * i);
    }
    std::memcpy(acc + r, a, sizeof a);
  }
}

#ifdef ADVPR_X86_KERNELS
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
#endif

// The ranking keys of a panel's 256 references from their dot products, as
// ReferenceIndex::best() forms them (Euclidean: squared distance; cosine: 1 -
// similarity), and which of the first n lie below `bound` (bit k of
// below[k / 64]): only those can change a running best or second best, so
// only they are offered to it. A NaN key is never below anything.
struct PanelKeys {
  bool euclidean = true;
  float sqnorm = 0.f, qnorm = 0.f;
  const float* ref_sqnorm = nullptr;  // the panel's 256 (zero-padded)
  const float* ref_norm = nullptr;
};
using KeysKernel = void (*)(float* keys, const float* acc, int n, const PanelKeys& p, float bound,
                            std::uint64_t* below);

void keysPortable(float* keys, const float* acc, int n, const PanelKeys& p, float bound, std::uint64_t* below) {
  for (int w = 0; w < kWidth / 64; ++w) below[w] = 0;
  for (int k = 0; k < n; ++k) {
    if (p.euclidean) {
      keys[k] = p.sqnorm - 2.f * acc[k] + p.ref_sqnorm[k];
    } else {
      const float denom = p.qnorm * p.ref_norm[k];
      keys[k] = 1.f - (denom > 0.f ? acc[k] / denom : 0.f);
    }
    if (keys[k] < bound) below[k / 64] |= std::uint64_t{1} << (k % 64);
  }
}

#ifdef ADVPR_X86_KERNELS
// Lanes k < n of a vector starting at reference `first`.
inline unsigned validLanes(int first, int n, int lanes) {
  const int left = n - first;
  return left >= lanes ? (1u << lanes) - 1 : left <= 0 ? 0u : (1u << left) - 1;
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
      key = _mm512_sub_ps(one, _mm512_mask_div_ps(zero, positive, a, denom));
    }
    _mm512_storeu_ps(keys + 16 * i, key);
    const unsigned hits = _mm512_cmp_ps_mask(key, limit, _CMP_LT_OQ) & validLanes(16 * i, n, 16);
    below[i / 4] |= std::uint64_t{hits} << (16 * (i % 4));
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
      // Where denom is not positive the quotient is discarded (0 taken), as in the scalar rule.
      key = _mm256_sub_ps(one, _mm256_and_ps(positive, _mm256_div_ps(a, denom)));
    }
    _mm256_storeu_ps(keys + 8 * i, key);
    const unsigned hits =
        static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(key, limit, _CMP_LT_OQ))) & validLanes(8 * i, n, 8);
    below[i / 8] |= std::uint64_t{hits} << (8 * (i % 8));
  }
}
#endif

// The widest kernel the CPU runs (Debian's default flags are SSE2 only);
// ADVPR_SIMD=portable|avx2|avx512 picks one, for benchmarks and tests.
struct Kernel {
  const char* name;
  AccumulateKernel run;
  KeysKernel keys;
};

Kernel pickKernel() {
  const char* forced = std::getenv("ADVPR_SIMD");
  const std::string want = forced ? forced : "";
#ifdef ADVPR_X86_KERNELS
  const bool avx512 = __builtin_cpu_supports("avx512f"), avx2 = __builtin_cpu_supports("avx2");
  if (want == "avx512" && !avx512) fail("ADVPR_SIMD=avx512, but this CPU has no AVX-512F");
  if (want == "avx2" && !avx2) fail("ADVPR_SIMD=avx2, but this CPU has no AVX2");
  if (want == "avx512" || (want.empty() && avx512)) return {"avx512", accumulateAvx512, keysAvx512};
  if (want == "avx2" || (want.empty() && avx2)) return {"avx2", accumulateAvx2, keysAvx2};
#endif
  if (!want.empty() && want != "portable")
    fail("ADVPR_SIMD={} is not one of: portable, avx2, avx512 (or unset: the widest this CPU has)", want);
  return {"portable", accumulatePortable, keysPortable};
}

// Ranking keys offered in reference order: ReferenceIndex::best()'s rule (left as it
// was there: it is the reference path). The best is the first reference with
// the smallest key; the second is the second smallest key of all (equal to
// the best on a tie); a NaN key is never taken.
struct RunningBest {
  float best_key = std::numeric_limits<float>::infinity(), second_key = best_key;
  int best_index = -1;
  void offer(float key, int index) {
    if (key < best_key) {
      second_key = best_key;
      best_key = key;
      best_index = index;
    } else if (key < second_key) {
      second_key = key;
    }
  }
};

// Euclidean keys are squared distances; cosine keys already are 1 - similarity.
float distanceOfKey(bool euclidean, float key) { return euclidean ? std::sqrt(std::max(key, 0.f)) : key; }

// A query's changes and its running best / second-best over the blocks seen.
struct BatchQuery {
  std::vector<int> locations;
  std::vector<float> deltas;
  float sqnorm = 0.f, qnorm = 0.f;
  RunningBest ranking;
};

// The entries of an attacked query that differ from its clean row, and its squared norm
// updated for them (in a register: the vectors may alias the attack's buffers).
BatchQuery changesOf(const ReferenceIndex::PerturbedQuery& q, const float* clean, float sqnorm, int d) {
  BatchQuery b;
  b.locations.reserve(q.locations->size());
  b.deltas.reserve(q.locations->size());
  for (int loc : *q.locations) {
    if (loc < 0 || loc >= d) fail("internal: attacked location {} outside 0..{}", loc, d - 1);
    const float delta = q.values[loc] - clean[loc];
    if (delta == 0.f) continue;
    sqnorm += q.values[loc] * q.values[loc] - clean[loc] * clean[loc];
    b.locations.push_back(loc);
    b.deltas.push_back(delta);
  }
  b.sqnorm = sqnorm;
  b.qnorm = std::sqrt(std::max(sqnorm, 0.f));
  return b;
}

}  // namespace

std::vector<Match> ReferenceIndex::perturbedBatch(const std::vector<PerturbedQuery>& queries) const {
  const int n = referenceCount(), d = dim();
  const bool euclidean = metric_ == MatchMetric::Euclidean;
  std::vector<BatchQuery> batch(queries.size());
  for (std::size_t j = 0; j < queries.size(); ++j) {
    const PerturbedQuery& q = queries[j];
    if (q.query_index < 0 || q.query_index >= query_.rows() || !q.values || !q.locations)
      fail("internal: perturbedBatch got query {} of {} without values or locations", q.query_index,
           query_.rows());
    batch[j] = changesOf(q, query_.row(q.query_index).data(), query_sqnorm_[q.query_index], d);
  }

  const Kernel kernel = pickKernel();
  // The reference norms zero-padded to whole panels, as the panels are.
  const int padded = (n + kWidth - 1) / kWidth * kWidth;
  std::vector<float> ref_sqnorm(padded, 0.f), ref_norm(padded, 0.f);
  std::copy_n(ref_sqnorm_.data(), n, ref_sqnorm.begin());
  std::copy_n(ref_norm_.data(), n, ref_norm.begin());
  std::vector<float> acc(kWidth), keys(kWidth), dots_padded(kWidth, 0.f);
  std::uint64_t below[kWidth / 64];
  for (int r0 = 0; r0 < n; r0 += kWidth) {
    const int nb = std::min(kWidth, n - r0);
    const float* panel = panels() + static_cast<std::ptrdiff_t>(r0) * d;
    for (std::size_t j = 0; j < queries.size(); ++j) {
      BatchQuery& b = batch[j];
      const float* dots = dots_.row(queries[j].query_index) + r0;
      if (nb < kWidth) {  // the last panel is zero-padded; so are its dots
        std::memcpy(dots_padded.data(), dots, sizeof(float) * nb);
        dots = dots_padded.data();
      }
      kernel.run(acc.data(), dots, panel, b.locations.data(), b.deltas.data(),
                 static_cast<int>(b.locations.size()));
      const PanelKeys form{euclidean, b.sqnorm, b.qnorm, ref_sqnorm.data() + r0, ref_norm.data() + r0};
      kernel.keys(keys.data(), acc.data(), nb, form, b.ranking.second_key, below);
      // In reference order, the keys below the second best at the panel's
      // start: the others would change neither best nor second.
      for (int w = 0; w < kWidth / 64; ++w)
        for (std::uint64_t bits = below[w]; bits != 0; bits &= bits - 1) {
          const int r = 64 * w + __builtin_ctzll(bits);
          b.ranking.offer(keys[r], r0 + r);
        }
      if (float* out = queries[j].distances)
        for (int r = 0; r < nb; ++r) out[r0 + r] = distanceOfKey(euclidean, keys[r]);
    }
  }

  std::vector<Match> out(queries.size());
  for (std::size_t j = 0; j < queries.size(); ++j) {
    const RunningBest& b = batch[j].ranking;
    out[j] = {b.best_index, distanceOfKey(euclidean, b.best_key), distanceOfKey(euclidean, b.second_key)};
  }
  return out;
}

}  // namespace advpr
