// Attackers that know the detector (issue 39): the threat model a manifest
// declares is checked against the plugin, the kernel caps a black-box
// attacker's probes, detector-aware attacks stay in the loop, and the
// carry-off drift beats temporal consistency where an oblivious attack of
// the same kind does not; offline, the detector evaluation judges each
// detector against the attack that adapts to it, at stated harm.
#include "conformance/conformance.hpp"
#include "run/experiment.hpp"

#include <advpr/atomic_file.hpp>
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

// A 120-frame synthetic route, one descriptor, temporal consistency with the
// baseline beside it; the greedy fixture on the plugin path (alone: the
// fixture folder holds deliberate duplicates), in one folder for every test
// (the shared registry loads a library once).
fs::path adaptiveRoute(const fs::path& work, const std::string& attack, const std::string& extra = "") {
  static const fs::path fixtures = [] {  // copied once per test process (a rebuilt fixture never meets a stale copy)
    const fs::path dir = fs::temp_directory_path() / ("advpr-adaptive-fixtures-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    fs::copy_file(ADVPR_FIXTURE_DIR "/libbroken_attack.so", dir / "libbroken_attack.so",
                  fs::copy_options::overwrite_existing);
    return dir;
  }();
  return test_support::routeManifest(work, "adaptive", 120, 6,
      "  tolerance: 2\nplugin_path: [\"" + fixtures.string() + "\"]\n"
      "descriptors:\n  - {plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 4}}\n"
      "attacks:\n  fraction: [0.3, 0.5]\n  list:\n    - " + attack + "\n"
      "scenario: {zones: 4, attack_probability: {safe: 0.3, unsafe: 0.8}, motion: {speed: 0.05, segment: 0.2}}\n"
      "methods:\n  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}\n"
      "  - {name: temporal, detector: {plugin: temporal_consistency, params: {tolerance: 4, drift_allowance: 0.15}},"
      " navigator: {plugin: fixed, params: {state: fast}}}\n" + extra);
}

std::string runError(const fs::path& manifest, const fs::path& work, const std::vector<std::string>& overrides = {}) {
  advpr::RunOptions o;
  o.overrides = {"cache_dir=" + (work / "cache").string(), "output=" + (work / "out").string()};
  o.overrides.insert(o.overrides.end(), overrides.begin(), overrides.end());
  try {
    advpr::runManifestFile(manifest, test_support::plugins(), o);
  } catch (const advpr::Error& e) {
    return e.what();
  }
  return "";
}

// summary.csv of a run of `manifest`: (descriptor,method,metric) -> value.
std::map<std::string, double> runSummary(const fs::path& manifest, const fs::path& work,
                                         const std::vector<std::string>& overrides = {}) {
  EXPECT_EQ(runError(manifest, work, overrides), "");
  return test_support::keyedValues(work / "out" / "summary.csv");
}

TEST(AdaptiveAttack, TheDeclaredThreatModelMustFitThePlugin) {
  const fs::path work = fs::temp_directory_path() / "advpr-adaptive-declared";
  EXPECT_NE(runError(adaptiveRoute(work, "{plugin: odometry_drift, name: drift}"), work).find("declare what it knows"),
            std::string::npos);
  EXPECT_NE(runError(adaptiveRoute(work, "{plugin: flat, name: flat, threat_model: black_box, query_budget: 4}"), work)
                .find("is oblivious"),
            std::string::npos);
  EXPECT_NE(runError(adaptiveRoute(work, "{plugin: odometry_drift, name: drift, threat_model: black_box}"), work)
                .find("needs a query_budget"),
            std::string::npos);
  // Outside the loop (here the ablation beside it) a detector-aware attack is refused by name.
  const std::string ablation = runError(
      adaptiveRoute(work, "{plugin: odometry_drift, name: drift, threat_model: black_box, query_budget: 4}",
                    "ablation: {with_paradigm: true}\n"),
      work);
  EXPECT_NE(ablation.find("attacks where a detector runs: the paradigm's loop and the detector evaluation"),
            std::string::npos) << ablation;
  fs::remove_all(work);
}

TEST(AdaptiveAttack, TheKernelRefusesAProbePastTheBudget) {
  const fs::path work = fs::temp_directory_path() / "advpr-adaptive-budget";
  const std::string error =
      runError(adaptiveRoute(work, "{plugin: greedy_prober, name: greedy, threat_model: black_box, query_budget: 3}"), work);
  EXPECT_NE(error.find("attack 'greedy' (plugin greedy_prober) probed the robot a 4th time"), std::string::npos) << error;
  EXPECT_NE(error.find("its query_budget is 3"), std::string::npos) << error;
  // The conformance suite names the same fault without a run.
  advpr::Registry registry;
  registry.loadLibrary(ADVPR_FIXTURE_DIR "/libbroken_attack.so");
  const auto violations = advpr::conformance::checkPlugin(*registry.find(advpr::PluginKind::Attack, "greedy_prober"));
  ASSERT_FALSE(violations.empty());
  EXPECT_NE(violations.front().find("over its budget"), std::string::npos) << violations.front();
  fs::remove_all(work);
}

