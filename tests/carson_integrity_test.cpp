// Carson et al. 2022's integrity monitor (plugins/detectors/carson_integrity.cpp):
// each factor against a hand computation on small distance rows, the
// minimum inside, at either end and tied; the monitor trained (RBF SVM,
// Platt probabilities) to flag wrong matches, and its history-based
// verification (accept_after).
#include <advpr/learned_detector.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace {

const char* kAll = "va,grad,area,dlows,mlows,smean,sstd,lgrad,lcoef";

// The factors of `row` (places 0, 1, 2, ... along the route) in kAll's order.
std::vector<float> factorsOf(const std::vector<float>& row, const std::string& factors = kAll, bool normalise = false) {
  auto detector = test_support::make<advpr::Detector>("carson_integrity", {{"factors", factors}, {"normalise", normalise}});
  auto* learned = dynamic_cast<advpr::LearnedDetector*>(detector.get());
  EXPECT_NE(learned, nullptr);
  std::vector<double> places(row.size());
  for (std::size_t i = 0; i < places.size(); ++i) places[i] = static_cast<double>(i);
  advpr::DetectorSetup setup;
  setup.reference_position = &places;
  learned->fit(setup);
  advpr::DetectionInput in;
  in.distances = row.data();
  in.reference_count = static_cast<int>(row.size());
  return learned->features(in);
}

TEST(CarsonIntegrity, EachFactorMatchesAHandComputation) {
  // min 0.5 at 3 (inside), max 4, range 3.5; local minima 1 and 0.5.
  const auto f = factorsOf({3, 1, 2, 0.5, 4});
  EXPECT_NEAR(f[0], 0.5 / 3.5, 1e-6);          // va: (1 - 0.5) / 3.5
  EXPECT_NEAR(f[1], 1.5 + 3.5, 1e-6);          // grad: (2 - 0.5) + (4 - 0.5)
  EXPECT_NEAR(f[2], 0.0, 1e-6);                // area: w = round(0.05) = 0, an empty window
  EXPECT_NEAR(f[3], 2.0 / 5, 1e-6);            // dlows: 1 and 0.5 of 5
  EXPECT_NEAR(f[4], (1 + 0.25) / 2, 1e-6);     // mlows
  EXPECT_NEAR(f[5], 2.1 / 3.5, 1e-6);          // smean: mean 2.1
  EXPECT_NEAR(f[6], 0.3658928, 1e-6);          // sstd: sqrt(8.2 / 5) / 3.5
  EXPECT_NEAR(f[7], 0.7142857, 1e-6);          // lgrad over places 2, 3, 4 (cutoff 2): (3/7 + 1) / 2
  EXPECT_NEAR(f[8], 0.6756757, 1e-6);          // lcoef: r^2 of x (1, 0, 1) and y (3/7, 0, 1)
  // Normalised first: va unchanged (a ratio), grad over the range.
  const auto n = factorsOf({3, 1, 2, 0.5, 4}, "va,grad", true);
  EXPECT_NEAR(n[0], 0.5 / 3.5, 1e-6);
  EXPECT_NEAR(n[1], 5.0 / 3.5, 1e-6);
}

TEST(CarsonIntegrity, EndsTiesAndFlatRowsFollowTheStatedRules) {
  auto at = [](const std::vector<float>& row) { return factorsOf(row, "va,grad"); };
  auto start = at({0.2f, 1, 0.5f, 2});  // minimum at the start: its one neighbour
  EXPECT_NEAR(start[0], 0.3 / 1.8, 1e-6);
  EXPECT_NEAR(start[1], 0.8, 1e-6);
  auto end = at({2, 1, 3, 0.4f});  // at the end
  EXPECT_NEAR(end[0], 0.6 / 2.6, 1e-6);
  EXPECT_NEAR(end[1], 2.6, 1e-6);
  auto tie = at({1, 0.5f, 0.5f, 1});  // two equal minima: no separation; the first is the match
  EXPECT_NEAR(tie[0], 0.0, 1e-6);
  EXPECT_NEAR(tie[1], 0.5, 1e-6);
  EXPECT_NEAR(at({1, 2, 3})[0], 1.0, 1e-6);  // one minimum: the whole range separates it
  const auto flat = factorsOf({2, 2, 2}, "va,grad,dlows,smean,sstd");
  EXPECT_EQ(flat, (std::vector<float>{0, 0, 1.0f / 3, 0, 0}));  // no range: 0; the middle is the one low
}

