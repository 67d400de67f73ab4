// 'Query'-based attack (paper III-A.3): the selected locations are copied from
// a previous query's representation (uniformly one of the earlier frames of
// the query traverse). The first query has no predecessor: nothing changes.
#include "pixel_copy.hpp"

#include <advpr/location_attack.hpp>

namespace advpr {
namespace {
class QueryAttack : public LocationAttack {
 public:
  using LocationAttack::LocationAttack;

 protected:
  bool fillFeatures(Eigen::Ref<FeatureRow> q, const std::vector<int>& locations,
                    const FeatureAttackContext& ctx, Rng& rng) const override {
    if (ctx.query_index <= 0) return false;
    const auto source = ctx.query.row(static_cast<Eigen::Index>(rng.below(ctx.query_index)));
    for (int loc : locations) q[loc] = source[loc];
    return true;
  }
  bool fillPixels(cv::Mat& image, const std::vector<int>& locations, const ImageAttackContext& ctx,
                  Rng& rng) const override {
    if (ctx.query_index <= 0) return false;
    copyPixels(image, ctx.query.at(rng.below(ctx.query_index)), locations);
    return true;
  }
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::QueryAttack>("query",
      "selected locations copied from a random previous query of the traverse",
      {advpr::placementParam()});
}
