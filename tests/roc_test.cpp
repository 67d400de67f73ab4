// Detector metrics: hand-computed cases and the operating-point rule.
#include <advpr/error.hpp>
#include <advpr/rng.hpp>

#include "metrics/roc.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace m = advpr::metrics;

TEST(Roc, AucCountsPairsAndHalfTies) {
  EXPECT_DOUBLE_EQ(m::auc({0, 1}, {2, 3}), 1.0);
  EXPECT_DOUBLE_EQ(m::auc({2, 3}, {0, 1}), 0.0);
  // Pairs (a > c): 3 > {1, 2} = 2, 2 > 1 = 1, 2 = 2 tie = 0.5 -> 3.5 / 4.
  EXPECT_DOUBLE_EQ(m::auc({1, 2}, {2, 3}), 3.5 / 4);
  EXPECT_THROW(m::auc({}, {1}), advpr::Error);
  EXPECT_THROW(m::auc({NAN}, {1}), advpr::Error);
}

TEST(Roc, CurveRunsFromNothingFlaggedToEverythingAndMatchesAuc) {
  const std::vector<double> clean{0.1, 0.4, 0.35, 0.8}, attacked{0.9, 0.4, 0.7, 0.2, 0.6};
  const auto curve = m::rocCurve(clean, attacked);
  EXPECT_DOUBLE_EQ(curve.front().fpr, 0.0);
  EXPECT_DOUBLE_EQ(curve.front().tpr, 0.0);
  EXPECT_DOUBLE_EQ(curve.back().fpr, 1.0);
  EXPECT_DOUBLE_EQ(curve.back().tpr, 1.0);
  double area = 0;  // trapezoids
  for (std::size_t i = 1; i < curve.size(); ++i) {
    EXPECT_GE(curve[i].fpr, curve[i - 1].fpr);
    EXPECT_GE(curve[i].tpr, curve[i - 1].tpr);
    area += (curve[i].fpr - curve[i - 1].fpr) * 0.5 * (curve[i].tpr + curve[i - 1].tpr);
  }
  EXPECT_NEAR(area, m::auc(clean, attacked), 1e-12);
}

TEST(Roc, ThresholdForFprNeverExceedsTheTarget) {
  std::vector<double> clean;
  for (int i = 0; i < 100; ++i) clean.push_back(i % 37);  // with ties
  for (double target : {0.0, 0.05, 0.15, 0.25, 0.5, 1.0}) {
    const double t = m::thresholdForFpr(clean, target);
    EXPECT_LE(m::shareAbove(clean, t), target + 1e-12) << target;
  }
  EXPECT_DOUBLE_EQ(m::shareAbove(clean, m::thresholdForFpr(clean, 1.0)), 1.0);
}

TEST(Roc, BootstrapIntervalHoldsTheAucAndNarrowsWithData) {
  std::vector<double> clean, attacked, clean4, attacked4;
  for (int i = 0; i < 50; ++i) clean.push_back(i % 10), attacked.push_back(i % 10 + 3);
  for (int k = 0; k < 4; ++k) clean4.insert(clean4.end(), clean.begin(), clean.end()), attacked4.insert(attacked4.end(), attacked.begin(), attacked.end());
  const double a = m::auc(clean, attacked);
  const auto [lo, hi] = m::aucInterval(clean, attacked, 500, 7);
  EXPECT_LE(lo, a);
  EXPECT_GE(hi, a);
  const auto [lo4, hi4] = m::aucInterval(clean4, attacked4, 500, 7);
  EXPECT_LT(hi4 - lo4, hi - lo);
  EXPECT_EQ(m::aucInterval(clean, attacked, 500, 7), m::aucInterval(clean, attacked, 500, 7));
}

