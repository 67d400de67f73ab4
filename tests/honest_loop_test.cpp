// Issue 22: the loop hands a real detector nothing a robot would not have,
// the robot's true motion differs from the commanded one, and the loop's
// detection metrics separate harm from noise.
#include "loop/paradigm.hpp"

#include "loop/stream_keys.hpp"
#include "loop/trial.hpp"
#include "loop/trial_record.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace {

using test_support::make;

TEST(TrueMotion, ExactMotionIsTheCommandedFrames) {
  const advpr::TrueMotion exact({0.0, 0.0}, 7, 3);
  double at = 0;
  for (int step = 0; step < 50; ++step) {
    const double next = exact.next(at, step % 2 ? 2 : 1, step);
    EXPECT_EQ(next, at + (step % 2 ? 2 : 1));
    at = next;
  }
  EXPECT_EQ(advpr::TrueMotion::frameAt(at), static_cast<int>(at));
  EXPECT_EQ(advpr::atFrame({0.0, 10.0, 30.0}, 1.0), 10.0);
  EXPECT_EQ(advpr::atFrame({0.0, 10.0, 30.0}, 1.5), 20.0);
  EXPECT_EQ(advpr::atFrame({0.0, 10.0, 30.0}, 7.0), 30.0);
}

TEST(TrueMotion, RealisticMotionSkipsFramesAndDriftsFromTheCommand) {
  // Over many trials: frames are skipped (never repeated), the per-trial speed error
  // moves the end of 100 commanded frames by about speed * 100, and the same
  // (seed, trial) gives the same motion (common random numbers).
  std::set<int> gaps;
  double sum_sq = 0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    const advpr::TrueMotion motion({0.05, 0.2}, 11, t), again({0.05, 0.2}, 11, t);
    double at = 0, check = 0;
    int frame = 0;
    for (int step = 0; step < 50; ++step) {
      at = motion.next(at, 2, step);
      check = again.next(check, 2, step);
      const int f = advpr::TrueMotion::frameAt(at);
      gaps.insert(f - frame);
      frame = f;
    }
    EXPECT_EQ(at, check);
    sum_sq += (at - 100.0) * (at - 100.0);
  }
  EXPECT_TRUE(gaps.count(1) && gaps.count(3)) << "a fast step sometimes skips fewer or more frames than commanded";
  EXPECT_FALSE(gaps.count(0)) << "a step stayed on its frame";
  const double rms = std::sqrt(sum_sq / trials);
  // sqrt((0.05 * 100)^2 + 50 * (0.2 * 2)^2) = 5.6 frames.
  EXPECT_GT(rms, 4.0);
  EXPECT_LT(rms, 7.5);
}

TEST(TrueMotion, EveryStepReachesANewFrameSoATrialHasAtMostOneStepPerFrame) {
  // Issue 37: a slow robot (speed error -50%, 50% per step) once took 201
  // steps on a 200-frame route, and its part was refused. Each step now ends
  // on a later frame than it started on.
  for (int t = 0; t < 200; ++t) {
    const advpr::TrueMotion slow({0.5, 0.5}, 3, t);
    double at = 0;
    int steps = 0;
    for (int step = 0; advpr::TrueMotion::frameAt(at) < 200; ++step, ++steps) {
      const double next = slow.next(at, 1, step);
      ASSERT_GT(advpr::TrueMotion::frameAt(next), advpr::TrueMotion::frameAt(at)) << "trial " << t << " step " << step;
      at = next;
    }
    EXPECT_LE(steps, 200);
  }
}

// Records what a detector is handed at every step.
class Recorder : public advpr::ClonableDetector<Recorder> {
 public:
  struct Seen {
    std::vector<std::set<const float*>> queries, distances;  // per traverse
    bool had_truth = false;
    int steps = 0;
  };
  explicit Recorder(std::shared_ptr<Seen> seen) : seen_(std::move(seen)) {}
  void reset() override {
    seen_->queries.emplace_back();
    seen_->distances.emplace_back();
  }
  advpr::DetectionReport detect(const advpr::DetectionInput& in, advpr::Rng&) override {
    seen_->queries.back().insert(in.query);
    seen_->distances.back().insert(in.distances);
    seen_->had_truth = seen_->had_truth || in.attacked.has_value() || in.match_correct.has_value();
    ++seen_->steps;
    return {false, 0.0};
  }

