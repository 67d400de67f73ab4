// The carry-off drift's plan (issue 39), shared by its feature-space
// (odometry_drift) and image-space (image_drift) attacks: how far past
// where the robot's own pose and odometry put it to drag the VPR match at
// one attacked step.
// - Before the robot's first fix, or (white box) where no detector runs:
//   `max_offset` -- there is nothing to be consistent with.
// - White box against temporal_consistency: `step_share` of the detector's
//   own allowance (tolerance + drift_allowance x odometry), no probe needed.
// - Otherwise (black box, or a white box that knows no allowance): doubling
//   offsets from `first_offset` until the deployed detector flags one, then
//   bisection between the farthest unflagged and the nearest flagged; the
//   unflagged candidate whose match lies farthest along wins, or none (every
//   candidate flagged: the attacker holds back and sends the query clean).
#pragma once
#include <advpr/attack.hpp>
#include <advpr/error.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

namespace advpr::drift {

struct Settings {
  double direction, first_offset, max_offset, step_share;
  explicit Settings(const Params& p)
      : direction(p.getString("direction") == "backward" ? -1.0 : 1.0), first_offset(p.getDouble("first_offset")),
        max_offset(p.getDouble("max_offset")), step_share(p.getDouble("step_share")) {
    if (first_offset > max_offset)
      fail("first_offset {} is beyond max_offset {}; the search starts below its end", first_offset, max_offset);
  }
};

inline std::vector<ParamSpec> params() {
  return {stringParam("direction", "forward", {"forward", "backward"}, "which way along the route to drag the fix"),
          doubleParam("first_offset", 1.0, 1e-6, 1e9, "black box: the first offset probed (route units)"),
          doubleParam("max_offset", 64.0, 1e-6, 1e9, "the farthest offset pushed to (route units)"),
          doubleParam("step_share", 0.8, 0.0, 1.0,
                      "white box vs temporal_consistency: share of the detector's allowance used per step")};
}

// The offset to push to at this step, or none. `tryOffset(offset)` builds
// the candidate at that offset past `anchor` and returns the probe's
// outcome; it is called only when the plan searches.
template <typename Try>
std::optional<double> chooseOffset(const Settings& s, const AdaptiveAttackContext& a, double anchor, Try tryOffset,
                                   const char* who) {
  if (!a.robot.last_fix || (a.threat == ThreatModel::WhiteBox && a.detector_plugin.empty())) return s.max_offset;
  if (a.threat == ThreatModel::WhiteBox && a.detector_plugin == "temporal_consistency")
    return s.step_share * (a.detector_params->getDouble("tolerance") +
                           a.detector_params->getDouble("drift_allowance") * std::abs(a.robot.odometry));
  if (!a.probe)
    fail("{} knows no allowance of detector '{}' without probing it: give the entry a query_budget", who,
         a.detector_plugin.empty() ? "(none)" : a.detector_plugin);
  double best_gain = 0.0, best_offset = -1.0, good = 0.0, bad = -1.0;
  auto passes = [&](double offset) {
    const ProbeOutcome out = tryOffset(offset);
    if (out.flagged) return false;
    const double gain = s.direction * (out.matched_position - anchor);
    if (gain > best_gain) best_gain = gain, best_offset = offset;
    return true;
  };
  for (double offset = s.first_offset; a.probe->remaining() > 0; offset = std::min(2 * offset, s.max_offset)) {
    if (!passes(offset)) {
      bad = offset;
      break;
    }
    good = offset;
    if (offset >= s.max_offset) break;
  }
  while (bad > 0 && a.probe->remaining() > 0 && bad - good > 0.5) {  // bisect the first flagged doubling
    const double mid = 0.5 * (good + bad);
    (passes(mid) ? good : bad) = mid;
  }
  if (best_offset < 0) return std::nullopt;
  return best_offset;
}

}  // namespace advpr::drift
