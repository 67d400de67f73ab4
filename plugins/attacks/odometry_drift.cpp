// A detector-aware "carry-off" attack (issue 39), as a GPS spoofer drags a
// receiver's fix away: each attacked step moves the robot's VPR match a
// little past where its own pose and odometry put it -- by less than the
// robot's consistency check allows -- so every accepted fix becomes the
// anchor of the next and the error grows without a jump to flag.
//
// The query is pushed toward the reference at the chosen offset by copying
// that reference's values at the `fraction` share of dimensions where it
// differs most from the query (a reference-based attack toward a chosen
// place). How far to push: drift_plan.hpp (white box against temporal
// consistency from its parameters, otherwise by probing the robot).
#include "drift_plan.hpp"
#include "place_push.hpp"

namespace advpr {
namespace {

class OdometryDrift : public Attack {
 public:
  explicit OdometryDrift(const Params& p) : plan_(p) {}
  AttackSpace space() const override { return AttackSpace::Feature; }
  bool detectorAware() const override { return true; }

  std::vector<int> attackAdaptive(Eigen::Ref<FeatureRow> q, const FeatureAttackContext& ctx,
                                  const AdaptiveAttackContext& a, Rng&) const override {
    const std::vector<double>& places = *a.reference_position;
    const FeatureRow clean = q;
    const double anchor = place_push::anchorOf(clean, ctx, a);
    auto push = [&](double offset) {
      return place_push::pushToward(q, clean, ctx, place_push::referenceAt(places, anchor + plan_.direction * offset),
                                    ctx.fraction);
    };
    const auto offset = drift::chooseOffset(plan_, a, anchor, [&](double o) {
      push(o);
      return a.probe->probe(FeatureRow(q));
    }, "odometry_drift");
    if (!offset) {  // nothing got through unflagged: send the query clean
      q = clean;
      return {};
    }
    return push(*offset);
  }

 private:
  drift::Settings plan_;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::OdometryDrift>("odometry_drift",
      "detector-aware carry-off: drags the VPR match past the robot's pose + odometry by less than its detector flags",
      advpr::drift::params());
}