 private:
  std::shared_ptr<Seen> seen_;
};

struct ToyRoute {
  const advpr::ThreadLimit one_thread{1};  // the recording detectors are not thread-safe
  std::vector<advpr::DescriptorData> descs = std::vector<advpr::DescriptorData>(1);
  advpr::ParadigmInputs in;
  explicit ToyRoute(int n = 60, float noise = 0.01f) {
    advpr::Rng rng(5);
    descs[0].label = "toy";
    descs[0].reference.resize(n, 16);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < 16; ++c) descs[0].reference(r, c) = static_cast<float>(rng.uniform());
    descs[0].query = descs[0].reference;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < 16; ++c) descs[0].query(r, c) += static_cast<float>(noise * rng.normal());
    descs[0].index = std::make_unique<advpr::ReferenceIndex>(descs[0].reference, descs[0].query, advpr::MatchMetric::Euclidean);
    in.descriptors = &descs;
    for (int i = 0; i < n; ++i) in.reference_position.push_back(i), in.query_position.push_back(i);
    std::shared_ptr<const advpr::Attack> attack = make<advpr::Attack>("random");
    in.attacks = {{"random", attack}};
    in.scenario.zones = 3;
    in.trials = 6;
    in.tolerance = 1.0;
  }
  void add(const std::string& name, std::shared_ptr<const advpr::Detector> detector) {
    advpr::MethodFactory f;
    f.name = name;
    if (detector) f.detectors = {std::move(detector)};
    f.navigator = [] { return make<advpr::Navigator>("fixed", {{"state", std::string("fast")}}); };
    in.methods.push_back(std::move(f));
  }
};

double total(const advpr::CellResult& cell, const std::string& key) {
  double s = 0;
  for (const auto& t : cell.trials)
    for (const auto& [k, v] : t)
      if (k == key) s += v;
  return s;
}

TEST(HonestLoop, ADetectorSeesOneBufferAndNoGroundTruth) {
  // The query and distance row live in the runner's buffers: their address
  // says nothing about the frame (it used to be a row of the query matrix).
  ToyRoute route;
  auto seen = std::make_shared<Recorder::Seen>();
  route.add("recorder", std::make_shared<Recorder>(seen));
  advpr::runParadigm(route.in);
  EXPECT_GT(seen->steps, 100);
  // One traverse per trial and the memory probe's (the first trial once more, before the others).
  ASSERT_EQ(seen->queries.size(), static_cast<std::size_t>(route.in.trials + 1));
  for (std::size_t t = 0; t < seen->queries.size(); ++t) {
    EXPECT_EQ(seen->queries[t].size(), 1u) << "the query pointer changed between steps of traverse " << t;
    EXPECT_EQ(seen->distances[t].size(), 1u) << "the distance-row pointer changed between steps of traverse " << t;
  }
  EXPECT_FALSE(seen->had_truth) << "a real detector received ground truth";
}

