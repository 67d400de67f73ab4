// Nearest-reference matching over Eigen. The matcher keeps the clean query x
// reference dot products, so re-scoring a query whose values changed at k
// locations costs k passes over one reference row each (k x N), never a full
// D x N pass.
#pragma once
#include <advpr/features.hpp>

#include <string>
#include <vector>

namespace advpr {

enum class MatchMetric { Euclidean, Cosine };
MatchMetric parseMatchMetric(const std::string& text);

struct Match {
  int index = -1;            // best reference
  float distance = 0.f;      // its distance (Euclidean, or 1 - cosine similarity)
  float second_distance = 0.f;
};

class Matcher {
 public:
  // `reference` and `query` must have the same number of columns.
  Matcher(const FeatureMatrix& reference, const FeatureMatrix& query, MatchMetric metric);
  // With the clean dot products query * reference^T computed before (the
  // feature cache keeps them: the product is most of a cached run's start).
  Matcher(const FeatureMatrix& reference, const FeatureMatrix& query, MatchMetric metric, FeatureMatrix dots);
  // The clean dot products (Nq x N), for caching.
  const FeatureMatrix& dots() const { return dots_; }
  int referenceCount() const { return static_cast<int>(ref_sqnorm_.size()); }
  int dim() const { return static_cast<int>(ref_t_.rows()); }
  // Best reference for clean query i (precomputed).
  const Match& clean(int query_index) const { return clean_[query_index]; }
  // Distances of clean query i to every reference (precomputed; referenceCount() values).
  const float* cleanDistances(int query_index) const { return distances_.row(query_index).data(); }
  // Best reference for query i after its values at `locations` became
  // `perturbed[locations]` (perturbed is the whole attacked vector). With
  // `distances` set, also writes the distance to every reference there.
  Match perturbed(int query_index, const float* perturbed, const std::vector<int>& locations,
                  float* distances = nullptr) const;
  // Best reference for an arbitrary query vector (one full pass).
  Match match(const float* query, float* distances = nullptr) const;

 private:
  Match best(const Eigen::VectorXf& dots, float query_sqnorm, float* distances = nullptr) const;
  MatchMetric metric_;
  FeatureMatrix ref_t_;       // D x N: row d holds dimension d of every reference
  Eigen::VectorXf ref_sqnorm_;
  FeatureMatrix query_;       // clean queries
  FeatureMatrix dots_;        // Nq x N clean dot products
  FeatureMatrix distances_;   // Nq x N clean distances (what detectors read)
  Eigen::VectorXf query_sqnorm_;
  std::vector<Match> clean_;
};

}  // namespace advpr
