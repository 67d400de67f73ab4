// A new experiment kind is one Study and one registerStudy() call (issue 23):
// this file defines "query_census" -- per descriptor, how far each query lies
// from its nearest reference -- and runs it through the real run stage, in
// one process and as two shards, which must merge to the same file.
#include <advpr/atomic_file.hpp>

#include "data/synthetic.hpp"
#include "db/results_db.hpp"
#include "loop/trial_metric.hpp"
#include "run/experiment.hpp"
#include "run/study.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;

namespace {

class CensusMerge final : public advpr::StudyMerge {
 public:
  explicit CensusMerge(const advpr::RunPlan& run) : run_(run) {}
  void add(const advpr::WorkUnit&, const advpr::Part& part) override {
    const auto& j = advpr::StudyOf<advpr::Json>::payloadOf(part);
    csv_ << j.at("descriptor").get<std::string>() << ',' << j.at("queries").get<int>() << ','
         << j.at("mean_distance").get<double>() << '\n';
  }
  advpr::StudyOutput write() override {
    advpr::writeFileAtomic(run_.output / "census.csv", "descriptor,queries,mean_distance\n" + csv_.str());
    return {"\n## Query census\n", 0};
  }

 private:
  const advpr::RunPlan& run_;
  std::ostringstream csv_;
};

class QueryCensus final : public advpr::StudyOf<advpr::Json> {
 public:
  const char* name() const override { return "query_census"; }
  bool runsIn(const advpr::Manifest& m) const override { return m.name == "census"; }
  bool needsMethods() const override { return false; }
  void planUnits(const advpr::Manifest& m, std::size_t queries, std::vector<advpr::WorkUnit>& units) const override {
    for (int d = 0; d < static_cast<int>(m.descriptors.size()); ++d)
      units.push_back({"census-d" + std::to_string(d), name(), d, 0, 1, static_cast<double>(queries)});
  }
  advpr::Json shape(const advpr::Manifest&, std::size_t queries) const override {
    return advpr::Json{{"queries", queries}};
  }
  std::string problemIn(const advpr::RunPlan& run, const advpr::WorkUnit&, const advpr::Part& part) const override {
    const auto& j = advpr::StudyOf<advpr::Json>::payloadOf(part);
    return j.at("queries") == run.shapes.at(name()).at("queries") ? "" : "another traverse's census";
  }
  advpr::UnitOutcome execute(const advpr::StudyInputs& in, const advpr::WorkUnit&,
                             const advpr::UnitProgress&) const override {
    const auto& desc = in.inputs.descriptors.front();
    double sum = 0;
    const int n = static_cast<int>(desc.query.rows());
    for (int i = 0; i < n; ++i) sum += desc.index->clean(i).distance;
    return {advpr::Json{{"descriptor", desc.label}, {"queries", n}, {"mean_distance", sum / n}}, n};
  }
  std::unique_ptr<advpr::StudyMerge> merger(const advpr::RunPlan& run) const override {
    return std::make_unique<CensusMerge>(run);
  }
  std::vector<std::string> resultFiles() const override { return {"census.csv"}; }
  advpr::db::ResultTables databaseTables() const override {
    using advpr::db::Field;
    return {{"census.csv", "census", "census",
             {{"descriptor", Field::Text}, {"queries", Field::Integer}, {"mean_distance", Field::Number}}}};
  }
};

std::string readText(const fs::path& p) { return advpr::readFile(p); }

// A 60-frame synthetic route with a thumbnail descriptor (and `more_descriptors`), one attack, the baseline.
fs::path toyRoute(const fs::path& work, const std::string& name, int trials, const std::string& more_descriptors) {
  // (tolerance continues the dataset mapping the helper writes)
  return test_support::routeManifest(work, name, 60, trials, "  tolerance: 2\ndescriptors:\n"
      "  - {plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 4}}\n" + more_descriptors +
      "attacks:\n  list: [{plugin: flat, name: flat-noise}]\nscenario: {zones: 3}\n"
      "methods:\n  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}\n");
}

}  // namespace

