// A real (non-simulated) detector: flags a query whose best match is not
// distinctive, i.e. best / second-best distance above a threshold (Lowe's
// ratio test). Attacks that copy reference values create exactly such
// ambiguous matches.
#include <advpr/detector.hpp>

#include <cmath>

namespace advpr {
namespace {
class MatchRatioDetector : public ClonableDetector<MatchRatioDetector> {
 public:
  explicit MatchRatioDetector(const Params& p) : threshold_(p.getDouble("threshold")) {}
  bool needsDistances() const override { return false; }
  DetectionReport detect(const DetectionInput& input, Rng&) override {
    const double ratio = input.second_distance > 0
                             ? static_cast<double>(input.best_distance) / input.second_distance
                             : 1.0;
    const double score = std::isfinite(ratio) ? ratio : 1.0;
    return {score > threshold_, score};
  }

 private:
  double threshold_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::MatchRatioDetector>("match_ratio",
      "flags queries whose best/second-best match distance ratio exceeds a threshold",
      {advpr::doubleParam("threshold", 0.9, 0.0, 1.0, "ratio above which a query is flagged")});
}
