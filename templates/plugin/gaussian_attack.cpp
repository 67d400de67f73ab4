// Example third-party attack: adds Gaussian noise of a given standard
// deviation to a share of the query's feature locations (noise or patch).
// It reuses the kernel's location selection, so it honours the attack
// contract checked by advpr's conformance suite.
#include <advpr/location_attack.hpp>

#include <cmath>

namespace {

class GaussianAttack : public advpr::LocationAttack {
 public:
  explicit GaussianAttack(const advpr::Params& p) : LocationAttack(p), sigma_(p.getDouble("sigma")) {}
  advpr::AttackSpace space() const override { return advpr::AttackSpace::Feature; }

 protected:
  bool fillFeatures(Eigen::Ref<advpr::FeatureRow> q, const std::vector<int>& locations,
                    const advpr::FeatureAttackContext&, advpr::Rng& rng) const override {
    for (int loc : locations) {
      // Box-Muller from the kernel's deterministic generator.
      const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
      double step = sigma_ * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
      if (step == 0.0) step = sigma_;  // every reported location really changes
      q[loc] += static_cast<float>(step);
    }
    return true;
  }
  bool fillPixels(cv::Mat&, const std::vector<int>&, const advpr::ImageAttackContext&, advpr::Rng&) const override {
    return false;  // feature space only (space() says so)
  }

 private:
  double sigma_;
};

}  // namespace

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<GaussianAttack>("gaussian", "adds N(0, sigma^2) noise to the selected feature locations",
      {advpr::placementParam(), advpr::doubleParam("sigma", 0.5, 0.0, 1e6, "noise standard deviation")});
}
