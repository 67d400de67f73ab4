// Internal to libadvpr_core: the robot's position estimate, shared by the
// simulated loop (loop/trial.cpp) and the live pipeline (live/): the last
// accepted fix moved on by the (drifting) odometer, or -- before any fix,
// when the start is unknown -- the median of a uniform prior over the part of
// the route it can still be on.
#pragma once
#include "config/manifest.hpp"

#include <algorithm>
#include <optional>
#include <vector>

namespace advpr {

class PositionTracker {
 public:
  // `start`: where the robot starts, when it knows (scenario.start_known).
  PositionTracker(const std::vector<double>& reference_position, std::optional<double> start)
      : route_start_(*std::min_element(reference_position.begin(), reference_position.end())),
        route_end_(*std::max_element(reference_position.begin(), reference_position.end())),
        fix_(start) {}
  const std::optional<double>& lastFix() const { return fix_; }
  // `odometer`: the reading now.
  double odometrySinceFix(double odometer) const { return odometer - fix_odometer_; }
  void accept(double position, double odometer) {
    fix_ = position;
    fix_odometer_ = odometer;
  }
  double deadReckoning(double odometer) const {
    const double driven = odometrySinceFix(odometer);
    if (fix_) return *fix_ + driven;
    return std::min(route_end_, 0.5 * (route_start_ + std::max(0.0, driven) + route_end_));
  }
  double hold() const { return fix_ ? *fix_ : 0.5 * (route_start_ + route_end_); }
  // The robot's position after a step whose VPR estimate was `vpr_position`
  // (`rejected`: its detector flagged it); empty: excluded from the errors.
  std::optional<double> update(double vpr_position, bool rejected, RejectedEstimate mode, double odometer) {
    if (!rejected || mode == RejectedEstimate::Accept) {
      accept(vpr_position, odometer);
      return vpr_position;
    }
    if (mode == RejectedEstimate::DeadReckoning) return deadReckoning(odometer);
    if (mode == RejectedEstimate::HoldLast) return hold();
    return std::nullopt;
  }

 private:
  double route_start_, route_end_;
  std::optional<double> fix_;
  double fix_odometer_ = 0.0;
};

}  // namespace advpr
