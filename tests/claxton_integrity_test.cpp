// Claxton et al. 2024's integrity monitor (plugins/detectors/claxton_integrity.cpp):
// each of the 48 statistical features against a hand computation (the
// minimum inside, at either end, a flat vector, the window median cut by
// the vector's end, percentiles rounded half to even); the four vectors D,
// Q, R, V; the MLP trained to flag wrong matches, deterministic for a seed,
// its cautiousness weight, and its model file read back.
#include <advpr/learned_detector.hpp>
#include <advpr/rng.hpp>

#include "statistical_features.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

std::unique_ptr<advpr::Detector> monitor(const std::map<std::string, advpr::ParamValue>& params) {
  return test_support::make<advpr::Detector>("claxton_integrity", params);
}
advpr::LearnedDetector& learned(advpr::Detector& d) { return dynamic_cast<advpr::LearnedDetector&>(d); }

// The 48 features of the distance row `row` (vectors: D).
std::vector<float> featuresOf(const std::vector<float>& row) {
  auto d = monitor({{"vectors", std::string("D")}});
  const float query[1] = {0};
  advpr::DetectionInput in;
  in.distances = row.data();
  in.reference_count = static_cast<int>(row.size());
  in.query = query;
  in.dim = 1;
  return learned(*d).features(in);
}

TEST(ClaxtonIntegrity, EachStatisticalFeatureMatchesAHandComputation) {
  // min 0.5 at index 4 (1-based), max 4, range 3.5, mean 2.1, sd sqrt(1.64); sorted 0.5 1 2 3 4.
  const auto c = featuresOf({3, 1, 2, 0.5f, 4});
  ASSERT_EQ(c.size(), 48u);
  const double r = 3.5;
  EXPECT_NEAR(c[0], 2.1 / r, 1e-6);                // 1 normalised mean
  EXPECT_NEAR(c[1], std::sqrt(1.64) / r, 1e-6);    // 2 normalised sd (population)
  EXPECT_NEAR(c[2], 0.5 / r, 1e-6);                // 3 P0: rank round(0) kept at 1
  EXPECT_NEAR(c[4], 0.5 / r, 1e-6);                // 5 P10: rank round(0.5) = 0 (half to even) -> 1
  EXPECT_NEAR(c[8], 1.0 / r, 1e-6);                // 9 P30: rank round(1.5) = 2
  EXPECT_NEAR(c[12], 1.0 / r, 1e-6);               // 13 P50: rank round(2.5) = 2, not 3
  EXPECT_NEAR(c[16], 3.0 / r, 1e-6);               // 17 P70: rank round(3.5) = 4
  EXPECT_NEAR(c[22], 4.0 / r, 1e-6);               // 23 P100: the maximum
  for (int j = 0; j < 5; ++j) {
    const double sorted[5] = {0.5, 1, 2, 3, 4};
    EXPECT_NEAR(c[23 + j], sorted[j] / r, 1e-6);   // 24-28 smallest
    EXPECT_NEAR(c[28 + j], sorted[4 - j] / r, 1e-6);  // 29-33 largest
  }
  EXPECT_NEAR(c[33], 10.5 / (5 * r), 1e-6);        // 34 normalised sum
  EXPECT_NEAR(c[34], 1 - 0.5 / 4, 1e-6);           // 35 1 - min / max
  EXPECT_NEAR(c[35], (3 - 0.5) / r, 1e-6);         // 36 IQR: P75 = 3 (rank 4), P25 = 0.5 (rank 1)
  EXPECT_NEAR(c[36], (2.1 / r) / 1.0, 1e-6);       // 37 C1 / P50
  EXPECT_NEAR(c[37], (3 - 1) / (3 - 0.5), 1e-6);   // 38 IQR skew
  // Strict interior minima: 1 at index 2 and 0.5 at index 4.
  EXPECT_NEAR(c[38], 0.25 / 5, 1e-6);              // 39 sd of minima values / n
  EXPECT_NEAR(c[39], 1.0 / r, 1e-6);               // 40 sd of minima indices / R
  EXPECT_NEAR(c[40], 0.5 / r, 1e-6);               // 41 (s2 - s1) / R
  EXPECT_NEAR(c[41], -1.0 / r, 1e-6);              // 42 (b2 - b1) / R
  const double v1 = (1 - 0.5) * (2 - 4) / (5 * r);  // V of the minimum at 2; the one at 4 gives 0
  EXPECT_NEAR(c[42], v1 / 2, 1e-6);                // 43 mean V
  EXPECT_NEAR(c[43], 0 - v1, 1e-6);                // 44 range of V
  EXPECT_NEAR(c[44], (2 - 0.5) / r, 1e-6);         // 45 |median(x[k-10..k+10]) - min| / R: median 2
  EXPECT_NEAR(c[45], 2.0 / 5, 1e-6);               // 46 share under that median
  EXPECT_NEAR(c[46], 0.5 / r, 1e-6);               // 47 (s2 - s1) / (s_n - s1)
  EXPECT_NEAR(c[47], 0.5 * (4 + 2) - 0.5, 1e-6);   // 48 gradient at the minimum
}

