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
