// The real detectors on inputs whose answer is known, the learned detector's
// training round trip, and the loop's realism check on Corridor: a detector
// that flags everything must not beat the simulated AAD at 95% TP.
#include <advpr/error.hpp>
#include <advpr/learned_detector.hpp>

#include "metrics/roc.hpp"
#include "plugin/registry.hpp"
#include "run/experiment.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace {

std::unique_ptr<advpr::Detector> detector(const std::string& name, std::map<std::string, advpr::ParamValue> p = {}) {
  return test_support::make<advpr::Detector>(name, p);
}

TEST(TemporalConsistency, FlagsJumpsAgainstOdometryAndRelocalises) {
  auto tc = detector("temporal_consistency", {{"tolerance", 3.0}, {"drift_allowance", 0.1}, {"max_consecutive", std::int64_t{2}}});
  advpr::Rng rng(1);
  advpr::DetectionInput in;
  in.matched_position = 50;
  EXPECT_FALSE(tc->detect(in, rng).attacked) << "no previous fix: nothing to contradict";
  in.previous_estimate = 10;
  in.odometry = 10;  // predicted 20, allowed 3 + 1 = 4
  in.matched_position = 23;
  EXPECT_FALSE(tc->detect(in, rng).attacked);
  in.matched_position = 25;
  EXPECT_TRUE(tc->detect(in, rng).attacked);
  EXPECT_NEAR(tc->detect(in, rng).score, 5.0 / 4.0, 1e-12);
  EXPECT_FALSE(tc->detect(in, rng).attacked) << "third flag in a row: accepts to re-localise";
}

TEST(FeatureStatistics, OutOfDistributionQueriesScoreHigher) {
  for (const char* statistic : {"zscore", "mahalanobis"}) {
    auto fsd = detector("feature_statistics", {{"statistic", std::string(statistic)}, {"components", std::int64_t{4}}});
    advpr::FeatureMatrix ref = test_support::randomMatrix(200, 12, 3) * 0.1f;
    std::vector<double> positions(200);
    advpr::DetectorSetup setup;
    setup.reference = &ref;
    setup.reference_position = &positions;
    fsd->fit(setup);
    advpr::Rng rng(2);
    std::vector<double> clean, attacked;
    for (int i = 0; i < 50; ++i) {
      advpr::FeatureRow q = test_support::randomMatrix(1, 12, 100 + i) * 0.1f;
      advpr::DetectionInput in;
      in.query = q.data();
      in.dim = 12;
      clean.push_back(fsd->detect(in, rng).score);
      for (int d = 0; d < 4; ++d) q[d] = 0.9f;  // a flat attack on a third of the dimensions
      attacked.push_back(fsd->detect(in, rng).score);
    }
    EXPECT_GT(advpr::metrics::auc(clean, attacked), 0.95) << statistic;
  }
}

TEST(IntegrityMonitor, LearnsSharpFromFlatDistanceRowsAndRecordsItsTraining) {
  auto det = detector("integrity_monitor");
  auto* learned = dynamic_cast<advpr::LearnedDetector*>(det.get());
  ASSERT_NE(learned, nullptr);
  const int n = 60;
  advpr::Rng rng(4);
  // Clean: a sharp valley at the match; attacked: a flat, noisy row.
  auto row = [&](bool attacked, std::vector<float>& d, int& match) {
    match = static_cast<int>(rng.below(n));
    for (int r = 0; r < n; ++r)
      d[r] = attacked ? 1.0f + 0.05f * static_cast<float>(rng.uniform())
                      : 0.3f + 0.02f * std::abs(r - match) + 0.05f * static_cast<float>(rng.uniform());
    d[match] = attacked ? 0.98f : 0.1f;
  };
  std::vector<float> d(n);
  auto input = [&](bool attacked) {
    int match = 0;
    row(attacked, d, match);
    advpr::DetectionInput in;
    in.distances = d.data();
    in.reference_count = n;
    in.matched_reference = match;
    return in;
  };
  const auto names = learned->featureNames();
  advpr::FeatureMatrix x(200, static_cast<Eigen::Index>(names.size()));
  std::vector<int> labels;
  for (int i = 0; i < 200; ++i) {
    const auto f = learned->features(input(i % 2 == 1));
    for (std::size_t k = 0; k < f.size(); ++k) x(i, static_cast<Eigen::Index>(k)) = f[k];
    labels.push_back(i % 2);
  }
  const fs::path model = fs::temp_directory_path() / "advpr-test-integrity.yml";
  learned->train(x, labels, 42, {{"key", "abc"}, {"dataset", "synthetic rows"}}, model);
  EXPECT_EQ(advpr::LearnedDetector::trainingKeyOf(model), "abc");
  std::ifstream file(model);
  std::stringstream text;
  text << file.rdbuf();
  EXPECT_NE(text.str().find("synthetic rows"), std::string::npos) << "the model records its training data";
  EXPECT_NE(text.str().find("seed"), std::string::npos);
  std::vector<double> clean, attacked;
  for (int i = 0; i < 100; ++i) {
    clean.push_back(det->detect(input(false), rng).score);
    attacked.push_back(det->detect(input(true), rng).score);
  }
  EXPECT_GT(advpr::metrics::auc(clean, attacked), 0.95);
  // A model for other features is refused with a message naming the file.
  auto other = detector("image_statistics");
  try {
    dynamic_cast<advpr::LearnedDetector&>(*other).loadModel(model);
    ADD_FAILURE() << "loaded a model trained for other features";
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find(model.string()), std::string::npos) << e.what();
  }
  fs::remove(model);
}

