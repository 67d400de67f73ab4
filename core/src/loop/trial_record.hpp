// Internal to libadvpr_core: what a trial measures, step by step, against
// ground truth (metrics only: nothing here reaches the robot), and the
// trial's properties made from it.
#pragma once
#include "loop/paradigm.hpp"

#include <iterator>
#include <optional>
#include <vector>

namespace advpr {

struct TrialOutcome {
  Properties metrics;
  std::vector<float> errors;
};

// One step as the metrics see it.
struct StepRecord {
  bool attacked = false;
  bool unsafe = false;
  bool flagged = false;               // the detector rejected the VPR estimate
  bool match_correct = false;         // the VPR estimate lies within tolerance of the truth
  double match_error = 0.0;           // how far the VPR estimate lies from the truth
  int attack = 0;                     // index of the attack (when attacked)
  std::optional<double> estimate;     // the robot's position; empty: excluded
  double truth = 0.0;                 // the true position
  int probes = 0;                     // a detector-aware attack's probes of the robot at this step
};

// Classes of steps a detector's flags are counted in ("steps@<class>",
// "flags@<class>"): by how far the VPR match lies from the truth (in
// tolerances) and by the step's place in a run of attacked steps, so that
// which steps a detector flags can be read beside its rates.
inline constexpr const char* kStepClasses[] = {
    "attacked/error<=1tol", "attacked/error1-5tol", "attacked/error5-25tol", "attacked/error>25tol",
    "clean/error1-5tol",    "clean/error5-25tol",   "clean/error>25tol",     "attacked/run-step1",
    "attacked/run-steps2-4", "attacked/run-steps5+"};
inline constexpr std::size_t kStepClassCount = std::size(kStepClasses);

// Counts named per attack type or per class of steps: the steps (`steps`
// prefix + name) and the detector's flags on them (`flags` prefix + name);
// the summary's rate of the family is `rate` prefix + name.
struct NamedCounts {
  const char *steps, *flags, *rate;
};
inline constexpr NamedCounts kPerAttack{"attacked_steps:", "flags_on_attacked:", "detector_tpr:"};
inline constexpr NamedCounts kPerStepClass{"steps@", "flags@", "detector_flag_rate@"};

class TrialRecord {
 public:
  // `has_detector`: the method has one, so its detections are counted.
  TrialRecord(const ParadigmInputs& in, bool simulated, bool has_detector);
  void add(const StepRecord& step);
  void countStateChange() { ++state_changes_; }
  TrialOutcome outcome() const;

 private:
  void addDetection(const StepRecord& step);
  void addToClasses(const StepRecord& step);
  void addDetectionProperties(Properties& p) const;
  const ParadigmInputs& in_;
  bool simulated_;
  bool has_detector_ = false;
  std::vector<bool> attacked_, unsafe_, rejected_;
  std::vector<double> estimate_, truth_;
  int steps_ = 0, excluded_ = 0, detections_ = 0, state_changes_ = 0;
  bool count_probes_ = false;  // the run has a detector-aware attack
  double probes_ = 0, attacked_count_ = 0;
  // Detections: attacked steps split by whether the attack did harm (the
  // estimate it produced is beyond tolerance) and clean steps by whether the
  // clean match is correct (the integrity view).
  std::vector<double> attacked_steps_, attacked_flags_;  // per attack
  double harmful_steps_ = 0, harmful_flags_ = 0, harmless_steps_ = 0, harmless_flags_ = 0;
  double clean_correct_steps_ = 0, clean_correct_flags_ = 0, clean_wrong_steps_ = 0, clean_wrong_flags_ = 0;
  // Detection delay: steps from the start of a run of attacked steps to its first flag.
  double attacked_runs_ = 0, detected_runs_ = 0, delay_sum_ = 0;
  int run_length_ = 0;
  bool run_detected_ = false;
  double class_steps_[kStepClassCount] = {}, class_flags_[kStepClassCount] = {};
  std::vector<StepRecord> steps_kept_;  // every scored step, when a registered metric reads them
};

}  // namespace advpr