TEST(Roc, CurveSweptOnceEqualsCountingAtEveryThreshold) {
  // Issue 42: the curve is one sweep over sorted scores (it counted every
  // score at every threshold); ties and both classes' orders included.
  advpr::Rng rng(3);
  std::vector<double> clean, attacked;
  for (int k = 0; k < 300; ++k) clean.push_back(std::floor(rng.uniform() * 40) / 4);
  for (int k = 0; k < 500; ++k) attacked.push_back(std::floor(rng.uniform() * 50) / 4);
  const auto curve = m::rocCurve(clean, attacked);
  ASSERT_GT(curve.size(), 30u);
  for (std::size_t k = 1; k < curve.size(); ++k) {
    EXPECT_EQ(curve[k].fpr, m::shareAbove(clean, curve[k].threshold));
    EXPECT_EQ(curve[k].tpr, m::shareAbove(attacked, curve[k].threshold));
  }
  EXPECT_EQ(curve.back().fpr, 1.0);
  EXPECT_EQ(curve.back().tpr, 1.0);
}

namespace {
// The definitions counted the slow way: every pair, every threshold.
double pairAuc(const std::vector<double>& clean, const std::vector<double>& attacked) {
  double sum = 0;
  for (double a : attacked)
    for (double c : clean) sum += a > c ? 1.0 : a == c ? 0.5 : 0.0;
  return sum / static_cast<double>(clean.size() * attacked.size());
}
double thresholdAveragePrecision(const std::vector<double>& clean, const std::vector<double>& attacked) {
  std::vector<double> t(clean);
  t.insert(t.end(), attacked.begin(), attacked.end());
  std::sort(t.begin(), t.end(), std::greater<>());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  double ap = 0, previous = 0;
  for (double threshold : t) {
    const auto tp = static_cast<double>(std::count_if(attacked.begin(), attacked.end(), [&](double s) { return s >= threshold; }));
    const auto fp = static_cast<double>(std::count_if(clean.begin(), clean.end(), [&](double s) { return s >= threshold; }));
    const double recall = tp / static_cast<double>(attacked.size());
    ap += (recall - previous) * tp / (tp + fp);
    previous = recall;
  }
  return ap;
}
}  // namespace

TEST(Roc, BootstrapOverCountsEqualsResamplingTheScoresAndCountingEveryPair) {
  // Issue 42: a resample is counts over the distinct values sorted once (it
  // sorted and swept every resample). The same draws give the same interval
  // as resampling the scores themselves and counting pairs and thresholds.
  advpr::Rng rng(11);
  std::vector<double> clean, attacked;
  for (int k = 0; k < 120; ++k) clean.push_back(std::floor(rng.uniform() * 30) / 3);
  for (int k = 0; k < 90; ++k) attacked.push_back(std::floor(rng.uniform() * 36) / 3);
  EXPECT_DOUBLE_EQ(m::auc(clean, attacked), pairAuc(clean, attacked));
  EXPECT_DOUBLE_EQ(m::averagePrecision(clean, attacked), thresholdAveragePrecision(clean, attacked));
  const int resamples = 200;
  const std::uint64_t seed = 5;
  for (int which = 0; which < 2; ++which) {
    std::vector<double> values, c(clean.size()), p(attacked.size());
    for (int r = 0; r < resamples; ++r) {  // the resampling the kernel's draws stand for
      advpr::Rng draw = advpr::Rng::forEvent(seed, 0, 9, static_cast<std::uint64_t>(r));
      for (auto& x : c) x = clean[draw.below(clean.size())];
      for (auto& x : p) x = attacked[draw.below(attacked.size())];
      values.push_back(which == 0 ? pairAuc(c, p) : thresholdAveragePrecision(c, p));
    }
    std::sort(values.begin(), values.end());
    const auto at = [&](double q) { return values[static_cast<std::size_t>(std::floor(q * (values.size() - 1)))]; };
    const auto [lo, hi] = which == 0 ? m::aucInterval(clean, attacked, resamples, seed)
                                     : m::averagePrecisionInterval(clean, attacked, resamples, seed);
    EXPECT_DOUBLE_EQ(lo, at(0.025)) << which;
    EXPECT_DOUBLE_EQ(hi, at(0.975)) << which;
    EXPECT_LT(lo, hi) << which;
  }
}
