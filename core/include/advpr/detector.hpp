// Detector plugins (adversarial attack detectors, AADs) look at each query
// step and say whether it was attacked, with a score (ART-style report).
//
// May: read the (possibly attacked) query feature and its match distances.
// A *simulated* detector (usesGroundTruth() == true) additionally receives the
// true attack label -- that is what simulating a detection rate means. May
// not: change the query, the reference, or the navigation state.
#pragma once
#include <advpr/features.hpp>
#include <advpr/plugin.hpp>
#include <advpr/rng.hpp>

#include <optional>

namespace advpr {

struct DetectionInput {
  int step = 0;
  const float* query = nullptr;  // query feature as seen by VPR (maybe attacked)
  int dim = 0;
  float best_distance = 0.f;     // distance to the matched reference
  float second_distance = 0.f;   // distance to the runner-up reference
  std::optional<bool> attacked;  // ground truth, set only for simulated detectors
};

struct DetectionReport {
  bool attacked = false;  // the flag: reject this estimate
  double score = 0.0;     // larger = more likely attacked; finite
};

class Detector : public PluginBase {
 public:
  virtual bool usesGroundTruth() const { return false; }
  // Called before every traverse.
  virtual void reset() {}
  virtual DetectionReport detect(const DetectionInput& input, Rng& rng) = 0;
};

}  // namespace advpr
