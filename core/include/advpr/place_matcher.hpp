// Matcher plugins decide where the robot is from what VPR has seen so far:
// single-image nearest neighbour (the paper), a SeqSLAM-style sequence
// matcher, a route-constrained Bayes filter. The kernel's ReferenceIndex still
// computes the distances (incrementally for attacked queries); a matcher
// plugin turns the rows it has been shown into a place estimate.
//
// What it sees is what a deployed robot has: the map (reference positions)
// once in fit(); then per step the distance row of the query *as seen* (an
// attacked query's row is the attacked one), the single-image best match and
// the odometer's reading (as measured: it drifts). Never ground truth, never
// whether a query was attacked.
//
// May: keep per-traverse state (reset() starts a traverse), e.g. the rows of
// the last L queries. May not: change its inputs, keep pointers to a row past
// the call (copy what it needs), or depend on anything but its inputs;
// observe() must be deterministic.
#pragma once
#include <advpr/match.hpp>
#include <advpr/plugin.hpp>

#include <memory>
#include <string>
#include <vector>

namespace advpr {

struct MatcherSetup {
  const std::vector<double>* reference_position = nullptr;  // along-route position of each reference
  std::string unit = "frames";
};

struct MatcherObservation {
  int step = 0;                      // step of the traverse, from 0
  const float* distances = nullptr;  // distance to every reference as seen; null unless needsDistances()
  int reference_count = 0;
  Match nearest;                     // the single-image best match of this query (as seen)
  double odometer = 0.0;             // odometer reading (cumulative since the start, measured)
};

struct PlaceEstimate {
  int reference = -1;        // the reference the robot believes it is at
  float score = 0.f;         // how bad the match is (lower = better; a distance for nearest)
  float second_score = 0.f;  // the best score away from `reference` (for ratio tests)
};

class PlaceMatcher : public PluginBase {
 public:
  static constexpr PluginKind kPluginKind = PluginKind::Matcher;  // registrar.add<T>() reads it

 public:
  // Does observe() read MatcherObservation::distances? (Single-image matching does not.)
  virtual bool needsDistances() const { return true; }
  // Called once per descriptor with the map, before any traverse.
  virtual void fit(const MatcherSetup&) {}
  // Called before every traverse.
  virtual void reset() {}
  virtual PlaceEstimate observe(const MatcherObservation& observation) = 0;
  // An independent copy (fitted state included) for a traverse run in parallel.
  virtual std::unique_ptr<PlaceMatcher> clone() const = 0;
};

template <typename Concrete>
class ClonableMatcher : public PlaceMatcher {
 public:
  std::unique_ptr<PlaceMatcher> clone() const override {
    return std::make_unique<Concrete>(static_cast<const Concrete&>(*this));
  }
};

}  // namespace advpr
