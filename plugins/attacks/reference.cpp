// 'Reference'-based attack (paper III-A.4): the selected locations are copied
// from a random reference's representation. The reference is only read.
#include "pixel_copy.hpp"

#include <advpr/location_attack.hpp>

namespace advpr {
namespace {
class ReferenceAttack : public LocationAttack {
 public:
  using LocationAttack::LocationAttack;

 protected:
  bool fillFeatures(Eigen::Ref<FeatureRow> q, const std::vector<int>& locations,
                    const FeatureAttackContext& ctx, Rng& rng) const override {
    if (ctx.reference.rows() == 0) return false;
    const auto source = ctx.reference.row(static_cast<Eigen::Index>(rng.below(ctx.reference.rows())));
    for (int loc : locations) q[loc] = source[loc];
    return true;
  }
  bool fillPixels(cv::Mat& image, const std::vector<int>& locations, const ImageAttackContext& ctx,
                  Rng& rng) const override {
    if (ctx.reference.empty()) return false;
    copyPixels(image, ctx.reference.at(rng.below(ctx.reference.size())), locations);
    return true;
  }
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::ReferenceAttack>("reference",
      "selected locations copied from a random reference (the reference database is read-only)",
      {advpr::placementParam()});
}
