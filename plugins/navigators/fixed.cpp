// The baseline (paper IV-B): one operating state for the whole traverse.
#include "state_lookup.hpp"

namespace advpr {
namespace {
class FixedNavigator : public Navigator {
 public:
  explicit FixedNavigator(const Params& p) : name_(p.getString("state")) {}
  void reset(const NavigatorSetup& setup) override {
    state_ = name_.empty() ? setup.initial_state : stateIndex(setup, name_, "fixed");
  }
  int decide(const NavigatorObservation&, Rng&) override { return state_; }

 private:
  std::string name_;
  int state_ = 0;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::FixedNavigator>("fixed", "keeps one operating state throughout (the baseline)",
      {advpr::stringParam("state", "", {}, "state to hold; empty = the scenario's initial state")});
}