TEST(ClaxtonIntegrity, TheRadixSortOrdersAsComparisonsDo) {
  // From 256 values the features sort by radix: negatives, both zeros, ties and extremes in order.
  advpr::Rng rng(11);
  std::vector<float> x(1000);
  for (auto& v : x) v = static_cast<float>(rng.normal() * 3);
  x[5] = 0.0f, x[6] = -0.0f, x[7] = x[8] = 1.25f, x[9] = -1e30f, x[10] = 1e30f, x[11] = 1e-40f;
  std::vector<float> expected = x;
  std::sort(expected.begin(), expected.end());
  const auto sorted = advpr::claxton::sortedValues(x.data(), static_cast<int>(x.size()));
  ASSERT_EQ(sorted.size(), expected.size());
  for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], expected[i]) << i;
  // And the features of a long vector are those of its small-vector path (a comparison sort) in effect:
  // the percentiles read the sorted values at their ranks.
  const auto c = advpr::claxton::statisticalFeatures(x.data(), static_cast<int>(x.size()));
  const double range = 2e30;
  EXPECT_NEAR(c[12], expected[499] / range, 1e-12);  // P50: rank round(500) = 500
  EXPECT_NEAR(c[23], -1e30 / range, 1e-12);         // s1
}

TEST(ClaxtonIntegrity, EndsFlatVectorsAndTheWindowFollowTheStatedRules) {
  EXPECT_NEAR(featuresOf({0.2f, 1, 0.5f, 2})[47], 0.8, 1e-6);  // minimum first: its one neighbour
  EXPECT_NEAR(featuresOf({2, 1, 3, 0.4f})[47], 2.6, 1e-6);     // minimum last
  const auto flat = featuresOf({2, 2, 2});  // no range: every ratio over R is 0 (divide by zero -> 0)
  EXPECT_EQ(flat[0], 0.0f);
  EXPECT_EQ(flat[34], 0.0f);   // 1 - 2 / 2
  EXPECT_EQ(flat[37], 0.0f);   // 0 / 0
  EXPECT_EQ(flat[45], 0.0f);   // nothing under the median
  EXPECT_EQ(flat[47], 0.0f);
  std::vector<float> ramp(25);
  for (int i = 0; i < 25; ++i) ramp[i] = static_cast<float>(i);
  const auto w = featuresOf(ramp);  // minimum first: the window is x[1..11] (1-based), median 5
  EXPECT_NEAR(w[44], 5.0 / 24, 1e-6);
  EXPECT_NEAR(w[45], 5.0 / 25, 1e-6);
  EXPECT_EQ(w[38], 0.0f);  // a ramp has no interior minimum
  const auto even = featuresOf({0, 1, 3, 5});  // an even window: the mean of the middle two
  EXPECT_NEAR(even[44], 2.0 / 5, 1e-6);
  EXPECT_NEAR(even[45], 0.5, 1e-6);
}

TEST(ClaxtonIntegrity, TheFourVectorsAreDistancesQueryMatchedReferenceAndTheirDifference) {
  advpr::FeatureMatrix map(2, 3);
  map << 1, 2, 3, 0, 5, 1;
  auto d = monitor({});
  advpr::DetectorSetup setup;
  setup.reference = &map;
  learned(*d).fit(setup);
  const float query[3] = {0.5f, 4, 2}, row[2] = {3, 1};
  advpr::DetectionInput in;
  in.query = query, in.dim = 3, in.distances = row, in.reference_count = 2, in.matched_reference = 1;
  const auto f = learned(*d).features(in);
  ASSERT_EQ(f.size(), 192u);
  EXPECT_EQ(learned(*d).featureNames()[48 + 47], "Q.min_gradient");
  EXPECT_NEAR(f[0 * 48 + 22], 3.0 / 2, 1e-6);  // D: max / range
  EXPECT_NEAR(f[1 * 48 + 22], 4.0 / 3.5, 1e-6);  // Q = (0.5, 4, 2)
  EXPECT_NEAR(f[2 * 48 + 22], 5.0 / 5, 1e-6);  // R = reference 1 = (0, 5, 1)
  EXPECT_NEAR(f[3 * 48 + 23], -1.0 / 2, 1e-6);  // V = R - Q = (-0.5, 1, -1): smallest / range
  EXPECT_THROW(monitor({{"vectors", std::string("D,X")}}), std::exception);
  EXPECT_THROW(monitor({{"vectors", std::string("D,D")}}), std::exception);
}

