// ReferenceIndex::perturbedBatch: the paradigm's hot loop. Every attacked query of a
// trial is re-scored against one panel of kPanelWidth references before the
// next panel is read, so the panel (D x 256 floats, 512 KiB at 512-d: it
// stays in L2) comes from memory once per batch instead of once per query.
//
// Bit-identity with ReferenceIndex::perturbed: each reference's dot product is the
// clean one plus delta * value for the changed locations in the order given,
// every product and sum rounded on its own (this file and the kernel files
// are compiled with -ffp-contract=off and the kernels use separate multiply
// and add: no fused multiply-add even where the ISA has one), and the ranking
// keys are formed with the same operations in the same order. Vector width
// does not change element-wise IEEE results, so the AVX-512, AVX2 and
// portable kernels (match/panel_kernels.hpp: one file per instruction set)
// agree with each other and with the reference path (tested).
#include <advpr/error.hpp>

#include "match/panel_kernels.hpp"
#include "match/reference_index.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

namespace advpr {

namespace {

using namespace panel_kernels;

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

void keysPortable(float* keys, const float* acc, int n, const PanelKeys& p, float bound, std::uint64_t* below) {
  for (int w = 0; w < kWidth / 64; ++w) below[w] = 0;
  for (int k = 0; k < n; ++k) {
    if (p.euclidean) {
      keys[k] = p.sqnorm - 2.f * acc[k] + p.ref_sqnorm[k];
    } else {
      const float denom = p.qnorm * p.ref_norm[k];
      keys[k] = 1.f - (denom > 0.f ? acc[k] / denom : 0.f);  // kCosineRule
    }
    if (keys[k] < bound) below[k / 64] |= std::uint64_t{1} << (k % 64);
  }
}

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
