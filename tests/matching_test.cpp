#include "test_support.hpp"

#include <advpr/matching.hpp>
#include <advpr/rng.hpp>

#include <gtest/gtest.h>

using test_support::randomImage;
using test_support::randomMatrix;


TEST(Matching, CleanMatchIsTheNearestReference) {
  const auto ref = randomMatrix(50, 16, 1);
  advpr::FeatureMatrix query = ref.topRows(5);
  query.array() += 0.01f;
  advpr::Matcher matcher(ref, query, advpr::MatchMetric::Euclidean);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(matcher.clean(i).index, i);
  EXPECT_LE(matcher.clean(0).distance, matcher.clean(0).second_distance);
}

TEST(Matching, IncrementalRescoringEqualsAFullPass) {
  for (auto metric : {advpr::MatchMetric::Euclidean, advpr::MatchMetric::Cosine}) {
    const auto ref = randomMatrix(200, 32, 2), query = randomMatrix(10, 32, 3);
    advpr::Matcher matcher(ref, query, metric);
    advpr::FeatureRow q = query.row(4);
    std::vector<int> locations{1, 5, 6, 20};
    for (int loc : locations) q[loc] = ref(17, loc);
    const auto incremental = matcher.perturbed(4, q.data(), locations);
    const auto full = matcher.match(q.data());
    EXPECT_EQ(incremental.index, full.index);
    EXPECT_NEAR(incremental.distance, full.distance, 1e-4);
  }
}

TEST(Matching, WrongDimensionsAreAnError) {
  EXPECT_THROW(advpr::Matcher(randomMatrix(5, 8, 1), randomMatrix(5, 9, 1), advpr::MatchMetric::Euclidean),
               std::exception);
}

// A matcher built from cached dot products (a cached run's path) is the
// matcher computed from scratch, bit for bit; a cache of the wrong shape is refused.
TEST(Matching, CachedDotProductsGiveTheSameMatcher) {
  const auto ref = randomMatrix(120, 24, 4), query = randomMatrix(30, 24, 5);
  const advpr::Matcher fresh(ref, query, advpr::MatchMetric::Euclidean);
  const advpr::Matcher cached(ref, query, advpr::MatchMetric::Euclidean, fresh.dots());
  for (int i = 0; i < 30; ++i) {
    EXPECT_EQ(fresh.clean(i).index, cached.clean(i).index);
    EXPECT_EQ(fresh.clean(i).distance, cached.clean(i).distance);
    for (int r = 0; r < 120; ++r) ASSERT_EQ(fresh.cleanDistances(i)[r], cached.cleanDistances(i)[r]);
  }
  EXPECT_THROW(advpr::Matcher(ref, query, advpr::MatchMetric::Euclidean, randomMatrix(29, 120, 6)), advpr::Error);
}
