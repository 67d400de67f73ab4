// A detector-aware "carry-off" attack (issue 39), as a GPS spoofer drags a
// receiver's fix away: each attacked step moves the robot's VPR match a
// little past where its own pose and odometry put it -- by less than the
// robot's consistency check allows -- so every accepted fix becomes the
// anchor of the next and the error grows without a jump to flag.
//
// The query is pushed toward the reference at the chosen offset by copying
// that reference's values at the `fraction` share of dimensions where it
// differs most from the query (a reference-based attack toward a chosen
// place). How far to push:
// - black box (query_budget probes per step): doubling offsets from
//   `first_offset` until the deployed detector flags one, then bisection
//   between the farthest unflagged and the nearest flagged; it sends the
//   unflagged candidate whose match lies farthest along, or leaves the query
//   clean when every candidate was flagged (an attacker who holds back).
// - white box against temporal_consistency: `step_share` of the detector's
//   own allowance (tolerance + drift_allowance x odometry), no probe needed;
//   against another detector it searches as in black box (it needs a
//   budget); where no detector runs, it pushes to `max_offset`.
// Before the robot's first fix there is nothing to be consistent with: it
// pushes to `max_offset`.
#include "place_push.hpp"

#include <advpr/error.hpp>

#include <algorithm>
#include <cmath>

namespace advpr {
namespace {

class OdometryDrift : public Attack {
 public:
  explicit OdometryDrift(const Params& p)
      : direction_(p.getString("direction") == "backward" ? -1.0 : 1.0), first_offset_(p.getDouble("first_offset")),
        max_offset_(p.getDouble("max_offset")), step_share_(p.getDouble("step_share")) {
    if (first_offset_ > max_offset_)
      fail("first_offset {} is beyond max_offset {}; the search starts below its end", first_offset_, max_offset_);
  }
  AttackSpace space() const override { return AttackSpace::Feature; }
  bool detectorAware() const override { return true; }

  std::vector<int> attackAdaptive(Eigen::Ref<FeatureRow> q, const FeatureAttackContext& ctx,
                                  const AdaptiveAttackContext& a, Rng&) const override {
    const std::vector<double>& places = *a.reference_position;
    const FeatureRow clean = q;
    const double anchor = place_push::anchorOf(clean, ctx, a);
    // Nothing to be consistent with yet, or (white box) no detector runs: push to the farthest offset.
    if (!a.robot.last_fix || (a.threat == ThreatModel::WhiteBox && a.detector_plugin.empty()))
      return push(q, clean, ctx, places, anchor + direction_ * max_offset_);
    if (a.threat == ThreatModel::WhiteBox && a.detector_plugin == "temporal_consistency") {
      const double allowed = a.detector_params->getDouble("tolerance") +
                             a.detector_params->getDouble("drift_allowance") * std::abs(a.robot.odometry);
      return push(q, clean, ctx, places, anchor + direction_ * step_share_ * allowed);
    }
    if (!a.probe)
      fail("odometry_drift knows no allowance of detector '{}' without probing it: give the entry a query_budget",
           a.detector_plugin.empty() ? "(none)" : a.detector_plugin);
    return search(q, clean, ctx, places, anchor, *a.probe);
  }

 private:
  static std::vector<int> push(Eigen::Ref<FeatureRow> q, const FeatureRow& clean, const FeatureAttackContext& ctx,
                               const std::vector<double>& places, double target) {
    return place_push::pushToward(q, clean, ctx, place_push::referenceAt(places, target), ctx.fraction);
  }
  // Black box: the farthest offset the deployed detector lets through, within the probe budget.
  std::vector<int> search(Eigen::Ref<FeatureRow> q, const FeatureRow& clean, const FeatureAttackContext& ctx,
                          const std::vector<double>& places, double anchor, DetectorProbe& probe) const {
    double best_gain = 0.0, best_offset = -1.0, good = 0.0, bad = -1.0;
    auto tryOffset = [&](double offset) {
      push(q, clean, ctx, places, anchor + direction_ * offset);
      const ProbeOutcome out = probe.probe(FeatureRow(q));
      const double gain = direction_ * (out.matched_position - anchor);
      if (out.flagged) return false;
      if (gain > best_gain) {
        best_gain = gain;
        best_offset = offset;
      }
      return true;
    };
    for (double offset = first_offset_; probe.remaining() > 0; offset = std::min(2 * offset, max_offset_)) {
      if (!tryOffset(offset)) {
        bad = offset;
        break;
      }
      good = offset;
      if (offset >= max_offset_) break;
    }
    while (bad > 0 && probe.remaining() > 0 && bad - good > 0.5) {  // bisect the first flagged doubling
      const double mid = 0.5 * (good + bad);
      (tryOffset(mid) ? good : bad) = mid;
    }
    if (best_offset < 0) {  // nothing got through unflagged: send the query clean
      q = clean;
      return {};
    }
    return push(q, clean, ctx, places, anchor + direction_ * best_offset);
  }

  double direction_, first_offset_, max_offset_, step_share_;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::OdometryDrift>("odometry_drift",
      "detector-aware carry-off: drags the VPR match past the robot's pose + odometry by less than its detector flags",
      {advpr::stringParam("direction", "forward", {"forward", "backward"}, "which way along the route to drag the fix"),
       advpr::doubleParam("first_offset", 1.0, 1e-6, 1e9, "black box: the first offset probed (route units)"),
       advpr::doubleParam("max_offset", 64.0, 1e-6, 1e9, "the farthest offset pushed to (route units)"),
       advpr::doubleParam("step_share", 0.8, 0.0, 1.0,
                          "white box vs temporal_consistency: share of the detector's allowance used per step")});
}
