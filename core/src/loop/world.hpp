// Internal to libadvpr_core: the simulated world of one trial, drawn under
// the truth key and shared by every method and descriptor (common random
// numbers): each query frame's zone with each zone's safe state, and what
// the odometer reads.
#pragma once
#include "config/manifest.hpp"

#include <cstdint>
#include <vector>

namespace advpr {

// Zone of every query frame and the safe state of every zone for one trial.
struct ZonePlan {
  std::vector<int> zone_of_query;
  std::vector<int> safe_state;
};
ZonePlan planZones(const std::vector<double>& query_position, int zones, int states, ZoneAllocation allocation,
                   std::uint64_t seed, int trial);

// What the odometer reads at every query frame of one trial (reading[0] = 0),
// from the true positions and the OdometrySpec's drift model; shared by every
// method of the trial (common random numbers). With `odometry.recorded`, the
// traverse's recorded odometer (`recorded`, one reading per query frame) instead.
std::vector<double> odometerReadings(const std::vector<double>& query_position, const std::vector<double>& recorded,
                                     const OdometrySpec& odometry, std::uint64_t seed, int trial);

}  // namespace advpr
