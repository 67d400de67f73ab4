// An out-of-tree detector that calibrates itself: it flags a step whose best
// distance exceeds the (1 - target_fpr) quantile of the best distances of
// the clean calibration queries the kernel hands to fit(). An attack that
// drags the query away from every reference (flat, random) raises the best
// distance; one that copies a reference lowers it and passes (docs/detectors.md).
#include <advpr/detector.hpp>
#include <advpr/error.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace example {

class PercentileDetector : public advpr::ClonableDetector<PercentileDetector> {
 public:
  explicit PercentileDetector(const advpr::Params& p) : target_fpr_(p.getDouble("target_fpr")) {}

  void fit(const advpr::DetectorSetup& setup) override {
    const auto* rows = setup.calibration_distances;
    if (!rows || rows->rows() == 0)
      advpr::fail("percentile_threshold on '{}' needs clean calibration queries; the run has none", setup.descriptor);
    std::vector<float> best(static_cast<std::size_t>(rows->rows()));
    for (Eigen::Index r = 0; r < rows->rows(); ++r) best[static_cast<std::size_t>(r)] = rows->row(r).minCoeff();
    std::sort(best.begin(), best.end());
    // The smallest calibration distance with at most target_fpr of the clean ones above it.
    const auto above = static_cast<std::size_t>(std::floor(target_fpr_ * static_cast<double>(best.size())));
    threshold_ = best[best.size() - 1 - std::min(above, best.size() - 1)];
  }

  advpr::DetectionReport detect(const advpr::DetectionInput& in, advpr::Rng&) override {
    const double score = in.best_distance - threshold_;
    return {score > 0, score};
  }

 private:
  double target_fpr_;
  double threshold_ = 0.0;
};

}  // namespace example

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<example::PercentileDetector>("percentile_threshold",
      "template: flags a best distance above the clean calibration queries' (1 - target_fpr) quantile",
      {advpr::doubleParam("target_fpr", 0.05, 0.001, 0.5, "share of clean calibration queries above the threshold")});
}
