#include <advpr/error.hpp>
#include <advpr/parallel.hpp>

#include "loop/ablation.hpp"
#include "loop/paradigm.hpp"
#include "loop/world.hpp"
#include "plugin/registry.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <mutex>
#include <set>
#include <thread>

namespace {

using test_support::make;

TEST(ThreadLimit, TheRunsThreadsHoldWhileItLivesAndNestedLimitsRestore) {
  // The manifest's `threads` lives in one place: the run's limit, which a parallelFor asked for 0 obeys.
  const int cores = advpr::threadCount(0);
  {
    const advpr::ThreadLimit run(1);
    EXPECT_EQ(advpr::threadCount(0), 1);
    EXPECT_EQ(advpr::threadCount(3), 3) << "an explicit request is not capped";
    {
      const advpr::ThreadLimit inner(4);
      EXPECT_EQ(advpr::threadCount(0), 4);
    }
    EXPECT_EQ(advpr::threadCount(0), 1);
    std::set<std::thread::id> used;
    std::mutex mutex;
    advpr::parallelFor(64, 0, [&](int) {
      std::lock_guard<std::mutex> lock(mutex);
      used.insert(std::this_thread::get_id());
    });
    EXPECT_EQ(used.size(), 1u);
  }
  EXPECT_EQ(advpr::threadCount(0), cores);
}

TEST(SimulatedAad, DetectsAtItsDeclaredRates) {
  auto aad = make<advpr::Detector>("simulated_aad", {{"tp", 0.8}, {"fp", 0.1}});
  const int n = 20000;
  int tp = 0, fp = 0;
  for (int i = 0; i < n; ++i) {
    advpr::Rng rng = advpr::Rng::forEvent(3, 0, advpr::kStreamDetector, i);
    advpr::DetectionInput in;
    in.step = i;
    in.attacked = i % 2 == 0;
    const bool flagged = aad->detect(in, rng).attacked;
    (i % 2 == 0 ? tp : fp) += flagged;
  }
  // 4.5 standard deviations of a binomial with n/2 draws.
  EXPECT_NEAR(tp / (n / 2.0), 0.8, 4.5 * std::sqrt(0.8 * 0.2 / (n / 2)));
  EXPECT_NEAR(fp / (n / 2.0), 0.1, 4.5 * std::sqrt(0.1 * 0.9 / (n / 2)));
}

TEST(SimulatedAad, RefusesToRunWithoutGroundTruth) {
  auto aad = make<advpr::Detector>("simulated_aad");
  advpr::Rng rng(1);
  EXPECT_THROW(aad->detect(advpr::DetectionInput{}, rng), advpr::Error);
}

// Scripted detections drive the probing state machine.
TEST(ProbingNavigator, ProbesEachStateAndKeepsTheQuietOne) {
  auto nav = make<advpr::Navigator>("probing", {{"threshold", std::int64_t{2}}, {"probe_length", std::int64_t{3}}});
  nav->reset({{"slow", "fast"}, 1, {1, 2}});
  // Detections while cruising fast: the third one (count 3 > threshold 2) starts probing.
  // While probing: slow sees no detections, fast sees them all -> continue slow.
  std::vector<int> states;
  int state = 1;
  for (int step = 0; step < 14; ++step) {
    std::optional<advpr::DetectionReport> last;
    if (step > 0) last = advpr::DetectionReport{state == 1, 0.0};  // detected exactly when fast
    advpr::Rng rng(step);
    state = nav->decide({step, state, last, std::nullopt}, rng);
    states.push_back(state);
  }
  // steps 0-2 fast (their detections arrive at steps 1-3), probe slow x3, fast x3, then slow.
  EXPECT_EQ(states, (std::vector<int>{1, 1, 1, 0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0}));
}

TEST(ProbingNavigator, TiesKeepTheCruiseState) {
  auto nav = make<advpr::Navigator>("probing", {{"threshold", std::int64_t{0}}, {"probe_length", std::int64_t{1}}});
  nav->reset({{"slow", "fast"}, 1, {1, 2}});
  advpr::Rng rng(0);
  EXPECT_EQ(nav->decide({0, 1, std::nullopt, std::nullopt}, rng), 1);
  EXPECT_EQ(nav->decide({1, 1, advpr::DetectionReport{true, 1}, std::nullopt}, rng), 0);   // probe slow
  EXPECT_EQ(nav->decide({2, 0, advpr::DetectionReport{false, 0}, std::nullopt}, rng), 1);  // probe fast
  EXPECT_EQ(nav->decide({3, 1, advpr::DetectionReport{false, 0}, std::nullopt}, rng), 1);  // 0 vs 0: keep fast
}

TEST(Zones, BalancedSafeStatesAndUniformZones) {
  std::vector<double> pos;
  for (int i = 0; i < 100; ++i) pos.push_back(i);
  const auto balanced = advpr::ZoneAllocation::Balanced;
  const auto plan = advpr::planZones(pos, 10, 2, balanced, 1, 0);
  EXPECT_EQ(plan.zone_of_query.front(), 0);
  EXPECT_EQ(plan.zone_of_query.back(), 9);
  EXPECT_EQ(plan.zone_of_query[55], 5);
  EXPECT_EQ(std::count(plan.safe_state.begin(), plan.safe_state.end(), 0), 5);
  const auto other = advpr::planZones(pos, 10, 2, balanced, 1, 1);
  EXPECT_NE(plan.safe_state, other.safe_state) << "each trial draws new zones";
}

// The paper's allocation: counts only roughly equal, so some trials have a
// clear majority of one safe state (what makes the baseline lose vehicles).
TEST(Zones, IndependentAllocationVariesTheCounts) {
  std::vector<double> pos;
  for (int i = 0; i < 100; ++i) pos.push_back(i);
  int lopsided = 0, slow = 0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    const auto plan = advpr::planZones(pos, 10, 2, advpr::ZoneAllocation::Independent, 1, t);
    const auto c = std::count(plan.safe_state.begin(), plan.safe_state.end(), 0);
    slow += static_cast<int>(c);
    lopsided += c >= 7;
  }
  // P(>= 7 of 10) = 176/1024 = 17%; the mean share is 1/2.
  EXPECT_NEAR(lopsided / static_cast<double>(trials), 0.172, 0.06);
  EXPECT_NEAR(slow / (10.0 * trials), 0.5, 0.03);
}

