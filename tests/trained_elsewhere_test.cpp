// Trained elsewhere (issue 40; calibration.environments): a learned detector
// trains on other environments' calibration splits, pooled into one model
// that records them; thresholds may come from their clean tuning queries
// (evaluation.thresholds: environments) or from the first N of this one's
// (evaluation.threshold_queries); nothing of the judged environment trains
// the model, and the manifest's mistakes are named.
#include "run/experiment.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/learned_detector.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;

namespace {

const char* kMethods =
    "descriptors:\n  - {plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 4}}\n"
    "attacks:\n  fraction: [0.3, 0.5]\n  list:\n    - {plugin: flat, name: flat, params: {placement: noise}}\n"
    "    - {plugin: random, name: random, params: {placement: noise}}\n"
    "methods:\n  - {name: integrity, detector: {plugin: integrity_monitor}, navigator: {plugin: fixed}}\n";

// An environment: a synthetic route of `frames` frames of its own seed, a detector evaluation.
fs::path environment(const fs::path& work, const std::string& name, int frames, const std::string& extra = "",
                     const std::string& evaluation = "fractions: [0.5], bootstrap: 20") {
  return test_support::routeManifest(work / name, name, frames, 1,
                                     "  name: " + name + "\n  tolerance: 2\nkind: detector_evaluation\n" + kMethods +
                                         extra + "evaluation: {" + evaluation + "}\n");
}

std::string run(const fs::path& manifest, const fs::path& out, const std::vector<std::string>& more = {}) {
  advpr::RunOptions o;
  o.overrides = {"cache_dir=" + (out.parent_path() / "cache").string(), "output=" + out.string()};
  o.overrides.insert(o.overrides.end(), more.begin(), more.end());
  try {
    advpr::runManifestFile(manifest, test_support::plugins(), o);
  } catch (const advpr::Error& e) {
    return e.what();
  }
  return "";
}

// detector_evaluation.csv: (descriptor,detector,attack,fraction,metric) -> value.
std::map<std::string, double> evaluation(const fs::path& out) {
  return test_support::keyedValues(out / "detector_evaluation.csv");
}

TEST(TrainedElsewhere, TheModelLearnsFromTheOtherEnvironmentsAndThresholdsComeFromThem) {
  const fs::path work = fs::temp_directory_path() / "advpr-trained-elsewhere";
  fs::remove_all(work);
  const fs::path a = environment(work, "env_a", 100), b = environment(work, "env_b", 80);
  const fs::path judged = environment(work, "judged", 90,
                                      "calibration: {environments: [\"" + a.string() + "\", \"" + b.string() + "\"]}\n",
                                      "thresholds: environments, fractions: [0.5], bootstrap: 20");
  ASSERT_EQ(run(judged, work / "out"), "");
  // The model names both environments and none of the judged one's data.
  const fs::path model = work / "out" / "detectors" / "integrity--thumb.yml";
  auto detector = test_support::make<advpr::Detector>("integrity_monitor", {{"model", model.string()}});
  auto& learned = dynamic_cast<advpr::LearnedDetector&>(*detector);
  advpr::DetectorSetup setup;
  setup.trained_elsewhere = true;
  learned.fit(setup);
  std::map<std::string, std::string> p(learned.provenance().begin(), learned.provenance().end());
  EXPECT_EQ(p["dataset"], "env_a+env_b");
  EXPECT_NE(p["environments"].find("env_a.yaml"), std::string::npos);
  EXPECT_EQ(p["environment_examples"].find("judged"), std::string::npos);
  // Its stored tuning scores: one per clean tuning query of each environment (alternate blocks of 5 of 40%).
  const auto& tuning = learned.environmentTuningScores();
  EXPECT_EQ(tuning.size(), 20u + 15u);
  // Thresholds at the target FPRs are those scores' quantiles, not the judged environment's.
  const auto thresholds = evaluation(work / "out");
  const double t10 = thresholds.at("thumb,integrity,all,all,threshold@0.1");
  int above = 0;
  for (double s : tuning) above += s > t10;
  EXPECT_LE(above, static_cast<int>(0.1 * tuning.size()) + 1);
  // The judged environment's own tuning split chooses other thresholds; threshold_queries keeps its first 5.
  ASSERT_EQ(run(judged, work / "own", {"evaluation.thresholds=tuning"}), "");
  ASSERT_EQ(run(judged, work / "five", {"evaluation.thresholds=tuning", "evaluation.threshold_queries=5"}), "");
  const double own = evaluation(work / "own").at("thumb,integrity,all,all,threshold@0.1");
  EXPECT_NE(own, t10);
  const std::string md = advpr::readFile(work / "five" / "detector_evaluation.md");
  EXPECT_NE(md.find("/ 5 threshold-tuning queries"), std::string::npos);
  EXPECT_NE(md.find("thresholds from the first 5 clean tuning queries only"), std::string::npos);
  EXPECT_NE(advpr::readFile(work / "out" / "detector_evaluation.md").find("nothing of this one"), std::string::npos);
  // The same model trained the same way: the AUC does not depend on where thresholds come from.
  EXPECT_DOUBLE_EQ(evaluation(work / "own").at("thumb,integrity,all,all,auc"), thresholds.at("thumb,integrity,all,all,auc"));
  fs::remove_all(work);
}

TEST(TrainedElsewhere, MistakesAreNamed) {
  const fs::path work = fs::temp_directory_path() / "advpr-trained-elsewhere-errors";
  fs::remove_all(work);
  const fs::path a = environment(work, "env_a", 60);
  // Thresholds from environments without training elsewhere.
  const fs::path plain = environment(work, "plain", 60, "", "thresholds: environments, bootstrap: 20");
  EXPECT_NE(run(plain, work / "o1").find("was not trained elsewhere"), std::string::npos);
  // An environment without the run's descriptor.
  const fs::path other = test_support::routeManifest(
      work / "other", "other", 60, 1,
      "  tolerance: 2\nkind: detector_evaluation\n"
      "descriptors:\n  - {plugin: thumbnail, name: other_name, params: {width: 16, height: 12, patch: 4}}\n"
      "attacks:\n  list:\n    - {plugin: flat, name: flat}\n"
      "methods:\n  - {name: integrity, detector: {plugin: integrity_monitor}, navigator: {plugin: fixed}}\n");
  const fs::path judged = environment(work, "judged", 60, "calibration: {environments: [\"" + other.string() + "\"]}\n");
  EXPECT_NE(run(judged, work / "o2").find("has no descriptor named 'thumb'"), std::string::npos);
  // An environment that is no file, and threshold_queries where nothing reads them.
  const fs::path missing = environment(work, "missing", 60, "calibration: {environments: [no_such.yaml]}\n");
  EXPECT_NE(run(missing, work / "o3").find("names no_such.yaml, which is not a manifest file"), std::string::npos);
  const fs::path both = environment(work, "both", 60, "", "thresholds: environments, threshold_queries: 20");
  EXPECT_NE(run(both, work / "o4").find("drop one of them"), std::string::npos);
  fs::remove_all(work);
  (void)a;
}

}  // namespace
