#include <advpr/error.hpp>
#include <advpr/large_buffers.hpp>
#include <advpr/parallel.hpp>

#include "match/reference_index.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace advpr {

MatchMetric parseMatchMetric(const std::string& text) {
  if (const auto metric = enumFromName<MatchMetric>(text)) return *metric;
  fail("matching metric '{}' is not one of: {}", text, fmt::join(enumNames<MatchMetric>(), ", "));
}

ReferenceIndex::ReferenceIndex(const FeatureMatrix& reference, const FeatureMatrix& query, MatchMetric metric)
    : ReferenceIndex(reference, query, metric, ReadOnlyMatrix()) {}

ReferenceIndex::ReferenceIndex(const FeatureMatrix& reference, const FeatureMatrix& query, MatchMetric metric, ReadOnlyMatrix dots,
                 int threads)
    : metric_(metric) {
  if (reference.cols() != query.cols())
    fail("reference features have {} dimensions, query features {}: both traverses must use "
         "the same descriptor",
         reference.cols(), query.cols());
  if (reference.rows() < 2) fail("matching needs at least 2 reference frames, got {}", reference.rows());
  dim_ = static_cast<int>(reference.cols());
  ref_sqnorm_ = reference.rowwise().squaredNorm();
  // std::sqrt, as best() uses: Eigen's vectorised float sqrt may be an approximation.
  ref_norm_.resize(ref_sqnorm_.size());
  for (Eigen::Index r = 0; r < ref_sqnorm_.size(); ++r) ref_norm_[r] = std::sqrt(ref_sqnorm_[r]);
  const Eigen::Index d = reference.cols(), n = reference.rows(), w = kPanelWidth;
  constexpr std::size_t kLine = 64 / sizeof(float);
  const std::size_t panel_floats = static_cast<std::size_t>((n + w - 1) / w * w * d) + kLine;
  panel_storage_.reserve(panel_floats);
  prefault(panel_storage_.data(), sizeof(float) * panel_floats);
  panel_storage_.assign(panel_floats, 0.f);
  panel_offset_ = (kLine - reinterpret_cast<std::uintptr_t>(panel_storage_.data()) / sizeof(float) % kLine) % kLine;
  float* panels = panel_storage_.data() + panel_offset_;
  // Reference r's dimension k goes to panel r / w, row k, column r % w; in
  // tiles of 16 dimensions, so what a tile reads and writes stays in L1.
  constexpr Eigen::Index kTile = 16;
  for (Eigen::Index p = 0; p * w < n; ++p)
    for (Eigen::Index k0 = 0; k0 < d; k0 += kTile)
      for (Eigen::Index r = p * w; r < std::min(n, p * w + w); ++r) {
        const float* values = reference.row(r).data();
        for (Eigen::Index k = k0; k < std::min(d, k0 + kTile); ++k) panels[(p * d + k) * w + r % w] = values[k];
      }
  resizePrefaulted(query_, query.rows(), query.cols());
  query_ = query;
  query_sqnorm_ = query.rowwise().squaredNorm();
  if (dots.empty()) {
    dots_ = ReadOnlyMatrix(query * reference.transpose());
  } else {
    if (dots.rows() != query.rows() || dots.cols() != reference.rows())
      fail("cached dot products are {} x {}, the traverses {} x {}; delete the cache file", dots.rows(), dots.cols(),
           query.rows(), reference.rows());
    dots_ = std::move(dots);
  }
  // The clean matches are perturbedBatch() with nothing changed: the same
  // keys and scan as best(), vectorised.
  // In `threads` contiguous shares of the queries (each share's results are
  // those of the whole batch: queries are independent).
  const std::vector<int> unchanged;
  const int nq = static_cast<int>(query.rows());
  const int shares = std::clamp(threadCount(threads), 1, std::max(1, nq / 64));
  clean_.resize(nq);
  parallelFor(shares, shares, [&](int share) {
    const int begin = static_cast<int>(static_cast<long long>(nq) * share / shares);
    const int end = static_cast<int>(static_cast<long long>(nq) * (share + 1) / shares);
    std::vector<PerturbedQuery> part;
    for (int i = begin; i < end; ++i) part.push_back({i, query_.row(i).data(), &unchanged});
    const std::vector<Match> matches = perturbedBatch(part);
    std::copy(matches.begin(), matches.end(), clean_.begin() + begin);
  });
}

