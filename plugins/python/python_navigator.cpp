// A Python class as an advpr Navigator (docs/python.md, "Navigators").
#include "python_plugins.hpp"

#include <advpr/navigator.hpp>

namespace advpr::python {
namespace {

class PythonNavigator : public Navigator {
 public:
  explicit PythonNavigator(PythonInstance instance) : py_(std::move(instance)) {
    withPython(py_.source(), "__init__", [&] {
      zone_oracle_ = py_.flag("needs_zone_oracle", false);
      if (!py_.has("decide")) fail("{} has no decide(self, obs) method", describe(py_.source()));
    });
  }
  bool needsZoneOracle() const override { return zone_oracle_; }
  void reset(const NavigatorSetup& s) override {
    withPython(py_.source(), "reset", [&] {
      if (!py_.has("reset")) return;
      py_.object().attr("reset")(contextType()(
          py::arg("states") = s.states, py::arg("initial_state") = s.initial_state, py::arg("advances") = s.advances));
    });
  }
  int decide(const NavigatorObservation& o, Rng& rng) override {
    const std::uint64_t seed = rng();
    return withPython(py_.source(), "decide", [&] {
      py::object detection = py::none();
      if (o.detection) detection = py::make_tuple(o.detection->attacked, o.detection->score);
      py::object obs = contextType()(
          py::arg("step") = o.step, py::arg("previous_state") = o.previous_state, py::arg("detection") = detection,
          py::arg("zone") = o.zone ? py::object(py::int_(*o.zone)) : py::object(py::none()), py::arg("seed") = seed);
      py::object result = py_.object().attr("decide")(obs);
      return wholeNumber(py_.source(), "decide", "the state index", result);
    });
  }

 private:
  PythonInstance py_;
  bool zone_oracle_ = false;
};

}  // namespace

std::unique_ptr<PluginBase> makeNavigator(PythonInstance instance) {
  return std::make_unique<PythonNavigator>(std::move(instance));
}

}  // namespace advpr::python
