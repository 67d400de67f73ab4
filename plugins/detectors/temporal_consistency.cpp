// A real detector from the robot's own motion: the VPR estimate should lie
// where the last accepted estimate plus the odometry driven since puts it.
// A jump larger than `tolerance` plus `drift_allowance` of the distance
// driven is flagged (the consistency check of VPR integrity monitoring, e.g.
// Carson et al., "Predicting to improve", 2023; odometry-gated loop closure in
// SLAM). After `max_consecutive` flags in a row it accepts again, so one wrong
// accepted fix cannot lock the robot out of re-localising.
#include <advpr/detector.hpp>

#include <cmath>

namespace advpr {
namespace {
class TemporalConsistency : public ClonableDetector<TemporalConsistency> {
 public:
  explicit TemporalConsistency(const Params& p)
      : tolerance_(p.getDouble("tolerance")), drift_allowance_(p.getDouble("drift_allowance")),
        max_consecutive_(p.get<int>("max_consecutive")) {}
  bool needsDistances() const override { return false; }
  void reset() override { consecutive_ = 0; }
  DetectionReport detect(const DetectionInput& input, Rng&) override {
    if (!input.previous_estimate) return {false, 0.0};  // nothing to be consistent with yet
    const double predicted = *input.previous_estimate + input.odometry;
    const double allowed = tolerance_ + drift_allowance_ * std::abs(input.odometry);
    const double score = std::abs(input.matched_position - predicted) / allowed;
    bool flagged = score > 1.0;
    if (flagged && max_consecutive_ > 0 && consecutive_ >= max_consecutive_) flagged = false;
    consecutive_ = flagged ? consecutive_ + 1 : 0;
    return {flagged, std::isfinite(score) ? score : 0.0};
  }

 private:
  double tolerance_, drift_allowance_;
  int max_consecutive_;
  int consecutive_ = 0;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::TemporalConsistency>("temporal_consistency",
      "flags a VPR estimate that jumps away from the last accepted estimate + odometry",
      {advpr::doubleParam("tolerance", 5.0, 0.0, 1e12, "allowed jump at zero distance driven (route units)"),
       advpr::doubleParam("drift_allowance", 0.15, 0.0, 10.0, "extra allowed jump per unit driven since the fix"),
       advpr::intParam("max_consecutive", 5, 0, 1000000,
                       "accept again after this many flags in a row (0: never)")});
}
