#include "loop/trial_record.hpp"

#include <advpr/error.hpp>

#include "loop/trial_metric.hpp"
#include "metrics/metrics.hpp"

#include <limits>

namespace advpr {

TrialRecord::TrialRecord(const ParadigmInputs& in, bool simulated, bool has_detector)
    : in_(in), simulated_(simulated), has_detector_(has_detector), count_probes_(hasDetectorAwareAttack(in.attacks)),
      attacked_steps_(in.attacks.size()), attacked_flags_(in.attacks.size()) {}

void TrialRecord::add(const StepRecord& step) {
  attacked_.push_back(step.attacked);
  unsafe_.push_back(step.unsafe);
  rejected_.push_back(step.flagged);
  if (step.estimate) {
    estimate_.push_back(*step.estimate);
    truth_.push_back(step.truth);
  } else {
    ++excluded_;
  }
  ++steps_;
  if (count_probes_ && step.attacked && in_.attacks[static_cast<std::size_t>(step.attack)].attack->detectorAware()) {
    probes_ += step.probes;
    ++attacked_count_;
  }
  if (has_detector_) addDetection(step);
  if (!trialMetrics().empty()) steps_kept_.push_back(step);
}

void TrialRecord::addToClasses(const StepRecord& step) {
  auto count = [&](std::size_t c) {
    class_steps_[c] += 1;
    class_flags_[c] += step.flagged;
  };
  const double tolerances = in_.tolerance > 0 ? step.match_error / in_.tolerance : step.match_error > 0 ? 1e9 : 0;
  const std::size_t size = tolerances <= 1 ? 0 : tolerances <= 5 ? 1 : tolerances <= 25 ? 2 : 3;
  // Offsets into kStepClasses: attacked by size (4), clean wrong by size (3), attacked by run position (3).
  constexpr std::size_t kCleanBySize = 3, kByRunPosition = 7;
  if (step.attacked) {
    count(size);
    const int before = run_length_;  // attacked steps of this run before this one
    count(kByRunPosition + (before == 0 ? 0 : before < 4 ? 1 : 2));
  } else if (size > 0) {
    count(kCleanBySize + size);
  }
}

void TrialRecord::addDetection(const StepRecord& step) {
  addToClasses(step);
  detections_ += step.flagged;
  if (!step.attacked) {
    run_length_ = 0;
    (step.match_correct ? clean_correct_steps_ : clean_wrong_steps_) += 1;
    (step.match_correct ? clean_correct_flags_ : clean_wrong_flags_) += step.flagged;
    return;
  }
  attacked_steps_[step.attack] += 1;
  attacked_flags_[step.attack] += step.flagged;
  // Harmful: the attack left the robot's VPR estimate beyond tolerance.
  (step.match_correct ? harmless_steps_ : harmful_steps_) += 1;
  (step.match_correct ? harmless_flags_ : harmful_flags_) += step.flagged;
  if (run_length_ == 0) {
    attacked_runs_ += 1;
    run_detected_ = false;
  }
  if (step.flagged && !run_detected_) {
    run_detected_ = true;
    detected_runs_ += 1;
    delay_sum_ += run_length_;
  }
  ++run_length_;
}

void TrialRecord::addDetectionProperties(Properties& p) const {
  double steps = 0, flags = 0;
  for (std::size_t a = 0; a < in_.attacks.size(); ++a) {
    steps += attacked_steps_[a];
    flags += attacked_flags_[a];
  }
  p.emplace_back("attacked_steps", steps);
  p.emplace_back("flags_on_attacked", flags);
  p.emplace_back("clean_steps", clean_correct_steps_ + clean_wrong_steps_);
  p.emplace_back("flags_on_clean", clean_correct_flags_ + clean_wrong_flags_);
  for (std::size_t a = 0; a < in_.attacks.size(); ++a) {
    p.emplace_back(kPerAttack.steps + in_.attacks[a].label, attacked_steps_[a]);
    p.emplace_back(kPerAttack.flags + in_.attacks[a].label, attacked_flags_[a]);
  }
  p.insert(p.end(), {{"harmful_steps", harmful_steps_},
                     {"flags_on_harmful", harmful_flags_},
                     {"harmless_steps", harmless_steps_},
                     {"flags_on_harmless", harmless_flags_},
                     {"clean_correct_steps", clean_correct_steps_},
                     {"flags_on_clean_correct", clean_correct_flags_},
                     {"clean_wrong_steps", clean_wrong_steps_},
                     {"flags_on_clean_wrong", clean_wrong_flags_},
                     {"attacked_runs", attacked_runs_},
                     {"detected_runs", detected_runs_},
                     {"detection_delay_sum", delay_sum_}});
  for (std::size_t c = 0; c < kStepClassCount; ++c) {
    p.emplace_back(std::string(kPerStepClass.steps) + kStepClasses[c], class_steps_[c]);
    p.emplace_back(std::string(kPerStepClass.flags) + kStepClasses[c], class_flags_[c]);
  }
}

TrialOutcome TrialRecord::outcome() const {
  TrialOutcome out;
  const auto errors = metrics::alongTrackErrors(estimate_, truth_);
  out.errors.assign(errors.begin(), errors.end());
  const double attacked_share = metrics::share(attacked_);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool none = errors.empty();  // every step excluded
  out.metrics = {
      {"steps", static_cast<double>(steps_)},
      {"mean_error", none ? nan : metrics::mean(errors)},
      {"median_error", none ? nan : metrics::median(errors)},
      {"max_error", none ? nan : metrics::max(errors)},
      {"recall_at_1", none ? nan : metrics::recallAt(errors, in_.tolerance)},
      {"attacked_share", attacked_share},
      {"unsafe_share", metrics::share(unsafe_)},
      {"longest_attack", static_cast<double>(metrics::longestRun(attacked_))},
      {"rejected_share", metrics::share(rejected_)},
      {"excluded_share", static_cast<double>(excluded_) / steps_},
      {"detections", static_cast<double>(detections_)},
      {"state_changes", static_cast<double>(state_changes_)},
      {"loss_of_vehicle", metrics::lossOfVehicle(attacked_share, in_.lov_threshold) ? 1.0 : 0.0},
  };
  auto& p = out.metrics;
  if (count_probes_) {  // the attacker's cost: probes of the robot, per step a detector-aware attack attacked
    p.emplace_back("detector_queries", probes_);
    p.emplace_back("queries_per_adaptive_step", attacked_count_ > 0 ? probes_ / attacked_count_ : nan);
  }
  if (has_detector_) addDetectionProperties(p);
  // 1: the method's detector or navigator reads ground truth (a simulation, not a deployable method).
  p.emplace_back("simulated", simulated_ ? 1.0 : 0.0);
  for (const auto& metric : trialMetrics()) {
    for (const auto& [k, v] : p)
      if (k == metric.name) fail("trial metric '{}' has the name of a built-in property; rename it", metric.name);
    p.emplace_back(metric.name, metric.compute(steps_kept_, in_));
  }
  return out;
}

}  // namespace advpr