const FeatureMatrix& ReferenceIndex::transposed() const {
  std::call_once(transposed_once_, [this] {
    const int n = referenceCount(), d = dim(), w = kPanelWidth;
    resizePrefaulted(ref_t_, d, n);
    for (int k = 0; k < d; ++k)
      for (int p = 0; p * w < n; ++p)
        std::copy_n(panels() + (static_cast<std::ptrdiff_t>(p) * d + k) * w, std::min(w, n - p * w),
                    ref_t_.row(k).data() + p * w);
  });
  return ref_t_;
}

const float* ReferenceIndex::cleanDistances(int query_index) const {
  std::call_once(distances_once_, [this] {
    resizePrefaulted(distances_, query_.rows(), ref_sqnorm_.size());
    for (Eigen::Index i = 0; i < query_.rows(); ++i)
      best(dots_.view().row(i).transpose(), query_sqnorm_[i], distances_.row(i).data());
  });
  return distances_.row(query_index).data();
}

Match ReferenceIndex::best(const Eigen::VectorXf& dots, float query_sqnorm, float* distances) const {
  // Ranking key per reference; converted to the metric's distance at the end.
  float best_key = std::numeric_limits<float>::infinity(), second_key = best_key;
  int best_index = -1;
  const float qnorm = std::sqrt(std::max(query_sqnorm, 0.f));
  const Eigen::Index n = dots.size();
  for (Eigen::Index r = 0; r < n; ++r) {
    float key;
    if (metric_ == MatchMetric::Euclidean) {
      key = query_sqnorm - 2.f * dots[r] + ref_sqnorm_[r];
    } else {
      const float denom = qnorm * std::sqrt(ref_sqnorm_[r]);
      key = 1.f - (denom > 0.f ? dots[r] / denom : 0.f);
    }
    if (key < best_key) {
      second_key = best_key;
      best_key = key;
      best_index = static_cast<int>(r);
    } else if (key < second_key) {
      second_key = key;
    }
  }
  auto distance = [&](float key) {
    return metric_ == MatchMetric::Euclidean ? std::sqrt(std::max(key, 0.f)) : key;
  };
  if (distances) {
    // The same keys as the ranking above, so a detector's row agrees with the match.
    for (Eigen::Index r = 0; r < n; ++r) {
      const float denom = qnorm * std::sqrt(ref_sqnorm_[r]);
      distances[r] = metric_ == MatchMetric::Euclidean ? distance(query_sqnorm - 2.f * dots[r] + ref_sqnorm_[r])
                                                       : 1.f - (denom > 0.f ? dots[r] / denom : 0.f);
    }
  }
  return {best_index, distance(best_key), distance(second_key)};
}

Match ReferenceIndex::perturbed(int query_index, const float* perturbed, const std::vector<int>& locations,
                         float* distances) const {
  Eigen::VectorXf dots = dots_.view().row(query_index).transpose();
  float sqnorm = query_sqnorm_[query_index];
  const float* clean = query_.row(query_index).data();
  for (int loc : locations) {
    const float delta = perturbed[loc] - clean[loc];
    if (delta == 0.f) continue;
    sqnorm += perturbed[loc] * perturbed[loc] - clean[loc] * clean[loc];
    dots += delta * transposed().row(loc).transpose();
  }
  return best(dots, sqnorm, distances);
}

Match ReferenceIndex::match(const float* query, float* distances) const {
  Eigen::Map<const Eigen::VectorXf> q(query, dim());
  Eigen::VectorXf dots = transposed().transpose() * q;
  return best(dots, q.squaredNorm(), distances);
}

}  // namespace advpr
