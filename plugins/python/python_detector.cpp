// A Python class as an advpr Detector (docs/python.md, "Detectors").
#include "python_plugins.hpp"

#include <advpr/detector.hpp>

#include <cmath>

namespace advpr::python {
namespace {

// Calibration rows as a (rows, width) float32 array, (0, width) when there are none: the same shape rule
// in a run and in check-plugin (an absent matrix was None, a 0-d array to NumPy code).
py::array rowsOf(const FeatureMatrix* m, Eigen::Index width) {
  if (m && m->rows() > 0) return viewOf(m);
  return py::array_t<float>(std::vector<py::ssize_t>{0, static_cast<py::ssize_t>(width)});
}

// Per calibration row, True where it belongs to the threshold-tuning split (a copy; bool).
py::array tuneFlags(const std::vector<std::uint8_t>* tune) {
  const py::ssize_t n = tune ? static_cast<py::ssize_t>(tune->size()) : 0;
  py::array_t<bool> flags(n);
  auto out = flags.mutable_unchecked<1>();
  for (py::ssize_t k = 0; k < n; ++k) out(k) = (*tune)[static_cast<std::size_t>(k)] != 0;
  return flags;
}

class PythonDetector : public Detector {
 public:
  explicit PythonDetector(PythonInstance instance) : py_(std::move(instance)) {
    withPython(py_.source(), "__init__", [&] {
      needs_distances_ = py_.flag("needs_distances", true);
      needs_images_ = py_.flag("needs_images", false);
      ground_truth_ = py_.flag("uses_ground_truth", false);
      has_fit_ = py_.has("fit");
      has_reset_ = py_.has("reset");
      if (!py_.has("detect")) fail("{} has no detect(self, step) method", describe(py_.source()));
      detect_ = PyRef(py_.object().attr("detect"));
    });
  }
  bool usesGroundTruth() const override { return ground_truth_; }
  bool needsImages() const override { return needs_images_; }
  bool needsDistances() const override { return needs_distances_; }

  void fit(const DetectorSetup& s) override {
    if (!has_fit_) return;
    withPython(py_.source(), "fit", [&] {
      py::object setup = contextType()(
          py::arg("reference") = viewOf(s.reference),
          py::arg("reference_position") = s.reference_position
                                              ? py::object(viewOf(s.reference_position->data(),
                                                                  static_cast<py::ssize_t>(s.reference_position->size())))
                                              : py::object(py::none()),
          py::arg("lazy_reference_images") = lazyImages(s.reference_images), py::arg("unit") = s.unit,
          py::arg("descriptor") = s.descriptor, py::arg("dataset") = s.dataset, py::arg("metric") = s.metric,
          py::arg("calibration_queries") = rowsOf(s.calibration_queries, s.reference ? s.reference->cols() : 0),
          py::arg("calibration_distances") = rowsOf(s.calibration_distances, s.reference ? s.reference->rows() : 0),
          py::arg("calibration_tune") = tuneFlags(s.calibration_tune),
          py::arg("lazy_calibration_images") = lazyImages(s.calibration_images));
      if (!s.reference_images) setup.attr("reference_images") = py::none();
      if (!s.calibration_images) setup.attr("calibration_images") = py::none();
      py_.object().attr("fit")(setup);
    });
  }

  void reset() override {
    if (has_reset_) withPython(py_.source(), "reset", [&] { py_.object().attr("reset")(); });
  }

  DetectionReport detect(const DetectionInput& in, Rng& rng) override {
    const std::uint64_t seed = rng();
    return withPython(py_.source(), "detect", [&] {
      auto none = [] { return py::object(py::none()); };
      py::object step = stepType()(
          in.step, viewOf(in.query, in.dim), in.distances ? py::object(viewOf(in.distances, in.reference_count)) : none(),
          in.matched_reference, in.matched_position, in.best_distance, in.second_distance,
          in.previous_estimate ? py::object(py::float_(*in.previous_estimate)) : none(), in.odometry, in.state,
          in.advance, in.image ? py::object(viewOf(*in.image)) : none(),
          in.attacked ? py::object(py::bool_(*in.attacked)) : none(),
          in.match_correct ? py::object(py::bool_(*in.match_correct)) : none(), seed);
      py::object result = detect_.get()(step);
      DetectionReport report;
      if (!py::isinstance<py::tuple>(result) || py::len(result) != 2)
        fail("{}: detect() returned {}; it returns (flagged, score), e.g. `return score > t, score` (at {})",
             describe(py_.source()), shortRepr(result), methodLocation(py_.source(), "detect"));
      auto pair = result.cast<py::tuple>();
      report.attacked = truthValue(py_.source(), "detect", "the flag", pair[0]);
      report.score = realNumber(py_.source(), "detect", "the score", pair[1]);
      if (!std::isfinite(report.score))
        fail("{}: detect() returned a non-finite score ({}) at step {} (at {}); scores are finite numbers",
             describe(py_.source()), report.score, in.step, methodLocation(py_.source(), "detect"));
      return report;
    });
  }

  std::unique_ptr<Detector> clone() const override { return std::make_unique<PythonDetector>(py_.clone()); }

 private:
  PythonInstance py_;
  PyRef detect_;
  bool needs_distances_ = true, needs_images_ = false, ground_truth_ = false, has_fit_ = false, has_reset_ = false;
};

}  // namespace

std::unique_ptr<PluginBase> makeDetector(PythonInstance instance) {
  return std::make_unique<PythonDetector>(std::move(instance));
}

}  // namespace advpr::python