TEST(StudyExtension, ANewKindRunsMergesAndShardsThroughTheRunStage) {
  static const QueryCensus census;
  advpr::registerStudy(census);
  EXPECT_THROW(advpr::registerStudy(census), advpr::Error);  // one study per name

  const fs::path work = fs::temp_directory_path() / "advpr-study-extension";
  const fs::path manifest = toyRoute(work, "census", 4, "  - {plugin: hog, name: hog, params: {width: 32, height: 24, cell: 8}}\n");
  advpr::RunOptions one;
  one.overrides = {"cache_dir=" + (work / "cache").string(), "output=" + (work / "one").string()};
  advpr::runManifestFile(manifest, test_support::plugins(), one);
  const std::string single = readText(work / "one" / "census.csv");
  EXPECT_NE(single.find("\nthumb,60,"), std::string::npos) << single;
  EXPECT_NE(single.find("\nhog,60,"), std::string::npos) << single;
  EXPECT_TRUE(fs::exists(work / "one" / "trials.csv"));  // the paradigm still runs beside it

  advpr::RunOptions shard = one;
  shard.overrides.back() = "output=" + (work / "sharded").string();
  for (int k = 0; k < 2; ++k) {
    shard.shard = {k, 2};
    advpr::runManifestFile(manifest, test_support::plugins(), shard);
  }
  EXPECT_EQ(readText(work / "sharded" / "census.csv"), single);
  EXPECT_EQ(readText(work / "sharded" / "trials.csv"), readText(work / "one" / "trials.csv"));

  // Its table reaches the database beside the kernel's, with no schema change.
  advpr::db::addRuns(work / "results.db", {work / "one"}, advpr::studyTables(), nullptr);
  std::ostringstream rows;
  advpr::db::query(work / "results.db", advpr::studyTables(), "census", {{"descriptor", "hog"}}, rows);
  EXPECT_NE(rows.str().find(",hog,60,"), std::string::npos) << rows.str();
  EXPECT_EQ(rows.str().find(",thumb,"), std::string::npos) << rows.str();  // the filter holds
  fs::remove_all(work);
}

namespace {

TEST(TrialMetricHook, ARegisteredMetricReachesEveryResultFileAndTheDatabase) {
  // Issue 38: a metric is one registration (as OMPL adds a run property), not edits to four files.
  advpr::registerTrialMetric({"longest_clean_run", "longest clean run (steps)", false,
                              [](const std::vector<advpr::StepRecord>& steps, const advpr::ParadigmInputs&) {
                                int run = 0, longest = 0;
                                for (const auto& s : steps) longest = std::max(longest, run = s.attacked ? 0 : run + 1);
                                return static_cast<double>(longest);
                              }});
  struct Unregister {
    ~Unregister() { advpr::unregisterTrialMetric("longest_clean_run"); }
  } unregister;
  EXPECT_THROW(advpr::registerTrialMetric({"longest_clean_run", "", false, [](auto&, auto&) { return 0.0; }}),
               advpr::Error);
  const fs::path work = fs::temp_directory_path() / "advpr-trial-metric";
  const fs::path manifest = toyRoute(work, "metric", 3, "");
  advpr::RunOptions options;
  options.overrides = {"cache_dir=" + (work / "cache").string(), "output=" + (work / "out").string()};
  advpr::runManifestFile(manifest, test_support::plugins(), options);
  const std::string trials = readText(work / "out" / "trials.csv");
  EXPECT_NE(trials.find("thumb,baseline,0,longest_clean_run,"), std::string::npos) << trials;
  EXPECT_NE(readText(work / "out" / "summary.csv").find("thumb,baseline,longest_clean_run,"), std::string::npos);
  EXPECT_NE(readText(work / "out" / "table2.md").find("| longest clean run (steps) |"), std::string::npos);
  advpr::db::addRuns(work / "results.db", {work / "out"}, advpr::studyTables(), nullptr);
  std::ostringstream rows;
  advpr::db::query(work / "results.db", advpr::studyTables(), "summary", {{"metric", "longest_clean_run"}}, rows);
  EXPECT_NE(rows.str().find("longest_clean_run"), std::string::npos) << rows.str();
  fs::remove_all(work);
}

}  // namespace