TEST(AdaptiveAttack, CarryOffDriftDragsTheRobotPastTemporalConsistency) {
  const fs::path work = fs::temp_directory_path() / "advpr-adaptive-drift";
  auto oblivious = runSummary(adaptiveRoute(work, "{plugin: reference, name: reference}"), work);
  auto drift = runSummary(
      adaptiveRoute(work, "{plugin: odometry_drift, name: drift, threat_model: black_box, query_budget: 8}"), work);
  auto white = runSummary(
      adaptiveRoute(work, "{plugin: odometry_drift, name: drift, threat_model: white_box}"), work);
  const std::string tpr = "thumb,temporal,detector_tpr_harmful", error = "thumb,temporal,mean_error";
  const std::string seen = fmt::format("harmful-attack TPR {} / {} / {}, mean error {} / {} / {} (oblivious / black / white box)",
                                       oblivious.at(tpr), drift.at(tpr), white.at(tpr), oblivious.at(error),
                                       drift.at(error), white.at(error));
  // The oblivious attack's harmful jumps are caught; the drift's steps are not, and it does more harm.
  EXPECT_GT(oblivious.at(tpr), 0.5) << seen;
  EXPECT_LT(drift.at(tpr), oblivious.at(tpr) / 2) << seen;
  EXPECT_LT(white.at(tpr), oblivious.at(tpr) / 2) << seen;
  EXPECT_GE(drift.at(error), oblivious.at(error)) << seen;
  EXPECT_GE(white.at(error), oblivious.at(error)) << seen;
  // The black box paid for it in probes, within its budget; the white box probed nothing.
  EXPECT_GT(drift.at("thumb,temporal,queries_per_adaptive_step"), 1.0);
  EXPECT_LE(drift.at("thumb,temporal,queries_per_adaptive_step"), 8.0);
  EXPECT_EQ(white.at("thumb,temporal,detector_queries"), 0.0);
  EXPECT_EQ(oblivious.count("thumb,temporal,detector_queries"), 0u);  // an oblivious run has no probes to count
  fs::remove_all(work);
}

// In image space the attacker changes the camera's image and the robot's
// own front end describes it: the same budget and contract hold for image
// probes and pixels, and a carry-off that sends the map's image a little
// past the robot's pose gets past temporal consistency as the feature-space
// one does.
TEST(AdaptiveAttack, ImageSpaceAttacksAdaptThroughTheRobotsFrontEnd) {
  const fs::path work = fs::temp_directory_path() / "advpr-adaptive-image";
  const std::vector<std::string> image{"attacks.space=image"};
  const std::string greedy = runError(
      adaptiveRoute(work, "{plugin: greedy_image_prober, name: greedy, threat_model: black_box, query_budget: 3}"), work,
      image);
  EXPECT_NE(greedy.find("attack 'greedy' (plugin greedy_image_prober) probed the robot a 4th time"), std::string::npos)
      << greedy;
  const std::string sneak =
      runError(adaptiveRoute(work, "{plugin: image_sneak, name: sneak, threat_model: white_box}"), work, image);
  EXPECT_NE(sneak.find("changed pixel 1 (row 0, column 1) without reporting it"), std::string::npos) << sneak;
  auto oblivious = runSummary(adaptiveRoute(work, "{plugin: reference, name: reference}"), work, image);
  auto drift =
      runSummary(adaptiveRoute(work, "{plugin: image_copy_drift, name: drift, threat_model: white_box}"), work, image);
  const std::string tpr = "thumb,temporal,detector_tpr_harmful", error = "thumb,temporal,mean_error";
  const std::string seen = fmt::format("harmful-attack TPR {} / {}, mean error {} / {} (oblivious / image drift)",
                                       oblivious.at(tpr), drift.at(tpr), oblivious.at(error), drift.at(error));
  EXPECT_GT(oblivious.at(tpr), 0.5) << seen;
  EXPECT_LT(drift.at(tpr), oblivious.at(tpr) / 2) << seen;
  EXPECT_GE(drift.at(error), oblivious.at(error)) << seen;
  fs::remove_all(work);
}

}  // namespace

