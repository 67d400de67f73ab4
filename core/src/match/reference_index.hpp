// The reference index: nearest-reference matching over Eigen (the kernel's;
// the plugin kind that decides the position is PlaceMatcher). It keeps the clean query x
// reference dot products, so re-scoring a query whose values changed at k
// locations costs k passes over one reference row each (k x N), never a full
// D x N pass.
#pragma once
#include <advpr/feature_io.hpp>
#include <advpr/features.hpp>
#include <advpr/match.hpp>

#include <mutex>
#include <string>
#include <vector>

namespace advpr {

MatchMetric parseMatchMetric(const std::string& text);

class ReferenceIndex {
 public:
  // `reference` and `query` must have the same number of columns.
  ReferenceIndex(const FeatureMatrix& reference, const FeatureMatrix& query, MatchMetric metric);
  // With the clean dot products query * reference^T computed before (the
  // feature cache keeps them, mapped: the product is most of an uncached
  // run's matching start); empty `dots` computes them. The clean matches are
  // found on `threads` threads (0: one per core).
  ReferenceIndex(const FeatureMatrix& reference, const FeatureMatrix& query, MatchMetric metric, ReadOnlyMatrix dots,
          int threads = 1);
  // The clean dot products (Nq x N), for caching.
  Eigen::Map<const FeatureMatrix> dots() const { return dots_.view(); }
  int referenceCount() const { return static_cast<int>(ref_sqnorm_.size()); }
  int dim() const { return dim_; }
  MatchMetric metric() const { return metric_; }
  // Best reference for clean query i (precomputed).
  const Match& clean(int query_index) const { return clean_[query_index]; }
  // Distances of clean query i to every reference (referenceCount() values;
  // all rows computed on the first call, which only detectors that read
  // distance rows make: a run without them never holds the Nq x N matrix).
  const float* cleanDistances(int query_index) const;
  // Best reference for query i after its values at `locations` became
  // `perturbed[locations]` (perturbed is the whole attacked vector). With
  // `distances` set, also writes the distance to every reference there.
  Match perturbed(int query_index, const float* perturbed, const std::vector<int>& locations,
                  float* distances = nullptr) const;
  // One attacked query for perturbedBatch(): query `query_index` whose values
  // at `locations` became `values[locations]`; `distances`, when set, receives
  // its distance to every reference.
  struct PerturbedQuery {
    int query_index = 0;
    const float* values = nullptr;
    const std::vector<int>* locations = nullptr;
    float* distances = nullptr;
  };
  // perturbed() for many queries at once, bit for bit the same results: the
  // references are walked in cache-sized blocks and every query is re-scored
  // against a block before the next is read, so a block of the D x N
  // reference matrix comes from memory once per batch instead of once per
  // query. Vectorised for the CPU it runs on (AVX-512, AVX2 or SSE2, chosen
  // at run time); no fused multiply-add, so every width rounds alike.
  std::vector<Match> perturbedBatch(const std::vector<PerturbedQuery>& queries) const;
  static constexpr int kPanelWidth = 256;  // references per block of perturbedBatch
  // Best reference for an arbitrary query vector (one full pass).
  Match match(const float* query, float* distances = nullptr) const;

 private:
  Match best(const Eigen::VectorXf& dots, float query_sqnorm, float* distances = nullptr) const;
  MatchMetric metric_;
  int dim_ = 0;
  // D x N: row d holds dimension d of every reference, for perturbed() and
  // match(); built from the panels on first use (a batched run never needs it).
  const FeatureMatrix& transposed() const;
  mutable FeatureMatrix ref_t_;
  mutable std::once_flag transposed_once_;
  Eigen::VectorXf ref_sqnorm_;
  Eigen::VectorXf ref_norm_;  // sqrt(ref_sqnorm_), for the cosine keys of perturbedBatch
  // The references in panels of kPanelWidth (zero-padded at the end): panel p
  // holds dimension d of references p*W .. p*W+W-1 at [p*D*W + d*W ...], so
  // the rows perturbedBatch reads for one block are 1 KiB apart, not N floats.
  // Starts at a 64-byte boundary (panels() skips to it), so the kernels'
  // 64-byte loads never straddle two cache lines: where the allocator put
  // the buffer made the batched path up to 1.3x slower.
  std::vector<float> panel_storage_;
  std::size_t panel_offset_ = 0;
  const float* panels() const { return panel_storage_.data() + panel_offset_; }
  FeatureMatrix query_;       // clean queries
  ReadOnlyMatrix dots_;       // Nq x N clean dot products
  mutable FeatureMatrix distances_;  // Nq x N clean distances (what detectors read), on first use
  mutable std::once_flag distances_once_;
  Eigen::VectorXf query_sqnorm_;
  std::vector<Match> clean_;
};

}  // namespace advpr