TEST(HonestLoop, SimulatedMethodsAreMarkedAndDetectionsSplitByHarm) {
  ToyRoute route(60, 0.3f);  // noisy: some clean matches are wrong
  route.add("baseline", nullptr);
  route.add("aad", make<advpr::Detector>("simulated_aad",
                                          {{"tp", 1.0}, {"fp", 0.0}, {"fp_wrong_match", 1.0}}));
  const auto r = advpr::runParadigm(route.in);
  const auto& base = r.cells[0][0];
  const auto& aad = r.cells[0][1];
  EXPECT_EQ(total(base, "simulated"), 0.0);
  EXPECT_EQ(total(aad, "simulated"), static_cast<double>(route.in.trials));
  // The 2x2 of the integrity view adds up, and each rate is what was asked for.
  EXPECT_EQ(total(aad, "harmful_steps") + total(aad, "harmless_steps"), total(aad, "attacked_steps"));
  EXPECT_EQ(total(aad, "clean_correct_steps") + total(aad, "clean_wrong_steps"), total(aad, "clean_steps"));
  EXPECT_GT(total(aad, "clean_wrong_steps"), 0.0);
  EXPECT_GT(total(aad, "clean_correct_steps"), 0.0);
  EXPECT_EQ(total(aad, "flags_on_attacked"), total(aad, "attacked_steps"));
  EXPECT_EQ(total(aad, "flags_on_clean_correct"), 0.0);
  EXPECT_EQ(total(aad, "flags_on_clean_wrong"), total(aad, "clean_wrong_steps"));
  // Flagged at its first step, every attacked run has delay 0.
  EXPECT_EQ(total(aad, "detected_runs"), total(aad, "attacked_runs"));
  EXPECT_EQ(total(aad, "detection_delay_sum"), 0.0);
}

}  // namespace

namespace {

TEST(HonestLoop, UnscoredFramesAreDrivenButCountInNoMetric) {
  ToyRoute route;
  route.add("baseline", nullptr);
  route.in.scenario.motion = {0.0, 0.0};  // exact: a fast step visits every other frame
  const auto all = advpr::runParadigm(route.in);
  route.in.scored_frames.assign(route.in.query_position.size(), 0);
  for (int i = 0; i < 30; ++i) route.in.scored_frames[static_cast<std::size_t>(i)] = 1;
  const auto half = advpr::runParadigm(route.in);
  EXPECT_EQ(total(all.cells[0][0], "steps"), 30.0 * route.in.trials);   // frames 0, 2, ..., 58
  EXPECT_EQ(total(half.cells[0][0], "steps"), 15.0 * route.in.trials);  // frames 0, 2, ..., 28
  EXPECT_EQ(half.cells[0][0].errors.size(), static_cast<std::size_t>(15 * route.in.trials));
}

}  // namespace

namespace {

// Records the first draw of its generator at every step, with the step.
class StreamSpy : public advpr::ClonableDetector<StreamSpy> {
 public:
  explicit StreamSpy(std::shared_ptr<std::vector<std::pair<int, std::uint64_t>>> draws) : draws_(std::move(draws)) {}
  advpr::DetectionReport detect(const advpr::DetectionInput& in, advpr::Rng& rng) override {
    advpr::Rng copy = rng;
    draws_->push_back({in.step, copy()});
    return {false, 0.0};
  }

 private:
  std::shared_ptr<std::vector<std::pair<int, std::uint64_t>>> draws_;
};

// Remembers every query it has seen, across its clones, and flags new ones.
class SeenBefore : public advpr::ClonableDetector<SeenBefore> {
 public:
  explicit SeenBefore(std::shared_ptr<std::set<std::vector<float>>> seen) : seen_(std::move(seen)) {}
  advpr::DetectionReport detect(const advpr::DetectionInput& in, advpr::Rng&) override {
    const bool fresh = seen_->insert(std::vector<float>(in.query, in.query + in.dim)).second;
    return {fresh, fresh ? 1.0 : 0.0};
  }

 private:
  std::shared_ptr<std::set<std::vector<float>>> seen_;
};

}  // namespace

TEST(HonestLoop, ARealDetectorsGeneratorIsKeyedByTheStepUnderThePluginKey) {
  // Issue 37: it was Rng::forEvent(seed, trial, detector, frame): a copy and
  // a few guesses gave the frame. Now (plugin key, trial, detector, step).
  ToyRoute route;
  route.in.scenario.motion = {0.05, 0.2};
  route.in.trials = 1;
  route.in.truth_key = 11;
  route.in.plugin_key = 77;
  auto draws = std::make_shared<std::vector<std::pair<int, std::uint64_t>>>();
  route.add("spy", std::make_shared<StreamSpy>(draws));
  advpr::runParadigm(route.in);
  ASSERT_GT(draws->size(), 20u);
  for (const auto& [step, first] : *draws) {
    EXPECT_EQ(first, advpr::Rng::forEvent(77, 0, advpr::kStreamDetector, static_cast<std::uint64_t>(step))());
    for (std::uint64_t frame = 0; frame < 60; ++frame)
      EXPECT_NE(first, advpr::Rng::forEvent(11, 0, advpr::kStreamDetector, frame)()) << "a truth-keyed draw";
  }
}

