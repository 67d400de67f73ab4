#include <advpr/rng.hpp>

#include "match/reference_index.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using test_support::randomImage;
using test_support::randomMatrix;


TEST(Matching, CleanMatchIsTheNearestReference) {
  const auto ref = randomMatrix(50, 16, 1);
  advpr::FeatureMatrix query = ref.topRows(5);
  query.array() += 0.01f;
  advpr::ReferenceIndex matcher(ref, query, advpr::MatchMetric::Euclidean);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(matcher.clean(i).index, i);
  EXPECT_LE(matcher.clean(0).distance, matcher.clean(0).second_distance);
}

TEST(Matching, IncrementalRescoringEqualsAFullPass) {
  for (auto metric : {advpr::MatchMetric::Euclidean, advpr::MatchMetric::Cosine}) {
    const auto ref = randomMatrix(200, 32, 2), query = randomMatrix(10, 32, 3);
    advpr::ReferenceIndex matcher(ref, query, metric);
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
  EXPECT_THROW(advpr::ReferenceIndex(randomMatrix(5, 8, 1), randomMatrix(5, 9, 1), advpr::MatchMetric::Euclidean),
               std::exception);
}

// A matcher built from cached dot products (a cached run's path: written as
// .npy, mapped back) is the matcher computed from scratch, bit for bit; a
// cache of the wrong shape is refused.
TEST(Matching, CachedDotProductsGiveTheSameMatcher) {
  const auto ref = randomMatrix(120, 24, 4), query = randomMatrix(30, 24, 5);
  const advpr::ReferenceIndex fresh(ref, query, advpr::MatchMetric::Euclidean);
  const auto file = std::filesystem::temp_directory_path() / "advpr-matching-dots.npy";
  advpr::writeNpy(file, fresh.dots());
  const advpr::ReferenceIndex cached(ref, query, advpr::MatchMetric::Euclidean, advpr::mapNpy(file));
  std::filesystem::remove(file);  // the mapping outlives the name
  for (int i = 0; i < 30; ++i) {
    EXPECT_EQ(fresh.clean(i).index, cached.clean(i).index);
    EXPECT_EQ(fresh.clean(i).distance, cached.clean(i).distance);
    for (int r = 0; r < 120; ++r) ASSERT_EQ(fresh.cleanDistances(i)[r], cached.cleanDistances(i)[r]);
  }
  EXPECT_THROW(advpr::ReferenceIndex(ref, query, advpr::MatchMetric::Euclidean, advpr::ReadOnlyMatrix(randomMatrix(29, 120, 6))),
               advpr::Error);
}

// The batched re-scoring (blocks of references, all queries per block) gives
// perturbed()'s results bit for bit: index, both distances and every distance
// row, across several blocks, with ties between blocks (duplicated reference
// rows), unchanged values, repeated locations and an empty change.
TEST(Matching, BatchedRescoringIsThePerQueryPathBitForBit) {
  for (auto metric : {advpr::MatchMetric::Euclidean, advpr::MatchMetric::Cosine}) {
    auto ref = randomMatrix(1000, 512, 7);  // 512-d: several blocks of references
    for (int r = 600; r < 700; ++r) ref.row(r) = ref.row(r - 500);
    const auto query = randomMatrix(40, 512, 8);
    const advpr::ReferenceIndex matcher(ref, query, metric);
    advpr::Rng rng(9);
    std::vector<advpr::FeatureRow> values(40);
    std::vector<std::vector<int>> locations(40);
    std::vector<std::vector<float>> rows(40, std::vector<float>(1000)), expected_rows = rows;
    std::vector<advpr::ReferenceIndex::PerturbedQuery> batch;
    for (int j = 0; j < 40; ++j) {
      const int q = (j * 7) % 40;
      values[j] = query.row(q);
      const int count = j == 0 ? 0 : static_cast<int>(rng.below(300));
      const int source = static_cast<int>(rng.below(1000));
      for (int c = 0; c < count; ++c) {
        const int loc = static_cast<int>(rng.below(512));
        locations[j].push_back(loc);
        if (c % 5 != 0) values[j][loc] = ref(source, loc);  // every fifth left unchanged
      }
      if (count > 1) locations[j].push_back(locations[j].front());  // a repeated location
      batch.push_back({q, values[j].data(), &locations[j], rows[j].data()});
    }
    const std::vector<int> none;
    for (int i = 0; i < 40; ++i) {  // clean matches come from the batched path too
      const auto one = matcher.perturbed(i, query.row(i).data(), none);
      EXPECT_EQ(matcher.clean(i).index, one.index);
      EXPECT_EQ(matcher.clean(i).distance, one.distance);
      EXPECT_EQ(matcher.clean(i).second_distance, one.second_distance);
    }
    std::vector<advpr::Match> want(40);
    for (int j = 0; j < 40; ++j)
      want[j] = matcher.perturbed(batch[j].query_index, values[j].data(), locations[j], expected_rows[j].data());
    // Every kernel this CPU runs (ADVPR_SIMD picks one; unset: the widest).
    for (const char* kernel : {"", "portable", "avx2", "avx512"}) {
      setenv("ADVPR_SIMD", kernel, 1);
      std::vector<advpr::Match> got;
      try {
        got = matcher.perturbedBatch(batch);
      } catch (const advpr::Error& e) {
        ASSERT_NE(std::string(e.what()).find("this CPU has no"), std::string::npos) << e.what();
        continue;  // not on this CPU
      }
      ASSERT_EQ(got.size(), 40u);
      for (int j = 0; j < 40; ++j) {
        EXPECT_EQ(got[j].index, want[j].index) << kernel << " query " << j;
        EXPECT_EQ(got[j].distance, want[j].distance) << kernel << " query " << j;
        EXPECT_EQ(got[j].second_distance, want[j].second_distance) << kernel << " query " << j;
        EXPECT_EQ(rows[j], expected_rows[j]) << kernel << " query " << j;
      }
    }
    unsetenv("ADVPR_SIMD");
  }
  const auto ref = randomMatrix(10, 4, 1);
  const advpr::ReferenceIndex small(ref, ref, advpr::MatchMetric::Euclidean);
  setenv("ADVPR_SIMD", "sse9", 1);
  EXPECT_THROW(small.perturbedBatch({}), advpr::Error);
  unsetenv("ADVPR_SIMD");
}
