#include "loop/world.hpp"

#include <advpr/error.hpp>
#include <advpr/rng.hpp>

#include <algorithm>
#include <cmath>

namespace advpr {

ZonePlan planZones(const std::vector<double>& query_position, int zones, int states, ZoneAllocation allocation,
                   std::uint64_t seed, int trial) {
  if (query_position.empty()) fail("the query traverse is empty");
  ZonePlan plan;
  const double start = query_position.front(), length = query_position.back() - start;
  for (double p : query_position) {
    int z = length > 0 ? static_cast<int>(std::floor((p - start) / length * zones)) : 0;
    plan.zone_of_query.push_back(std::clamp(z, 0, zones - 1));
  }
  Rng rng = Rng::forEvent(seed, trial, kStreamZones, 0);
  if (allocation == ZoneAllocation::Independent) {
    // The paper: each zone's safe state drawn at random, counts only roughly equal.
    for (int z = 0; z < zones; ++z) plan.safe_state.push_back(static_cast<int>(rng.below(states)));
    return plan;
  }
  // Balanced allocation (counts differ by at most one), shuffled per trial.
  // A random offset decides which states get the extra zone when zones % states != 0.
  const int offset = static_cast<int>(rng.below(states));
  for (int z = 0; z < zones; ++z) plan.safe_state.push_back((z + offset) % states);
  for (int z = zones - 1; z > 0; --z) std::swap(plan.safe_state[z], plan.safe_state[rng.below(z + 1)]);
  return plan;
}

std::vector<double> odometerReadings(const std::vector<double>& query_position, const std::vector<double>& recorded,
                                     const OdometrySpec& odometry, std::uint64_t seed, int trial) {
  const std::size_t n = query_position.size();
  if (odometry.recorded) {
    if (recorded.size() != n)
      fail("scenario.odometry.source is recorded, but the query traverse recorded no odometry ({} readings for {} "
           "frames); give dataset.query a bag with an odometry_topic, or use source: simulated", recorded.size(), n);
    std::vector<double> reading(recorded);
    for (double& r : reading) r -= recorded.front();
    return reading;
  }
  std::vector<double> reading(n, 0.0);
  // The scale error is drawn once per trial (index n: no frame uses it), the
  // jitter once per frame-to-frame segment, so every method sees the same odometer.
  Rng scale_rng = Rng::forEvent(seed, trial, kStreamOdometry, n);
  const double scale = odometry.drift * scale_rng.normal();
  for (std::size_t f = 1; f < n; ++f) {
    Rng rng = Rng::forEvent(seed, trial, kStreamOdometry, f - 1);
    const double jitter = odometry.jitter * rng.normal();
    const double driven = query_position[f] - query_position[f - 1];
    reading[f] = reading[f - 1] + driven * (1.0 + scale + jitter);
  }
  return reading;
}

}  // namespace advpr