TEST(Odometry, ExactWithoutDriftAndDriftingLinearlyWithDistance) {
  std::vector<double> pos;
  for (int i = 0; i < 201; ++i) pos.push_back(2.0 * i);
  EXPECT_EQ(advpr::odometerReadings(pos, {}, {0.0, 0.0}, 1, 0), std::vector<double>(pos.begin(), pos.end()));
  const advpr::OdometrySpec model{0.05, 0.1};
  EXPECT_EQ(advpr::odometerReadings(pos, {}, model, 1, 3), advpr::odometerReadings(pos, {}, model, 1, 3)) << "common random numbers";
  // Error after 400 units: sd = sqrt((0.05 * 400)^2 + 0.1^2 * 2 * 400) = 20.2.
  double sq = 0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    const double e = advpr::odometerReadings(pos, {}, model, 1, t).back() - pos.back();
    sq += e * e;
  }
  EXPECT_NEAR(std::sqrt(sq / trials), 20.2, 1.5);
}

// A small paradigm: identical results at 1 and 2 threads, and the AAD
// attacks fewer queries than the baseline.
TEST(Paradigm, DeterministicAcrossThreadsAndDetectorsHelp) {
  const int n = 400, dim = 32;
  advpr::Rng rng(5);
  std::vector<advpr::DescriptorData> descs(1);
  descs[0].label = "toy";
  descs[0].reference.resize(n, dim);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < dim; ++c) descs[0].reference(r, c) = static_cast<float>(rng.uniform());
  descs[0].query = descs[0].reference.array() + 0.01f;
  descs[0].index = std::make_unique<advpr::ReferenceIndex>(descs[0].reference, descs[0].query, advpr::MatchMetric::Euclidean);
  advpr::ParadigmInputs in;
  in.descriptors = &descs;
  for (int i = 0; i < n; ++i) in.reference_position.push_back(i), in.query_position.push_back(i);
  std::shared_ptr<const advpr::Attack> attack = make<advpr::Attack>("reference");
  in.attacks = {{"reference", attack}};
  auto factory = [](const std::string& nav, std::map<std::string, advpr::ParamValue> p) {
    return [nav, p] { return make<advpr::Navigator>(nav, p); };
  };
  in.methods.push_back({"baseline", {}, factory("fixed", {{"state", std::string("fast")}})});
  std::shared_ptr<const advpr::Detector> aad =
      make<advpr::Detector>("simulated_aad", {{"tp", 0.95}, {"fp", 0.05}});
  in.methods.push_back({"aad_95", {aad}, factory("probing", {{"threshold", std::int64_t{5}}, {"probe_length", std::int64_t{5}}})});
  in.scenario.zones = 4;
  in.trials = 20;
  const auto one = [&] {
    const advpr::ThreadLimit limit(1);
    return advpr::runParadigm(in);
  }();
  const auto two = [&] {
    const advpr::ThreadLimit limit(2);
    return advpr::runParadigm(in);
  }();
  // The reference path (each attacked query matched on its own, on first
  // use) gives what the batched path gives, bit for bit.
  setenv("ADVPR_PER_QUERY_MATCHING", "1", 1);
  const auto per_query = advpr::runParadigm(in);
  unsetenv("ADVPR_PER_QUERY_MATCHING");
  for (int m = 0; m < 2; ++m) {
    EXPECT_EQ(one.cells[0][m].errors, two.cells[0][m].errors);
    EXPECT_EQ(one.cells[0][m].trials, two.cells[0][m].trials);
    EXPECT_EQ(one.cells[0][m].errors, per_query.cells[0][m].errors);
    EXPECT_EQ(one.cells[0][m].trials, per_query.cells[0][m].trials);
  }
  auto meanOf = [&](int m, const char* key) {
    double s = 0;
    for (const auto& t : one.cells[0][m].trials)
      for (const auto& [k, v] : t) if (k == key) s += v;
    return s / one.cells[0][m].trials.size();
  };
  EXPECT_NEAR(meanOf(0, "attacked_share"), 0.4, 0.06);
  EXPECT_LT(meanOf(1, "attacked_share"), meanOf(0, "attacked_share") - 0.05);
  EXPECT_LT(meanOf(1, "mean_error"), meanOf(0, "mean_error"));
}

}  // namespace