// Distance rows: a right match has a sharp valley, a wrong one a shallow, noisy one.
std::vector<float> row(bool wrong, int i) {
  std::vector<float> r(30);
  for (int k = 0; k < 30; ++k) r[k] = 1.0f + 0.02f * static_cast<float>((k * 7 + i * 13) % 11);
  r[(i * 5) % 30] = wrong ? 0.93f : 0.2f;
  return r;
}

struct Trained {
  std::unique_ptr<advpr::Detector> detector;
  std::string model_text;
};
// With `ambiguous`, half the rows have a middling valley (0.6), half of those labelled wrong.
Trained train(std::uint64_t seed, double cautiousness, const std::filesystem::path& file, bool ambiguous = false) {
  Trained t{monitor({{"vectors", std::string("D")}, {"epochs", 60}, {"learning_rate", 1e-3},
                     {"cautiousness", cautiousness}}), ""};
  auto& l = learned(*t.detector);
  const float query[1] = {0};
  advpr::FeatureMatrix x(80, 48);
  std::vector<int> labels;
  for (int i = 0; i < 80; ++i) {
    auto r = row(i % 2 == 1, i);
    if (ambiguous && i % 4 >= 2) r[(i * 5) % 30] = 0.6f;
    advpr::DetectionInput in;
    in.distances = r.data(), in.reference_count = 30, in.query = query, in.dim = 1;
    const auto f = l.features(in);
    for (int k = 0; k < 48; ++k) x(i, k) = f[k];
    labels.push_back(i % 2);
  }
  l.train(x, labels, seed, {{"key", "test"}}, file);
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  t.model_text = text.str();
  return t;
}

double probabilityOf(advpr::LearnedDetector& l, const std::vector<float>& r) {
  const float query[1] = {0};
  advpr::DetectionInput in;
  in.distances = r.data(), in.reference_count = 30, in.query = query, in.dim = 1;
  return l.probability(in);
}

TEST(ClaxtonIntegrity, TheMlpLearnsToFlagWrongMatchesDeterministicallyAndReadsBack) {
  const auto file = std::filesystem::temp_directory_path() / "advpr-claxton-test.yml";
  auto a = train(5, 6.0, file);
  auto& l = learned(*a.detector);
  int right_flagged = 0, wrong_flagged = 0;
  for (int i = 100; i < 140; ++i) {
    right_flagged += probabilityOf(l, row(false, i)) > 0.5;
    wrong_flagged += probabilityOf(l, row(true, i)) > 0.5;
  }
  EXPECT_LE(right_flagged, 2);
  EXPECT_GE(wrong_flagged, 38);
  EXPECT_EQ(train(5, 6.0, file).model_text, a.model_text);  // same seed, same weights
  EXPECT_NE(train(6, 6.0, file).model_text, a.model_text);
  // The file (rewritten by seed 5) read back scores as the trained object does.
  train(5, 6.0, file);
  auto fresh = monitor({{"vectors", std::string("D")}, {"model", file.string()}});
  learned(*fresh).fit(advpr::DetectorSetup{});
  EXPECT_DOUBLE_EQ(probabilityOf(learned(*fresh), row(true, 3)), probabilityOf(l, row(true, 3)));
  // A damaged layer is refused by name.
  std::string text = a.model_text;
  const auto at = text.find("w3:");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 3, "w9:");
  std::ofstream(file) << text;
  auto damaged = monitor({{"vectors", std::string("D")}, {"model", file.string()}});
  EXPECT_THROW(learned(*damaged).fit(advpr::DetectorSetup{}), std::exception);
  std::filesystem::remove(file);
}

TEST(ClaxtonIntegrity, CautiousnessWeightsWrongMatchesInTheLoss) {
  // Rows seen both ways in training: the squared error's optimum there is
  // alpha q / (alpha q + 1 - q) with q = 1/2 the wrong share -- 0.5 plain, 0.97 at alpha 30.
  const auto file = std::filesystem::temp_directory_path() / "advpr-claxton-caution.yml";
  auto plain = train(5, 1.0, file, true), cautious = train(5, 30.0, file, true);
  double p_plain = 0, p_cautious = 0;
  for (int i = 0; i < 20; ++i) {
    auto r = row(false, i);
    r[(i * 5) % 30] = 0.6f;
    p_plain += probabilityOf(learned(*plain.detector), r);
    p_cautious += probabilityOf(learned(*cautious.detector), r);
  }
  EXPECT_NEAR(p_plain / 20, 0.5, 0.15);
  EXPECT_GT(p_cautious / 20, p_plain / 20 + 0.15);  // 60 epochs come most of the way to 0.97
  std::filesystem::remove(file);
}

}  // namespace
