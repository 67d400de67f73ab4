// A new experiment kind is one Study and one registerStudy() call (issue 23):
// this file defines "query_census" -- per descriptor, how far each query lies
// from its nearest reference -- and runs it through the real run stage, in
// one process and as two shards, which must merge to the same file.
#include <advpr/atomic_file.hpp>

#include "data/synthetic.hpp"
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
    const auto& j = std::get<advpr::Json>(part.payload);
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

class QueryCensus final : public advpr::Study {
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
    const auto& j = std::get<advpr::Json>(part.payload);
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
  advpr::Json payloadJson(const advpr::PartPayload& payload) const override { return std::get<advpr::Json>(payload); }
  advpr::PartPayload payloadFrom(const advpr::Json& j, const fs::path&) const override { return j; }
};

std::string readText(const fs::path& p) { return advpr::readFile(p); }

}  // namespace

TEST(StudyExtension, ANewKindRunsMergesAndShardsThroughTheRunStage) {
  static const QueryCensus census;
  advpr::registerStudy(census);
  EXPECT_THROW(advpr::registerStudy(census), advpr::Error);  // one study per name

  const fs::path work = fs::temp_directory_path() / "advpr-study-extension";
  // (tolerance continues the dataset mapping the helper writes)
  const fs::path manifest = test_support::routeManifest(work, "census", 60, 4, R"yaml(  tolerance: 2
descriptors:
  - {plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 4}}
  - {plugin: hog, name: hog, params: {width: 32, height: 24, cell: 8}}
attacks:
  list: [{plugin: flat, name: flat-noise}]
scenario: {zones: 3}
methods:
  - {name: baseline, navigator: {plugin: fixed, params: {state: fast}}}
)yaml");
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
  fs::remove_all(work);
}
