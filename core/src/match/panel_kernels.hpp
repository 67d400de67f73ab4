// Internal to libadvpr_core: the kernels of ReferenceIndex::perturbedBatch
// (match/perturbed_batch.cpp), one file per instruction set as faiss keeps
// its code-distance kernels: the portable one there, kernels_avx2.cpp and
// kernels_avx512.cpp beside it. Every kernel file is compiled with
// -ffp-contract=off and uses separate multiply and add, so all of them give
// the scalar path's bits.
#pragma once
#include "match/reference_index.hpp"

#include <cstdint>

namespace advpr::panel_kernels {

constexpr int kWidth = ReferenceIndex::kPanelWidth;

// acc[0, 256) = dots + sum over t of deltas[t] * panel[locs[t] * 256 + ...],
// location by location in the given order. The partial sums stay in
// registers across locations; each location reads 1 KiB of the panel.
using AccumulateKernel = void (*)(float* acc, const float* dots, const float* panel, const int* locs,
                                  const float* deltas, int count);

// The ranking keys of a panel's 256 references from their dot products, as
// ReferenceIndex::best() forms them (Euclidean: squared distance; cosine: 1 -
// similarity), and which of the first n lie below `bound` (bit k of
// below[k / 64]): only those can change a running best or second best, so
// only they are offered to it. A NaN key is never below anything.
//
// kCosineRule, the one masking rule every kernel follows: the similarity is
// the quotient acc / (qnorm * ref_norm) where that denominator is positive
// and 0 elsewhere -- the quotient of every lane is computed, then the lanes
// whose denominator is not positive are replaced by 0 (a select, never a
// skipped division), so a zero-padded reference gets key 1 on every ISA.
struct PanelKeys {
  bool euclidean = true;
  float sqnorm = 0.f, qnorm = 0.f;
  const float* ref_sqnorm = nullptr;  // the panel's 256 (zero-padded)
  const float* ref_norm = nullptr;
};
using KeysKernel = void (*)(float* keys, const float* acc, int n, const PanelKeys& p, float bound,
                            std::uint64_t* below);

// Lanes k < n of a vector starting at reference `first`.
inline unsigned validLanes(int first, int n, int lanes) {
  const int left = n - first;
  return left >= lanes ? (1u << lanes) - 1 : left <= 0 ? 0u : (1u << left) - 1;
}

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#define ADVPR_X86_KERNELS 1
// Compiled for their instruction set alone (the target attribute): the
// caller checks the CPU first (perturbed_batch.cpp, pickKernel).
__attribute__((target("avx2"))) void accumulateAvx2(float* acc, const float* dots, const float* panel,
                                                    const int* locs, const float* deltas, int count);
__attribute__((target("avx2"))) void keysAvx2(float* keys, const float* acc, int n, const PanelKeys& p, float bound,
                                              std::uint64_t* below);
__attribute__((target("avx512f"))) void accumulateAvx512(float* acc, const float* dots, const float* panel,
                                                         const int* locs, const float* deltas, int count);
__attribute__((target("avx512f"))) void keysAvx512(float* keys, const float* acc, int n, const PanelKeys& p,
                                                   float bound, std::uint64_t* below);
#endif

}  // namespace advpr::panel_kernels
