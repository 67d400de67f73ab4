// A single-image match, as plugins see it (PlaceMatcher, detectors): the
// best reference of a query and the distances that rank it.
#pragma once
#include <advpr/enum_names.hpp>

namespace advpr {

enum class MatchMetric { Euclidean, Cosine };

struct Match {
  int index = -1;            // best reference
  float distance = 0.f;      // its distance (Euclidean, or 1 - cosine similarity)
  float second_distance = 0.f;
};

}  // namespace advpr

ADVPR_ENUM_NAMES(MatchMetric, {MatchMetric::Euclidean, "euclidean"}, {MatchMetric::Cosine, "cosine"});
