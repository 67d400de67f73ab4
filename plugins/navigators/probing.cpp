// The paper's active navigation (IV-B, Fig. 3 right). Counts detections; once
// the count exceeds `threshold`, probes every state for `probe_length` steps
// each (in declared order), counting detections per state, then continues in
// the state with the fewest (ties keep the state held before probing), and
// starts counting afresh. Detections during probing feed only the probe counts.
#include "state_lookup.hpp"

#include <vector>

namespace advpr {
namespace {
class ProbingNavigator : public Navigator {
 public:
  explicit ProbingNavigator(const Params& p)
      : threshold_(p.get<int>("threshold")),
        probe_length_(p.get<int>("probe_length")) {}

  void reset(const NavigatorSetup& setup) override {
    states_ = static_cast<int>(setup.states.size());
    cruise_state_ = setup.initial_state;
    count_ = 0;
    probing_ = false;
  }

  int decide(const NavigatorObservation& obs, Rng&) override {
    const bool detected = obs.detection && obs.detection->attacked;
    if (probing_) {
      if (obs.step > 0 && detected) ++probe_counts_[probe_state_];
      if (++probe_steps_ < probe_length_) return probe_state_;
      probe_steps_ = 0;
      if (++probe_state_ < states_) return probe_state_;
      finishProbe();
      return cruise_state_;
    }
    if (detected && ++count_ > threshold_) {
      probing_ = true;
      probe_state_ = 0;
      probe_steps_ = 0;
      probe_counts_.assign(states_, 0);
      return probe_state_;
    }
    return cruise_state_;
  }

 private:
  void finishProbe() {
    int best = cruise_state_;
    for (int s = 0; s < states_; ++s)
      if (probe_counts_[s] < probe_counts_[best]) best = s;
    cruise_state_ = best;
    probing_ = false;
    count_ = 0;
  }

  int threshold_, probe_length_;
  int states_ = 1, cruise_state_ = 0, count_ = 0;
  bool probing_ = false;
  int probe_state_ = 0, probe_steps_ = 0;
  std::vector<int> probe_counts_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::ProbingNavigator>("probing",
      "counts detections; past a threshold probes each state and keeps the one with fewest detections",
      {advpr::intParam("threshold", 10, 0, 100000, "detections that trigger probing (count must exceed it)"),
       advpr::intParam("probe_length", 10, 1, 100000, "steps spent in each state while probing")});
}
