// Each metric on hand-computed cases.
#include <advpr/error.hpp>

#include "metrics/metrics.hpp"

#include <gtest/gtest.h>

namespace m = advpr::metrics;

TEST(Metrics, AlongTrackErrorsAreAbsoluteDifferences) {
  EXPECT_EQ(m::alongTrackErrors({1, 5, 10}, {2, 5, 4}), (std::vector<double>{1, 0, 6}));
  EXPECT_THROW(m::alongTrackErrors({1, 2}, {1}), advpr::Error);
}

TEST(Metrics, MeanMedianMax) {
  const std::vector<double> e{4, 1, 3, 10};
  EXPECT_DOUBLE_EQ(m::mean(e), 4.5);
  EXPECT_DOUBLE_EQ(m::median(e), 3.5);
  EXPECT_DOUBLE_EQ(m::median({5, 1, 3}), 3.0);
  EXPECT_DOUBLE_EQ(m::max(e), 10);
  EXPECT_THROW(m::mean({}), advpr::Error);
  EXPECT_THROW(m::median({}), advpr::Error);
}

TEST(Metrics, ShareAndLongestRun) {
  const std::vector<bool> attacked{true, true, false, true, true, true, false};
  EXPECT_DOUBLE_EQ(m::share(attacked), 5.0 / 7.0);
  EXPECT_EQ(m::longestRun(attacked), 3);
  EXPECT_EQ(m::longestRun({false, false}), 0);
  EXPECT_EQ(m::longestRun({true}), 1);
}

TEST(Metrics, RecallWithinTolerance) {
  EXPECT_DOUBLE_EQ(m::recallAt({0, 1, 2, 3}, 2), 0.75);
  EXPECT_DOUBLE_EQ(m::recallAt({0, 1, 2, 3}, 0), 0.25);
}

TEST(Metrics, LossOfVehicleAndCompletedShare) {
  EXPECT_TRUE(m::lossOfVehicle(0.51, 0.5));
  EXPECT_FALSE(m::lossOfVehicle(0.5, 0.5));  // "more than X%" attacked
  const std::vector<double> shares{0.1, 0.3, 0.5, 0.7};
  EXPECT_EQ(m::completedShare(shares, {0.0, 0.3, 0.5, 1.0}), (std::vector<double>{0.0, 0.5, 0.75, 1.0}));
}