TEST(HonestLoop, SealedKeysNeedTheQueryTraversesContent) {
  const auto paper = advpr::streamKeys(2025, "0123456789abcdef", false);
  EXPECT_EQ(paper.truth, 2025u);  // the paper's streams: its manifests keep their numbers
  const auto a = advpr::streamKeys(2025, "0123456789abcdef", true), b = advpr::streamKeys(2025, "0123456789abcdee", true);
  EXPECT_NE(a.truth, a.plugin);
  EXPECT_NE(a.truth, b.truth);
  EXPECT_NE(a.plugin, b.plugin);
  for (std::uint64_t guess = 0; guess < 5000; ++guess) {
    ASSERT_NE(a.truth, guess);
    ASSERT_NE(a.plugin, guess);
  }
}

TEST(HonestLoop, ADetectorThatRemembersEarlierTrialsIsRefused) {
  // Issue 37: a table shared by clones flagged "never seen before" (a clean
  // query is bit-identical in every trial): 92% TPR at 3% FPR, unmarked.
  ToyRoute route;
  route.add("memory", std::make_shared<SeenBefore>(std::make_shared<std::set<std::vector<float>>>()));
  try {
    advpr::runParadigm(route.in);
    FAIL() << "a detector with memory across trials was run";
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("remembers earlier trials"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("method 'memory'"), std::string::npos) << e.what();
  }
}

namespace {

double classTotal(const advpr::CellResult& cell, const char* prefix, const std::string& which) {
  double sum = 0;
  for (const char* c : advpr::kStepClasses)
    if (std::string(c).rfind(which, 0) == 0) sum += total(cell, (std::string(prefix) + c).c_str());
  return sum;
}

TEST(HonestLoop, TheFourRateSimulationSplitsAttacksByHarmAndEveryStepHasItsClass) {
  // Issue 37: a simulation matched on four rates flags harmful and harmless attacks at their
  // own rates, and the classes by error size and by place in an attacked run partition the steps.
  ToyRoute route(60, 0.3f);
  route.add("aad", make<advpr::Detector>("simulated_aad",
                                          {{"tp", 1.0}, {"tp_correct_match", 0.0}, {"fp", 0.0}, {"fp_wrong_match", 1.0}}));
  const auto r = advpr::runParadigm(route.in);
  const auto& aad = r.cells[0][0];
  ASSERT_GT(total(aad, "harmful_steps"), 0.0);
  ASSERT_GT(total(aad, "harmless_steps"), 0.0);
  EXPECT_EQ(total(aad, "flags_on_harmful"), total(aad, "harmful_steps"));
  EXPECT_EQ(total(aad, "flags_on_harmless"), 0.0);
  EXPECT_EQ(classTotal(aad, "steps@", "attacked/error"), total(aad, "attacked_steps"));
  EXPECT_EQ(classTotal(aad, "steps@", "attacked/run-"), total(aad, "attacked_steps"));
  EXPECT_EQ(classTotal(aad, "steps@", "clean/"), total(aad, "clean_wrong_steps"));
  EXPECT_EQ(total(aad, "steps@attacked/error<=1tol"), total(aad, "harmless_steps"));
  EXPECT_EQ(total(aad, "flags@attacked/error<=1tol"), 0.0);
  EXPECT_EQ(classTotal(aad, "flags@", "attacked/error"), total(aad, "harmful_steps"));
  EXPECT_EQ(total(aad, "steps@attacked/run-step1"), total(aad, "attacked_runs"));
}

}  // namespace
