// Random speed per zone (paper IV-B): a diagnostic comparison that draws a new
// random state at the start of every zone. It needs the zone oracle, which a
// real robot does not have.
#include <advpr/error.hpp>
#include <advpr/navigator.hpp>

namespace advpr {
namespace {
class RandomPerZoneNavigator : public Navigator {
 public:
  explicit RandomPerZoneNavigator(const Params&) {}
  bool needsZoneOracle() const override { return true; }
  void reset(const NavigatorSetup& setup) override {
    states_ = static_cast<int>(setup.states.size());
    state_ = setup.initial_state;
    zone_ = -1;
  }
  int decide(const NavigatorObservation& obs, Rng& rng) override {
    if (!obs.zone) fail("random_per_zone needs the zone oracle; the kernel did not pass it");
    if (*obs.zone != zone_) {  // entering a zone (the first one included): draw anew
      state_ = static_cast<int>(rng.below(states_));
      zone_ = *obs.zone;
    }
    return state_;
  }

 private:
  int states_ = 1, state_ = 0, zone_ = -1;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::RandomPerZoneNavigator>("random_per_zone",
      "new random state at each zone start (diagnostic: it is told the zone boundaries)", {});
}
