// Internal to libadvpr_core: what a detector sees of one step, filled the
// same way by the loop, the detector stage's examples and the live pipeline.
#pragma once
#include <advpr/detector.hpp>
#include <advpr/match.hpp>

namespace advpr {

// `query` (dim values) and its `distances` to the `references` reference
// frames; `match` the estimate the robot believes, at along-track `position`.
inline SeenQuery seenQuery(const float* query, int dim, const float* distances, int references, const Match& match,
                           double position, const cv::Mat* image) {
  SeenQuery seen;
  seen.query = query;
  seen.dim = dim;
  seen.distances = distances;
  seen.reference_count = references;
  seen.matched_reference = match.index;
  seen.matched_position = position;
  seen.best_distance = match.distance;
  seen.second_distance = match.second_distance;
  seen.image = image;
  return seen;
}

}  // namespace advpr