TEST(CarsonIntegrity, AreaUsesAWindowRoundedHalfToEven) {
  // N = 250: w = round(2.5) = 2, so [m - 2, m + 2); the 0.8 at m - 3 stays out.
  std::vector<float> row(250, 1.0f);
  row[70] = 0, row[69] = 0.25f, row[71] = 0.5f, row[10] = 0.5f, row[67] = 0.8f;
  EXPECT_NEAR(factorsOf(row, "area")[0], 2.25 / 2.95, 1e-6);
}

TEST(CarsonIntegrity, BadFactorListsAreNamed) {
  EXPECT_THROW(factorsOf({1, 2, 3}, "va,slope"), std::exception);
  EXPECT_THROW(factorsOf({1, 2, 3}, "va,va"), std::exception);
}

}  // namespace

namespace {

// A monitor trained on a sharp valley (va, grad large: a right match) against a flat row (a wrong one).
std::unique_ptr<advpr::Detector> trainedMonitor(int accept_after, const std::filesystem::path& model) {
  auto detector = test_support::make<advpr::Detector>("carson_integrity", {{"accept_after", accept_after}});
  auto* learned = dynamic_cast<advpr::LearnedDetector*>(detector.get());
  advpr::FeatureMatrix x(40, 2);
  std::vector<int> labels;
  for (int r = 0; r < 40; ++r) {
    const bool wrong = r % 2 == 1;
    x(r, 0) = wrong ? 0.05f + 0.001f * r : 0.8f + 0.001f * r;
    x(r, 1) = wrong ? 0.1f : 1.5f;
    labels.push_back(wrong);
  }
  learned->train(x, labels, 7, {{"key", "test"}}, model);
  return detector;
}

TEST(CarsonIntegrity, TheSvmFlagsWrongMatchesAndHistoryDelaysAcceptance) {
  const auto model = std::filesystem::temp_directory_path() / "advpr-carson-test.yml";
  const std::vector<float> sharp{1, 1, 0.1f, 1, 1}, flat{1, 0.96f, 0.95f, 0.97f, 0.955f};
  auto verdict = [](advpr::Detector& d, const std::vector<float>& row) {
    advpr::DetectionInput in;
    in.distances = row.data();
    in.reference_count = static_cast<int>(row.size());
    advpr::Rng rng(1);
    return d.detect(in, rng);
  };
  auto plain = trainedMonitor(1, model);
  const auto right = verdict(*plain, sharp), wrong = verdict(*plain, flat);
  EXPECT_FALSE(right.attacked) << right.score;
  EXPECT_TRUE(wrong.attacked) << wrong.score;
  EXPECT_GT(wrong.score, right.score);  // Platt's probability of a wrong match
  // accept_after 3: two accepted verdicts are not enough, the third is; a rejection starts over.
  auto history = trainedMonitor(3, model);
  std::vector<bool> flags;
  for (const auto* row : {&sharp, &sharp, &sharp, &sharp, &flat, &sharp, &sharp, &sharp})
    flags.push_back(verdict(*history, *row).attacked);
  EXPECT_EQ(flags, (std::vector<bool>{true, true, false, false, true, true, true, false}));
  history->reset();
  EXPECT_TRUE(verdict(*history, sharp).attacked);
  std::filesystem::remove(model);
}

}  // namespace
