// Detector plugins (adversarial attack detectors, AADs) look at each query
// step and say whether it was attacked, with a score (ART-style report).
//
// A detector sees what a deployed robot has (ABI 4): the map (reference
// descriptors and their positions along the route, and the reference images
// when attacks are in image space) and clean calibration queries with their
// distance rows, once, in fit(); then per step the step number, the
// (possibly attacked) query descriptor, the whole row of distances to every
// reference (a read-only view of the matcher's buffer, valid for the call
// only), the matched reference and its position, the last *accepted* position
// estimate and the odometry driven since (as measured: it drifts), the
// *commanded* operating state and its advance (the robot's true motion
// differs: scenario.motion), and, with image-space attacks, the query image
// as the camera delivered it. Nothing says which query frame the camera
// delivered: on a frame-aligned route that index is the true position.
//
// May: keep per-traverse state (reset() starts a traverse); read the inputs.
// May not: change the query, the reference, or the navigation state; see
// ground truth. Only a *simulated* detector (usesGroundTruth() == true) also
// receives the true attack label and whether the match is correct -- that is
// what simulating a detection rate means -- and every table, figure and CSV
// marks its method as simulated. detect() must be deterministic given its
// inputs and the rng, and keep no memory across traverses (advpr run
// refuses a detector whose outputs on a trial depend on the trials before).
//
// The rng: a real detector's is keyed by (plugin key, trial, step), never
// by the frame, and with realistic motion the key is a hash of the seed and
// the query traverse's content, which no plugin holds: copying it and
// trying seeds reveals nothing (docs/detectors.md, "What a plugin can draw").
#pragma once
#include <advpr/features.hpp>
#include <advpr/plugin.hpp>
#include <advpr/rng.hpp>

#include <opencv2/core/mat.hpp>

#include <memory>
#include <cstdint>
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
  std::string dataset;                                      // name of the data set (for messages and models)
  std::string metric = "euclidean";                         // how `distances` are measured: euclidean or cosine
  // Clean calibration queries the robot has driven before (held out from the
  // loop: docs/detectors.md), one row each, with their distance rows to every
  // reference -- whether or not the detector reads distances at each step --
  // and per row whether it belongs to the threshold-tuning split (1) or the
  // training split (0), so a detector can fit on one and tune on the other.
  // Null when the run has none.
  const FeatureMatrix* calibration_queries = nullptr;
  const FeatureMatrix* calibration_distances = nullptr;
  const std::vector<std::uint8_t>* calibration_tune = nullptr;
  const std::vector<cv::Mat>* calibration_images = nullptr;  // their images, with image-space attacks; else null
  // The run trains learned detectors in other environments (calibration.environments):
  // a model's data sets are other than this one by design.
  bool trained_elsewhere = false;
};

struct DetectionInput {
  int step = 0;                       // step of the traverse, from 0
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
  int state = 0;                      // commanded operating state of this step (index into the declared states)
  int advance = 1;                    // query frames this state is commanded to advance per step
  const cv::Mat* image = nullptr;     // query image as seen (image-space attacks only); else null
  // Ground truth, set only for simulated detectors (usesGroundTruth()):
  std::optional<bool> attacked;       // the query was attacked at this step
  std::optional<bool> match_correct;  // the VPR estimate lies within tolerance of the true position
};

// What VPR saw at one step and what the robot believes, the two halves of a
// DetectionInput; detectionInput() joins them -- the one place the kernel
// (loop, training examples, conformance suite) builds a detector's input.
struct SeenQuery {
  const float* query = nullptr;
  int dim = 0;
  const float* distances = nullptr;
  int reference_count = 0;
  int matched_reference = -1;
  double matched_position = 0.0;
  float best_distance = 0.f, second_distance = 0.f;
  const cv::Mat* image = nullptr;
};
struct RobotBelief {
  std::optional<double> previous_estimate;
  double odometry = 0.0;
  int state = 0;
  int advance = 1;
};
struct DetectionTruth {
  bool attacked = false;
  bool match_correct = false;
};
inline DetectionInput detectionInput(int step, const SeenQuery& seen, const RobotBelief& belief,
                                     const std::optional<DetectionTruth>& truth) {
  DetectionInput in;
  in.step = step;
  in.query = seen.query;
  in.dim = seen.dim;
  in.distances = seen.distances;
  in.reference_count = seen.reference_count;
  in.matched_reference = seen.matched_reference;
  in.matched_position = seen.matched_position;
  in.best_distance = seen.best_distance;
  in.second_distance = seen.second_distance;
  in.previous_estimate = belief.previous_estimate;
  in.odometry = belief.odometry;
  in.state = belief.state;
  in.advance = belief.advance;
  in.image = seen.image;
  if (truth) {
    in.attacked = truth->attacked;
    in.match_correct = truth->match_correct;
  }
  return in;
}

struct DetectionReport {
  bool attacked = false;  // the flag: reject this estimate
  double score = 0.0;     // larger = more likely attacked; finite
};

class Detector : public PluginBase {
 public:
  static constexpr PluginKind kPluginKind = PluginKind::Detector;  // registrar.add<T>() reads it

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
