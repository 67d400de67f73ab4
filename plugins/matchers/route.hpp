// Shared by the sequence matchers: the reference traverse as a route (its
// frames in driving order, a typical spacing between them), so odometry in
// position units converts to reference frames.
#pragma once
#include <advpr/error.hpp>
#include <advpr/place_matcher.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace advpr {

struct ReferenceRoute {
  double frames_per_unit = 1.0;  // reference frames per unit of position (signed: the route's direction)
  int size = 0;

  static ReferenceRoute of(const MatcherSetup& setup, const char* matcher) {
    if (!setup.reference_position || setup.reference_position->size() < 2)
      fail("matcher '{}' needs a reference route of at least 2 frames", matcher);
    const auto& pos = *setup.reference_position;
    std::vector<double> steps;
    for (std::size_t r = 1; r < pos.size(); ++r) steps.push_back(std::abs(pos[r] - pos[r - 1]));
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
    const double spacing = steps[steps.size() / 2];
    if (!(spacing > 0))
      fail("matcher '{}': the reference positions do not advance (median spacing {} {}); sequence matching needs "
           "the reference traverse in driving order", matcher, spacing, setup.unit);
    ReferenceRoute route;
    route.frames_per_unit = (pos.back() >= pos.front() ? 1.0 : -1.0) / spacing;
    route.size = static_cast<int>(pos.size());
    return route;
  }
};

// The smallest value of `values` outside [centre - exclusion, centre + exclusion]
// (the runner-up place, for ratio tests); the best value when nothing is outside.
inline float bestOutside(const std::vector<float>& values, int centre, int exclusion) {
  float best = std::numeric_limits<float>::infinity();
  for (int j = 0; j < static_cast<int>(values.size()); ++j)
    if (std::abs(j - centre) > exclusion) best = std::min(best, values[j]);
  return std::isfinite(best) ? best : values[centre];
}

}  // namespace advpr
