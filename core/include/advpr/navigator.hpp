// Navigator plugins choose the operating state ("speed") for the next step
// from what the detector reported.
//
// May: keep its own history of detections and states. May not: see ground
// truth (attack labels, true position, safe speeds). Only a navigator that
// declares needsZoneOracle() -- a diagnostic, not a deployable policy -- is
// told which zone it is in.
#pragma once
#include <advpr/detector.hpp>
#include <advpr/plugin.hpp>
#include <advpr/rng.hpp>

#include <optional>
#include <string>
#include <vector>

namespace advpr {

struct NavigatorSetup {
  std::vector<std::string> states;  // declared operating states, by index
  int initial_state = 0;
  std::vector<int> advances;        // query frames each state advances per step (same order as states)
};

// What the navigator knows before choosing the state of step `step`.
struct NavigatorObservation {
  int step = 0;
  int previous_state = 0;                    // state of step - 1 (initial state at step 0)
  std::optional<DetectionReport> detection;  // report on step - 1; empty at step 0 or without detector
  std::optional<int> zone;                   // zone of this step, only for needsZoneOracle() navigators
};

class Navigator : public PluginBase {
 public:
  static constexpr PluginKind kPluginKind = PluginKind::Navigator;  // registrar.add<T>() reads it

 public:
  virtual bool needsZoneOracle() const { return false; }
  virtual void reset(const NavigatorSetup& setup) = 0;
  // Index into setup.states for this step; called before every step.
  virtual int decide(const NavigatorObservation& obs, Rng& rng) = 0;
};

}  // namespace advpr
