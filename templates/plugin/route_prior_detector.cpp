// An out-of-tree detector (ABI 4): it combines the row of
// distances (how much better the match is than the references near where
// the odometry says the robot should be) with the odometry itself. A query
// whose best match lies far from the predicted position, while a reference
// near the prediction is almost as good, is flagged: an attack pulled it.
#include <advpr/detector.hpp>

#include <algorithm>
#include <cmath>

namespace example {

class RoutePriorDetector : public advpr::ClonableDetector<RoutePriorDetector> {
 public:
  explicit RoutePriorDetector(const advpr::Params& p)
      : window_(p.getDouble("window")), margin_(p.getDouble("margin")) {}

  void fit(const advpr::DetectorSetup& setup) override { positions_ = *setup.reference_position; }

  advpr::DetectionReport detect(const advpr::DetectionInput& in, advpr::Rng&) override {
    if (!in.previous_estimate || !in.distances) return {false, 0.0};
    const double predicted = *in.previous_estimate + in.odometry;
    if (std::abs(in.matched_position - predicted) <= window_) return {false, 0.0};
    // Best distance among references within `window` of the prediction.
    float near = INFINITY;
    for (int r = 0; r < in.reference_count; ++r)
      if (std::abs(positions_[r] - predicted) <= window_) near = std::min(near, in.distances[r]);
    if (!std::isfinite(near) || in.best_distance <= 0) return {false, 0.0};
    const double score = near / in.best_distance - 1.0;  // 0: the prediction is as good as the match
    return {score < margin_, std::max(0.0, margin_ - score)};
  }

 private:
  double window_, margin_;
  std::vector<double> positions_;
};

}  // namespace example

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<example::RoutePriorDetector>("route_prior",
      "template: flags a far match when a reference near the odometry's prediction is almost as close",
      {advpr::doubleParam("window", 5.0, 0.0, 1e12, "route distance around the predicted position"),
       advpr::doubleParam("margin", 0.05, 0.0, 10.0, "flag when the predicted place is within this relative distance")});
}