std::map<std::string, double> summary(const fs::path& file) {
  std::map<std::string, double> out;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string d, m, k, v;
    std::getline(ss, d, ',');
    std::getline(ss, m, ',');
    std::getline(ss, k, ',');
    std::getline(ss, v, ',');
    out[d + "/" + m + "/" + k] = std::stod(v);
  }
  return out;
}

// With drifting odometry and no known start, rejecting every estimate leaves
// the robot without any fix: it must not beat a good detector (issue 10).
TEST(LoopRealism, AlwaysFlagLosesToTheSimulatedAadOnCorridor) {
  const fs::path shared = ADVPR_SHARED_DIR;
  if (!fs::exists(shared / "data/corridor/ref"))
    GTEST_SKIP() << "../shared/data/corridor is absent: skipping the real-data loop test";
  const fs::path dir = fs::temp_directory_path() / "advpr-loop-realism";
  fs::create_directories(dir);
  setenv("ADVPR_DATA", fs::absolute(shared / "data").c_str(), 1);
  const fs::path manifest = dir / "always-flag.yaml";
  std::ofstream(manifest) << "name: always-flag\nbase: [" ADVPR_SOURCE_DIR "/experiments/common/paradigm.yaml, " ADVPR_SOURCE_DIR
                             "/experiments/common/corridor.yaml]\n"
                             "report: false\nablation: {with_paradigm: false}\nscenario: {zones: 4}\n"
                             "methods:\n"
                             "  - {name: aad_95, detector: {plugin: simulated_aad, params: {tp: 0.95, fp: 0.05}},\n"
                             "     navigator: {plugin: probing, params: {threshold: 3, probe_length: 3}}}\n"
                             "  - {name: always_flag, detector: {plugin: match_ratio, params: {threshold: 0.0}},\n"
                             "     navigator: {plugin: probing, params: {threshold: 3, probe_length: 3}}}\n";
  advpr::RunOptions options;
  options.force = true;
  options.overrides = {"output=" + (dir / "out").string(), "cache_dir=" + (dir / "cache").string()};
  advpr::Registry registry;
  advpr::runManifestFile(manifest, registry, options);
  const auto s = summary(dir / "out/summary.csv");
  for (const char* d : {"thumbnail-32x24", "hog-64x48"}) {
    const std::string key = d;
    EXPECT_DOUBLE_EQ(s.at(key + "/always_flag/rejected_share"), 1.0);
    EXPECT_GT(s.at(key + "/always_flag/mean_error"), s.at(key + "/aad_95/mean_error")) << d;
  }
  fs::remove_all(dir);
}

}  // namespace

namespace {

// OpenCV's readers trust a model's section; advpr checks it first (api/model_checks.cpp).
TEST(LearnedDetector, AModelOpenCvWouldCrashOnIsRefusedByNameAndAValidSvmLoads) {
  const std::string corpus = std::string(ADVPR_SOURCE_DIR) + "/fuzz/corpus/model/";
  auto trees = test_support::make<advpr::Detector>("integrity_monitor", {{"classifier", std::string("random_trees")}});
  try {  // the fuzzer's finding: var_type renamed, format 2, no trees; RTrees::read read through a null pointer
    dynamic_cast<advpr::LearnedDetector&>(*trees).loadModel(corpus + "random-trees-no-var-type.yml");
    ADD_FAILURE() << "a damaged random-trees model loaded";
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("random-trees-no-var-type.yml: the model's random trees"), std::string::npos)
        << e.what();
  }
  auto svm = test_support::make<advpr::Detector>("integrity_monitor", {{"classifier", std::string("svm_rbf")}});
  auto& learned = dynamic_cast<advpr::LearnedDetector&>(*svm);
  learned.loadModel(corpus + "svm-two-vectors.yml");
  EXPECT_TRUE(learned.hasModel());
  // The fuzzer's finding: class_labels with `rows:z2`; OpenCV's SVM::read allocated 8 GB for it.
  auto svm2 = test_support::make<advpr::Detector>("integrity_monitor", {{"classifier", std::string("svm_rbf")}});
  try {
    dynamic_cast<advpr::LearnedDetector&>(*svm2).loadModel(corpus + "svm-malformed-class-labels.yml");
    ADD_FAILURE() << "a model with a malformed matrix loaded";
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("the model's 'model.class_labels' is not a matrix"), std::string::npos)
        << e.what();
  }
}

}  // namespace
