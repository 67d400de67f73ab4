// Internal: a pose known at message time stamps (a ROS pose or odometry
// topic), read at another stamp (a camera frame's) by linear interpolation
// between the two messages around it, each within a tolerance. One rule for
// the bag unpacker (data/rosbag_module.cpp) and the ROS node (apps/ros), so a
// bag read offline and the same bag played to the node give the same numbers.
#pragma once
#include <advpr/error.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace advpr {

struct PoseSample {  // a pose at a time stamp (seconds)
  double t, x, y, heading;
};

// The pose at `t` from `samples` (sorted by t); `what` names the frame for the error.
inline PoseSample poseAt(const std::vector<PoseSample>& samples, double t, double tolerance, const std::string& what) {
  if (samples.empty()) fail("{} at {:.3f} s: no pose message has arrived", what, t);
  const auto after =
      std::lower_bound(samples.begin(), samples.end(), t, [](const PoseSample& s, double v) { return s.t < v; });
  if (after != samples.end() && after->t == t) return *after;
  const bool inside = after != samples.begin() && after != samples.end();
  const double gap = inside ? std::max(t - std::prev(after)->t, after->t - t)
                            : (after == samples.end() ? t - samples.back().t : samples.front().t - t);
  if (gap > tolerance)
    fail("{} at {:.3f} s: the nearest messages are {:.3f} s away, more than sync_tolerance {} s; record them "
         "faster, or raise sync_tolerance", what, t, gap, tolerance);
  if (!inside) {  // before the first or after the last message, within the tolerance: that message's pose
    PoseSample edge = after == samples.end() ? samples.back() : samples.front();
    edge.t = t;
    return edge;
  }
  const PoseSample& a = *std::prev(after);
  const PoseSample& b = *after;
  const double f = (t - a.t) / (b.t - a.t);
  const double turn = std::remainder(b.heading - a.heading, 2 * M_PI);  // the short way round
  return {t, a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), std::remainder(a.heading + f * turn, 2 * M_PI)};
}

}  // namespace advpr
