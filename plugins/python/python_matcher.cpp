// A Python class as an advpr PlaceMatcher (docs/python.md, "Matchers").
#include "python_plugins.hpp"

#include <advpr/place_matcher.hpp>

namespace advpr::python {
namespace {

class PythonMatcher : public PlaceMatcher {
 public:
  explicit PythonMatcher(PythonInstance instance) : py_(std::move(instance)) {
    withPython(py_.source(), "__init__", [&] {
      needs_distances_ = py_.flag("needs_distances", true);
      has_fit_ = py_.has("fit");
      has_reset_ = py_.has("reset");
      if (!py_.has("observe")) fail("{} has no observe(self, obs) method", describe(py_.source()));
    });
  }
  bool needsDistances() const override { return needs_distances_; }
  void fit(const MatcherSetup& s) override {
    if (!has_fit_) return;
    withPython(py_.source(), "fit", [&] {
      const auto n = static_cast<py::ssize_t>(s.reference_position ? s.reference_position->size() : 0);
      py_.object().attr("fit")(contextType()(
          py::arg("reference_position") = s.reference_position ? py::object(viewOf(s.reference_position->data(), n))
                                                               : py::object(py::none()),
          py::arg("unit") = s.unit));
    });
  }
  void reset() override {
    if (has_reset_) withPython(py_.source(), "reset", [&] { py_.object().attr("reset")(); });
  }
  PlaceEstimate observe(const MatcherObservation& o) override {
    return withPython(py_.source(), "observe", [&] {
      py::object obs = contextType()(
          py::arg("step") = o.step,
          py::arg("distances") = o.distances ? py::object(viewOf(o.distances, o.reference_count)) : py::object(py::none()),
          py::arg("reference_count") = o.reference_count, py::arg("nearest") = o.nearest.index,
          py::arg("nearest_distance") = o.nearest.distance, py::arg("second_distance") = o.nearest.second_distance,
          py::arg("odometer") = o.odometer);
      py::object result = py_.object().attr("observe")(obs);
      if (!py::isinstance<py::tuple>(result) || py::len(result) != 3)
        fail("{}: observe() returned {}; it returns (reference, score, second_score) (at {})", describe(py_.source()),
             shortRepr(result), methodLocation(py_.source(), "observe"));
      auto t = result.cast<py::tuple>();
      return PlaceEstimate{wholeNumber(py_.source(), "observe", "the reference", t[0]), static_cast<float>(realNumber(py_.source(), "observe", "the score", t[1])),
                           static_cast<float>(realNumber(py_.source(), "observe", "the second score", t[2]))};
    });
  }
  std::unique_ptr<PlaceMatcher> clone() const override { return std::make_unique<PythonMatcher>(py_.clone()); }

 private:
  PythonInstance py_;
  bool needs_distances_ = true, has_fit_ = false, has_reset_ = false;
};

}  // namespace

std::unique_ptr<PluginBase> makeMatcher(PythonInstance instance) {
  return std::make_unique<PythonMatcher>(std::move(instance));
}

}  // namespace advpr::python
