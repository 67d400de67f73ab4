// The navigator contract.
#include "conformance/common.hpp"

namespace advpr::conformance {

Violations checkNavigator(const LoadedPlugin& p) {
  auto nav = makeAs<Navigator>(p);
  if (!nav) return {p.info.name + ": does not implement advpr::Navigator"};
  Violations v;
  const NavigatorSetup setup{{"slow", "medium", "fast"}, 2, {1, 2, 3}};
  std::vector<int> first;
  for (int pass = 0; pass < 2; ++pass) {
    nav->reset(setup);
    int state = setup.initial_state;
    std::optional<DetectionReport> last;
    for (int step = 0; step < 300; ++step) {
      NavigatorObservation obs;
      obs.step = step;
      obs.previous_state = state;
      obs.detection = last;
      if (nav->needsZoneOracle()) obs.zone = step / 40;
      Rng rng(step);
      state = nav->decide(obs, rng);
      if (state < 0 || state >= 3) {
        v.push_back(fmt::format("{}: chose undeclared state {} at step {}", p.info.name, state, step));
        return v;
      }
      if (pass == 0) first.push_back(state);
      else if (first[step] != state) v.push_back(fmt::format("{}: not deterministic after reset at step {}", p.info.name, step));
      last = DetectionReport{(step * 7) % 5 < 2, 0.5};
    }
  }
  return v;
}

}  // namespace advpr::conformance