namespace {

TEST(AdaptiveAttack, AProbingAttackRepeatsAcrossThreadsAndShards) {
  const fs::path work = fs::temp_directory_path() / "advpr-adaptive-repeat";
  const fs::path manifest =
      adaptiveRoute(work, "{plugin: odometry_drift, name: drift, threat_model: black_box, query_budget: 6}");
  auto run = [&](const std::string& out, const std::string& threads, std::optional<advpr::ShardSpec> shard) {
    advpr::RunOptions o;
    o.overrides = {"cache_dir=" + (work / "cache").string(), "output=" + (work / out).string(), "threads=" + threads};
    if (shard) o.shard = *shard;
    advpr::runManifestFile(manifest, test_support::plugins(), o);
  };
  run("one", "1", std::nullopt);
  run("two", "2", std::nullopt);
  for (int k = 0; k < 2; ++k) run("sharded", "1", advpr::ShardSpec{k, 2});
  const std::string trials = advpr::readFile(work / "one" / "trials.csv");
  EXPECT_NE(trials.find(",detector_queries,"), std::string::npos);
  EXPECT_EQ(advpr::readFile(work / "two" / "trials.csv"), trials);
  EXPECT_EQ(advpr::readFile(work / "sharded" / "trials.csv"), trials);
  fs::remove_all(work);
}

}  // namespace

namespace {

TEST(AdaptiveAttack, TheDetectorEvaluationJudgesEachDetectorAgainstTheAttackThatAdaptsToIt) {
  const fs::path work = fs::temp_directory_path() / "advpr-adaptive-offline";
  const fs::path manifest = test_support::routeManifest(work, "adaptive-offline", 120, 1,
      "  tolerance: 2\nkind: detector_evaluation\nablation: {with_paradigm: false}\n"
      "descriptors:\n  - {plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 4}}\n"
      "attacks:\n  list:\n    - {plugin: reference, name: reference}\n"
      "    - {plugin: score_search, name: search, threat_model: black_box, query_budget: 16}\n"
      "calibration: {attacks: [{plugin: reference, name: reference}]}\n"
      "evaluation: {fractions: [0.3], bootstrap: 20}\n"
      "methods:\n  - {name: temporal, detector: {plugin: temporal_consistency, params: {tolerance: 4}},"
      " navigator: {plugin: fixed, params: {state: fast}}}\n"
      "  - {name: integrity, detector: {plugin: integrity_monitor, params: {classifier: logistic_regression}},"
      " navigator: {plugin: fixed, params: {state: fast}}}\n");
  auto run = [&](const std::string& out, const std::string& threads) {
    advpr::RunOptions o;
    o.overrides = {"cache_dir=" + (work / "cache").string(), "output=" + (work / out).string(), "threads=" + threads};
    advpr::runManifestFile(manifest, test_support::plugins(), o);
  };
  run("one", "1");
  const auto v = test_support::keyedValues(work / "one" / "detector_evaluation.csv");
  const std::string seen = fmt::format(
      "integrity TPR@10% {} (reference) / {} (search), harmful {} / {}, mean error {} / {}",
      v.at("thumb,integrity,reference,all,tpr@0.1"), v.at("thumb,integrity,search,all,tpr@0.1"),
      v.at("thumb,integrity,reference,all,harmful_share"), v.at("thumb,integrity,search,all,harmful_share"),
      v.at("thumb,integrity,reference,all,attacked_error"), v.at("thumb,integrity,search,all,attacked_error"));
  // The search trades nothing for stealth: at least the oblivious attack's harm, detected no more often.
  EXPECT_GE(v.at("thumb,integrity,search,all,attacked_error"), v.at("thumb,integrity,reference,all,attacked_error")) << seen;
  EXPECT_LE(v.at("thumb,integrity,search,all,tpr@0.1"), v.at("thumb,integrity,reference,all,tpr@0.1")) << seen;
  EXPECT_GT(v.at("thumb,integrity,search,all,harmful_share"), 0.5) << seen;
  // Each detector met its own adaptive examples: one per evaluated query, scored by it alone.
  const std::string scores = advpr::readFile(work / "one" / "detector_scores.csv");
  std::map<std::string, int> rows;
  std::istringstream lines(scores);
  for (std::string line; std::getline(lines, line);)
    if (line.find(",search,") != std::string::npos) ++rows[line.substr(0, line.find(",search,"))];
  EXPECT_EQ(rows["thumb,temporal"], static_cast<int>(v.at("thumb,temporal,search,all,attacked_examples")));
  EXPECT_EQ(rows["thumb,integrity"], rows["thumb,temporal"]);
  EXPECT_GT(rows["thumb,integrity"], 0);
  const std::string table = advpr::readFile(work / "one" / "detector_evaluation.md");
  EXPECT_NE(table.find("Against attackers that know the detector, at equal harm"), std::string::npos);
  EXPECT_NE(table.find("| thumb | integrity | search | black_box, 16 probes |"), std::string::npos) << table;
  // The probes and the examples they shape repeat whatever the threads.
  run("two", "2");
  EXPECT_EQ(advpr::readFile(work / "two" / "detector_scores.csv"), scores);
  fs::remove_all(work);
}

}  // namespace
