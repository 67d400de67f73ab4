// 'Flat' attack (paper III-A.1): the selected locations all take one random value.
#include <advpr/location_attack.hpp>

namespace advpr {
namespace {
class FlatAttack : public LocationAttack {
 public:
  using LocationAttack::LocationAttack;

 protected:
  bool fillFeatures(Eigen::Ref<FeatureRow> q, const std::vector<int>& locations,
                    const FeatureAttackContext& ctx, Rng& rng) const override {
    const float value = static_cast<float>(rng.uniform(ctx.value_min, ctx.value_max));
    for (int loc : locations) q[loc] = value;
    return true;
  }
  bool fillPixels(cv::Mat& image, const std::vector<int>& locations, const ImageAttackContext&,
                  Rng& rng) const override {
    std::vector<uchar> colour(image.elemSize());
    for (auto& channel : colour) channel = static_cast<uchar>(rng.below(256));
    for (int loc : locations)
      std::copy(colour.begin(), colour.end(), image.ptr(loc / image.cols) + (loc % image.cols) * colour.size());
    return true;
  }
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::FlatAttack>("flat",
      "selected locations all set to one random value (uniform over the reference's value range)",
      {advpr::placementParam()});
}
