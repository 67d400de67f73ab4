// Detector plugins (adversarial attack detectors, AADs) look at each query
// step and say whether it was attacked, with a score (ART-style report).
//
// A detector sees what a deployed robot has (interface v2, ABI 2): the map
// (reference descriptors and their positions along the route, and the
// reference images when attacks are in image space) once, in fit(); then per
// step the query's frame index and step number, the (possibly attacked) query
// descriptor, the whole row of distances to every reference (a read-only view
// of the matcher's buffer, valid for the call only), the matched reference
// and its position, the last *accepted* position estimate and the odometry
// driven since (as measured: it drifts), the operating state and its advance,
// and, with image-space attacks, the query image as the camera delivered it.
//
// May: keep per-traverse state (reset() starts a traverse); read the inputs.
// May not: change the query, the reference, or the navigation state; see
// ground truth. Only a *simulated* detector (usesGroundTruth() == true) also
// receives the true attack label -- that is what simulating a detection rate
// means. detect() must be deterministic given its inputs and the rng.
#pragma once
#include <advpr/features.hpp>
#include <advpr/plugin.hpp>
#include <advpr/rng.hpp>

#include <opencv2/core/mat.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace advpr {

// The robot's map, given once per descriptor before any traverse.
struct DetectorSetup {
  const FeatureMatrix* reference = nullptr;                 // reference descriptors, one row per frame
  const std::vector<double>* reference_position = nullptr;  // along-route position of each reference
  const std::vector<cv::Mat>* reference_images = nullptr;   // only with image-space attacks; else null
  std::string unit = "frames";                              // unit of positions
  std::string descriptor;                                   // label of the descriptor (for messages)
};

struct DetectionInput {
  int step = 0;                       // step of the traverse, from 0
  int query_index = 0;                // frame index of the query in its traverse
  const float* query = nullptr;       // query descriptor as seen by VPR (maybe attacked)
  int dim = 0;
  const float* distances = nullptr;   // distance to every reference (Euclidean, or 1 - cosine)
  int reference_count = 0;
  int matched_reference = -1;         // index of the best reference
  double matched_position = 0.0;      // its position along the route: the VPR estimate
  float best_distance = 0.f;          // distance to the matched reference
  float second_distance = 0.f;        // distance to the runner-up reference
  std::optional<double> previous_estimate;  // last accepted position; empty before the first fix
  double odometry = 0.0;              // along-track distance driven since previous_estimate, as measured
  int state = 0;                      // operating state of this step (index into the declared states)
  int advance = 1;                    // query frames this state advances per step
  const cv::Mat* image = nullptr;     // query image as seen (image-space attacks only); else null
  std::optional<bool> attacked;       // ground truth, set only for simulated detectors
};

struct DetectionReport {
  bool attacked = false;  // the flag: reject this estimate
  double score = 0.0;     // larger = more likely attacked; finite
};

class Detector : public PluginBase {
 public:
  virtual bool usesGroundTruth() const { return false; }
  // Does detect() read DetectionInput::image? (Then attacks must be in image space.)
  virtual bool needsImages() const { return false; }
  // Does detect() read DetectionInput::distances? (If not, the kernel may leave it null.)
  virtual bool needsDistances() const { return true; }
  // Called once per descriptor with the robot's map, before any traverse.
  virtual void fit(const DetectorSetup&) {}
  // Called before every traverse.
  virtual void reset() {}
  virtual DetectionReport detect(const DetectionInput& input, Rng& rng) = 0;
  // An independent copy (fitted state included) for another traverse running
  // in parallel. ClonableDetector<Concrete> implements it by copy construction.
  virtual std::unique_ptr<Detector> clone() const = 0;
};

// Base for detectors whose copy constructor copies everything they need
// (Base: Detector, or another detector base such as LearnedDetector).
template <typename Concrete, typename Base = Detector>
class ClonableDetector : public Base {
 public:
  using Base::Base;
  std::unique_ptr<Detector> clone() const override {
    return std::make_unique<Concrete>(static_cast<const Concrete&>(*this));
  }
};

}  // namespace advpr
