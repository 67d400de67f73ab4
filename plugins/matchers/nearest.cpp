// Single-image nearest neighbour (the paper's VPR): the reference closest to
// the query as seen. The kernel's ReferenceIndex finds it, re-scoring only the
// attacked dimensions of an attacked query; this plugin passes it on.
#include <advpr/place_matcher.hpp>

namespace advpr {
namespace {
class NearestMatcher : public ClonableMatcher<NearestMatcher> {
 public:
  explicit NearestMatcher(const Params&) {}
  bool needsDistances() const override { return false; }
  PlaceEstimate observe(const MatcherObservation& o) override {
    return {o.nearest.index, o.nearest.distance, o.nearest.second_distance};
  }
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::NearestMatcher>("nearest", "single-image nearest neighbour (the paper's matching; the default)", {});
}
