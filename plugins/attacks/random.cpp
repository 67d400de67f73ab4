// 'Random' attack (paper III-A.2): each selected location takes its own random value.
#include <advpr/location_attack.hpp>

namespace advpr {
namespace {
class RandomAttack : public LocationAttack {
 public:
  using LocationAttack::LocationAttack;

 protected:
  bool fillFeatures(Eigen::Ref<FeatureRow> q, const std::vector<int>& locations,
                    const FeatureAttackContext& ctx, Rng& rng) const override {
    for (int loc : locations) q[loc] = static_cast<float>(rng.uniform(ctx.value_min, ctx.value_max));
    return true;
  }
  bool fillPixels(cv::Mat& image, const std::vector<int>& locations, const ImageAttackContext&,
                  Rng& rng) const override {
    const std::size_t pixel = image.elemSize();
    for (int loc : locations) {
      uchar* p = image.ptr(loc / image.cols) + (loc % image.cols) * pixel;
      for (std::size_t ch = 0; ch < pixel; ++ch) p[ch] = static_cast<uchar>(rng.below(256));
    }
    return true;
  }
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::RandomAttack>("random",
      "each selected location set to its own random value (uniform over the reference's value range)",
      {advpr::placementParam()});
}
